#!/bin/sh
# The figures of `make target-test`, as markdown tables per target, from the
# files the build and the runs left in build/target/<target>/:
#   lib-check.txt    sizes of the library objects (tools/libcheck.sh)
#   stack-graph.txt  worst-case stack per entry point, call graph (-Os .ci)
#   stack-elf.txt    the same from the disassembly of e2e.elf (libc/libm/libgcc included)
#   e2e.log          "zt-fig" lines of the end-to-end run (tests/target/e2e/e2e_target.c)
#   e2e.icount       instruction counts at each zt_mark() (tools/icount.c)
#   unit-summary.txt unit-test programs passed / run, exclusions
#   footprint.txt    what a firmware links (tools/footprint.sh), where built
#
#   tests/target/tools/report.sh BUILD/target TARGET...
set -u
dir=$1
shift
fail=0
kib() { awk -v b="$1" 'BEGIN { printf "%.1f KiB", b / 1024 }'; }
num() { awk -v n="$1" 'BEGIN { s = sprintf("%d", n); o = ""; while (length(s) > 3) { o = "," substr(s, length(s) - 2) o; s = substr(s, 1, length(s) - 3) } printf "%s%s", s, o }'; }
goal() { # value limit -> "met" or "missed by X"
  awk -v v="$1" -v l="$2" -v u="$3" 'BEGIN { if (v <= l) printf "met (%s%% of the goal)", int(100 * v / l + 0.5); else printf "**missed** by %s %s (%d%%)", v - l, u, int(100 * (v - l) / l + 0.5) }'
}
fig() { sed -n "s/^zt-fig $1 //p" "$2" | tail -n 1; }
# Rows of the "use the calibration" run (tests/target/use/use_target.c):
# marks in pairs, two per view's pose, then undistort_points, new_camera,
# umap_init, strip_rows, map_rows, remap_frame.
use_rows() {
  t=$1 d=$2 L=$3
  nviews=$(fig pose_views "$d/use.log")
  set -- $(sed -n 's/^mark //p' "$d/use.icount")
  need=$((2 * nviews + 12))
  if [ $# -lt $need ]; then echo "report: $d/use.icount: $# marks, $need expected" >&2; return 1; fi
  marks="$*"
  pair() { echo "$marks" | awk -v k="$1" '{ print $(2 * k + 2) - $(2 * k + 1) }'; }
  pose0=$(pair 0)
  posemax=$(echo "$marks" | awk -v n="$nviews" '{ m = 0; for (k = 0; k < n; k++) { v = $(2 * k + 2) - $(2 * k + 1); if (v > m) m = v } print m }')
  k=$nviews
  i_und=$(pair $k) i_ncam=$(pair $((k + 1))) i_init=$(pair $((k + 2))) i_strip=$(pair $((k + 3)))
  i_rows=$(pair $((k + 4))) i_remap=$(pair $((k + 5)))
  w=$(fig remap_width "$d/use.log") h=$(fig remap_height "$d/use.log")
  ppx=$(awk -v i="$i_remap" -v n=$((w * h)) 'BEGIN { printf "%.1f", i / n }')
  ppx_int=$(awk -v i="$i_remap" -v n=$((w * h)) 'BEGIN { printf "%d", i / n + 0.999 }')
  nodes=$(fig map_nodes "$d/use.log")
  strip=$(fig strip_rows "$d/use.log") span=$(fig span_max "$d/use.log")
  st_remap=$(fig remap_state_bytes "$d/use.log") st_map=$(fig map_state_bytes "$d/use.log")
  nrows=$(fig node_rows_bytes "$d/use.log") ring=$(fig ring_bytes "$d/use.log") tab=$(fig table_bytes "$d/use.log")
  sk() { awk -v n="$1" '$1 == "zt-fig" && $2 == "stack" && $3 == n { print $4 }' "$d/use.log" | tail -n 1; }
  ok=$(grep -c '^use: PASS' "$d/use.log")
  g() { [ "$t" = m4f ] && echo "$1" || echo "—"; }
  echo "| Planar pose, 54-point view, both solutions refined (view 1; slowest of $nviews views) | $(num $pose0) ($(num $posemax)) instructions | $(g "≤ 300 k: $(goal $posemax 300000 instructions)") | \`make target-use-$t\` → marks in $L/use.icount (tests/target/use/use_target.c) |"
  echo "| Undistortion of 54 points / new camera matrix (alpha 0) | $(num $i_und) / $(num $i_ncam) instructions | — | same |"
  echo "| Map set-up / ring size (walks the map) / every grid row ($nodes nodes, 16-px grid) | $(num $i_init) / $(num $i_strip) / $(num $i_rows) instructions | — | same |"
  echo "| Remap of a ${w}×${h} 8-bit frame, map rows generated on the way | $(num $i_remap) instructions = $ppx per output pixel | $(g "≤ 30: $(goal $ppx_int 30 instructions)") | same |"
  echo "| Map generation RAM: two grid rows + map + remap state | $nrows + $st_map + $st_remap B; stack $(sk zcal_umap_row) B | ≤ two grid rows + a constant | same, \`zt-fig\` lines in $L/use.log |"
  echo "| Remap RAM, sample camera: ring of $strip source rows × $w + row table + the above | $(num $ring) + $tab + $((nrows + st_map + st_remap)) B; stack $(sk zcal_remap_row) B | ≤ the largest vertical spread of one output row + 2 = $span rows: $( [ "$strip" -le "$span" ] && echo met || echo "**missed** by $((strip - span)) rows") | same |"
  echo "| Stack: pose / undistort points / new camera (measured) | $(sk zcal_pose_planar) / $(sk zcal_undistort_points) / $(sk zcal_undistort_new_camera) B | — | same |"
  echo "| Use run checked against host double (poses of $nviews views, new camera, frame; streamed = whole-frame) | $( [ "$ok" -ge 1 ] && echo pass || echo '**fail**') | pass | $L/use.log |"
}

# The footprint of a firmware that calibrates (footprint.txt, made by
# make target-footprint-<target>: tools/footprint.sh): the four programs in
# the default and the smallest configuration, each knob's saving, and the
# largest functions that calibrate-only keeps.
fp_rows() {
  t=$1 f=$2 L=$3
  awk -v t="$t" -v L="$L" -v goal=24576 '
    function num(n,   s, o) { s = sprintf("%d", n); o = ""; while (length(s) > 3) { o = "," substr(s, length(s) - 2) o; s = substr(s, 1, length(s) - 3) } return s o }
    function sgn(n) { return (n < 0 ? "−" num(-n) : num(n)) }
    function sci(n,   s) { s = sprintf("%.2g", n / 1e9); sub(/^-/, "−", s); return s }
    $1 == "fp-config" && $2 == "min" { $1 = $2 = ""; sub(/^ +/, ""); minflags = $0 }
    $1 == "fp" && $3 == "zcal" { z[$2] = $4; zr[$2] = $5 }
    $1 == "fp" && $3 == "runtime" { id = $2; rt[id] = $4; $1 = $2 = $3 = $4 = ""; sub(/^ +/, ""); rtn[id] = $0 }
    $1 == "fp-ram" { lib[$2] = $4; ses[$2] = $6; ws[$2] = $8; rec[$2] = $10; fl[$2] = $12; sw[$2] = $14 }
    $1 == "fp-stack" { st[$2] = $3; ste[$2] = $4 }
    $1 == "fp-run" { ok[$2] = $3; iv[$2] = $5; is[$2] = $7
                     if (match($0, /minus host double: fx -?[0-9]+/)) { s = substr($0, RSTART, RLENGTH); sub(/.* /, "", s); dfx[$2] = s }
                     if (match($0, /cx -?[0-9]+ cy/)) { s = substr($0, RSTART, RLENGTH); split(s, a, " "); dcx[$2] = a[2] }
                     if (match($0, /iterations [0-9]+ starts/)) { s = substr($0, RSTART, RLENGTH); split(s, a, " "); it[$2] = a[2] }
                     if (match($0, /\|fx [0-9a-f]+ fy .* init -?[0-9]+\|/)) bits[$2] = substr($0, RSTART, RLENGTH) }
    $1 == "fp-host" { host = $0; sub(/^fp-host /, "", host) }
    $1 == "fpfn" && $2 == "min/calib_only" { sub(/^\.text\./, "", $4); fn = fn (nf++ ? ", " : "") $4 " " num($3) " B (" $5 ")" }
    $1 == "fpobj" && $2 == "min/calib_only" { ob = ob (no++ ? ", " : "") $3 " " num($4) }
    END {
      np = split("calib_only calib_blob calib_store everything", P, " ")
      name["calib_only"] = "calibrate only (init, add_view, options_default, solve)"
      name["calib_blob"] = "calibrate + blob (+ blob_from_result, _write, _read)"
      name["calib_store"] = "calibrate + power-safe store (+ blob_from_result, store_save, store_load)"
      name["everything"] = "everything (every public function kept)"
      print "| Program | Configuration | Flash: the library | + C library it brings in | RAM: library + session + workspace (20 × 54, grid) | Stack, call graph (deepest entry point) | Goal |"
      print "|---|---|---:|---:|---:|---:|---|"
      for (i = 1; i <= np; i++) for (c = 1; c <= 2; c++) {
        v = (c == 1 ? "default" : "min"); k = v "/" P[i]
        g = "—"
        if (P[i] == "calib_only" && t == "m4f") g = (z[k] <= goal ? sprintf("≤ 24 KiB: met (%d%% of the goal)", int(100 * z[k] / goal + 0.5)) : sprintf("≤ 24 KiB: **missed** by %s B (%d%%)", num(z[k] - goal), int(100 * (z[k] - goal) / goal + 0.5)))
        printf "| %s | %s | %s B | %s B | %s + %s + %s B%s | %s B (%s) | %s |\n", (c == 1 ? name[P[i]] : ""), (c == 1 ? "default" : "smallest"), num(z[k]), num(rt[k]),
               num(lib[k] + zr[k]), num(ses[k]), num(ws[k]), (rec[k] > 0 ? " (+ " num(rec[k]) " B blob record)" : "") (fl[k] > 0 ? " (+ " num(fl[k]) " B flash image in RAM + " num(sw[k]) " B store work)" : ""), num(st[k]), ste[k], g
      }
      if (("default/calib_store") in fl)
        printf "\nCalibrate + store: the stack of zcal_store_save and zcal_store_load counts the library'"'"'s frames only; the flash read, program and erase callbacks are the caller'"'"'s (the program'"'"'s own three, not in the flash column either), so a firmware adds its deepest callback'"'"'s stack to theirs. The NOR flash it writes is a %s B array in RAM here (two slots of %s B: 8-byte program units, 256-byte erase blocks); a firmware has that in its flash, not its RAM. The store'"'"'s work buffer, ZCAL_STORE_WORK_BYTES(8) = %s B, is needed only during a save or a load.\n", num(fl["default/calib_store"]), num(fl["default/calib_store"] / 2), num(sw["default/calib_store"])
      printf "\nThe smallest configuration is `%s`. Reproduce: `make target-footprint-%s` → %s/footprint.txt (`fp <configuration>/<program> zcal` flash and .data + .bss, `runtime`, `fp-ram`, `fp-stack`).\n", minflags, t, L
      same = "the same result bits"
      for (i = 2; i <= np; i++) for (c = 1; c <= 2; c++) { v = (c == 1 ? "default" : "min"); if ((v "/" P[i]) in ok && bits[v "/" P[i]] != bits[v "/calib_only"]) same = "**different result bits**" }
      printf "\nRuns under QEMU (calib_only; calib_blob and calib_store give %s), against the host double result: default %s, fx %s relative, cx %s px, %s LM iterations, %s + %s instructions (views + solve); smallest %s, fx %s, cx %s px, %s LM iterations, %s + %s instructions (%s/fp/<configuration>/calib_only.log, .icount). The smallest configuration on the host in double (tests/target/footprint/fp_host.c) against the default result: %s.\n", same,
             ok["default/calib_only"], sci(dfx["default/calib_only"]), sci(dcx["default/calib_only"]), it["default/calib_only"], num(iv["default/calib_only"]), num(is["default/calib_only"]),
             ok["min/calib_only"], sci(dfx["min/calib_only"]), sci(dcx["min/calib_only"]), it["min/calib_only"], num(iv["min/calib_only"]), num(is["min/calib_only"]), L, host
      lost["NDEBUG"] = "ZCAL_ASSERT (internal invariants only; no input reaches one) and newlib'"'"'s `__assert_func`, `abort`, `signal`"
      lost["ZCAL_STATUS_MESSAGES"] = "the English sentence of `zcal_status_message()` (it returns the name)"
      lost["ZCAL_WITH_ROBUST"] = "robust mode: `ZCAL_FLAG_ROBUST` returns `ZCAL_ERR_NOT_BUILT`"
      lost["ZCAL_WITH_HOMOGRAPHY_ML"] = "the ML homography: the DLT'"'"'s is used (float, noise-free: up to 1.7× the error the ML build is held to at 4000 px, 13× with 20,000 points (make test-minimal); the calibration on the sample views: same result in double, more LM iterations in float, see above)"
      lost["ZCAL_WITH_RADIAL_START"] = "the radial-camera start: strongly distorted lenses with the principal point off centre can end in a local minimum"
      lost["ZCAL_WITH_FOCAL_SEARCH"] = "the focal search: view sets the closed form cannot start fail (`ZCAL_ERR_PARALLEL_VIEWS`); in float, boards of 1e9 units per square fail"
      print ""
      print "| Knob off (alone, the rest default) | calibrate only saves | calibrate + blob | calibrate + store | everything | What is lost |"
      print "|---|---:|---:|---:|---:|---|"
      n = split("NDEBUG ZCAL_STATUS_MESSAGES ZCAL_WITH_ROBUST ZCAL_WITH_HOMOGRAPHY_ML ZCAL_WITH_RADIAL_START ZCAL_WITH_FOCAL_SEARCH", K, " ")
      for (j = 1; j <= n; j++) {
        row = "| `" (K[j] == "NDEBUG" ? "-DNDEBUG" : "-D" K[j] "=0") "` |"
        for (i = 1; i <= np; i++) {
          d = z["default/" P[i]] - z[K[j] "/" P[i]]; r = rt["default/" P[i]] - rt[K[j] "/" P[i]]
          row = row " " sgn(d) " B" (r != 0 ? " + " sgn(r) " B C library" : "") " |"
        }
        print row " " lost[K[j]] " |"
      }
      printf "\nCalibrate only, smallest configuration, largest functions kept (%s): %s; per object: %s.\n", L "/footprint.txt `fpfn`", fn, ob
      printf "\nThe C library it brings in (smallest configuration): %s.\n", rtn["min/calib_only"]
    }' "$f"
}

nv=$(sed -n 's/^zt-fig views //p' "$dir/$1/e2e.log" 2>/dev/null | tail -n 1)
np=$(sed -n 's/^e2e: .*, \([0-9]*\) views, \([0-9]*\) points.*/\2/p' "$dir/$1/e2e.log" 2>/dev/null | tail -n 1)
gccv=$(${ARM_CC:-arm-none-eabi-gcc} -dumpversion 2>/dev/null)
qemuv=$(${QEMU_ARM:-qemu-system-arm} --version 2>/dev/null | sed -n '1s/.*version \([0-9.]*\).*/\1/p')
cat <<EOF
<!-- generated by tests/target/tools/report.sh (make target-report) from the last make target-test -->
## Footprint on Cortex-M, measured

Every figure below was measured by \`make target-test\` (library built with
arm-none-eabi-gcc $gccv \`-Os -ffunction-sections\`, newlib-nano; runs under
QEMU $qemuv), on three targets. \`make target-report\` prints this section
again from the last run; the files named are under \`build/target/\`, and
tests/target/README.md says how each figure is taken.

- \`make target\`: the library for each target; no allocator symbol
  (\`arm-none-eabi-nm -u\`), .data + .bss = 0, no double-precision routine in
  the float builds; sizes; worst-case stack from the call graph.
- \`make target-unit-m4f\` (\`-m7\`, \`-m0p\`): the unit tests on the emulated board.
- \`make target-e2e-m4f\` (\`-m7\`, \`-m0p\`): calibration of OpenCV's left*.jpg
  corners ($nv views, $np points) checked against the host double result;
  workspace, stack high-water marks, instruction counts, profile.
- \`make target-test\`: all of it, then build/target/report.md.
- \`make callgraph-check\`: no recursion in the host library at -O0.
EOF
for t in "$@"; do
  d=$dir/$t
  desc=$(sed -n 's/^desc //p' "$d/desc.txt" 2>/dev/null)
  prec=$(sed -n 's/^prec //p' "$d/desc.txt" 2>/dev/null)
  for f in lib-check.txt stack-graph.txt stack-elf.txt e2e.log e2e.icount; do
    [ -s "$d/$f" ] || { echo "report: $d/$f missing (run make target-test first)" >&2; fail=1; }
  done
  [ $fail = 0 ] || continue
  set -- $(sed -n "s/^size $t TOTAL //p" "$d/lib-check.txt")
  text=$1 rodata=$2 data=$3 bss=$4
  flash=$((text + rodata))
  ndebug=""
  if [ -s "$d/lib-check-min.txt" ]; then
    ndebug=$(awk -v t="$t" '$1 == "size" && $3 == "TOTAL" { print $4 + $5 }' "$d/lib-check-min.txt")
  fi
  ws=$(fig workspace_20x54 "$d/e2e.log")
  wsg=$(fig workspace_20x54_grid "$d/e2e.log")
  sess=$(fig session_bytes "$d/e2e.log")
  views=$(fig views "$d/e2e.log")
  pts=$(fig points "$d/e2e.log")
  iters=$(fig iterations_refine "$d/e2e.log")
  # Marks in order: calib_begin views_added solved init_begin init_end refine_begin refine_end
  set -- $(sed -n 's/^mark //p' "$d/e2e.icount")
  if [ $# -lt 7 ]; then echo "report: $d/e2e.icount: $# marks, 7 expected" >&2; fail=1; continue; fi
  i_calib=$(($3 - $1)) i_views=$(($2 - $1)) i_solve=$(($3 - $2)) i_init=$(($5 - $4)) i_refine=$(($7 - $6))
  ipp=$(awk -v r="$i_refine" -v it="$iters" -v p="$pts" 'BEGIN { if (it * p > 0) printf "%.0f", r / (it * p); else print "n/a" }')
  # The static bound must hold the measurement: a measured call deeper than
  # the bound from the disassembly means the analysis missed something.
  over=$(awk -v E="$d/stack-elf.txt" 'BEGIN { while ((getline l < E) > 0) { split(l, a, " "); if (a[1] == "entry") e[a[2]] = a[3] } }
    $1 == "zt-fig" && $2 == "stack" && ($3 in e) && $4 > e[$3] { printf " %s (measured %s > bound %s)", $3, $4, e[$3] }' "$d/e2e.log" $( [ -s "$d/use.log" ] && echo "$d/use.log"))
  if [ -n "$over" ]; then echo "report: $t: stack measured above the static bound:$over" >&2; fail=1; fi
  wc_graph=$(awk '$1 == "entry" && $3 > m { m = $3; n = $2 } END { print m + 0, n }' "$d/stack-graph.txt")
  wc_elf=$(awk '$1 == "entry" && $3 > m { m = $3; n = $2 } END { print m + 0, n }' "$d/stack-elf.txt")
  hw=$(awk '$1 == "zt-fig" && $2 == "stack" && $4 > m { m = $4; n = $3 } END { print m + 0, n }' "$d/e2e.log" $( [ -s "$d/use.log" ] && echo "$d/use.log"))
  echo
  echo "### $desc"
  echo
  L="build/target/$t"
  echo "| Figure | Measured | Goal | Reproduce |"
  echo "|---|---|---|---|"
  echo "| Library flash, .text + .rodata | $(num $flash) B ($(kib $flash)): $(num $text) + $(num $rodata) | $( [ -s "$d/footprint.txt" ] && echo "— (the 24 KiB goal is calibrate-only's: footprint table below)" || echo "—") | \`make target-$t\` → \`size $t TOTAL\` in $L/lib-check.txt |"
  if [ -n "$ndebug" ]; then
    echo "| … every object in the smallest configuration (every optional stage off, no asserts, no status sentences; linked or not) | $(num $ndebug) B ($(kib $ndebug)) | — | \`make target-$t\` → $L/lib-check-min.txt |"
  fi
  echo "| Library RAM, .data + .bss | $((data + bss)) B | 0: $( [ $((data + bss)) = 0 ] && echo met || echo '**missed**') | same; \`arm-none-eabi-nm -u\`: no allocator symbol |"
  echo "| Workspace, 20 views × 54 points | $(num $ws) B board points stored; $(num $wsg) B grid session | $( [ "$prec" = float ] && echo "≤ 16 KiB: stored $(goal $ws 16384 B); grid $(goal $wsg 16384 B)" || echo "— (double)") | \`make target-e2e-$t\` → \`zt-fig workspace_20x54*\` in $L/e2e.log (ZCAL_WORKSPACE_BYTES as compiled for the target) |"
  echo "| Session struct (zcal_calib, caller's) | $sess B | — | same, \`zt-fig session_bytes\` |"
  echo "| Worst-case stack, any entry point: call graph of the library (-fstack-usage frames) | $(num ${wc_graph% *}) B (${wc_graph#* }) | ≤ 2 KiB: $(goal ${wc_graph% *} 2048 B) | \`make target-$t\` → $L/stack-graph.txt |"
  echo "| Worst-case stack, any entry point: disassembly, libc/libm/libgcc included | $(num ${wc_elf% *}) B (${wc_elf#* }) | ≤ 2 KiB: $(goal ${wc_elf% *} 2048 B) | \`make target-e2e-$t\` → $L/stack-elf.txt |"
  echo "| Stack high-water measured on the emulated run (painted) | $(num ${hw% *}) B (${hw#* }) | ≤ 2 KiB: $(goal ${hw% *} 2048 B) | \`make target-e2e-$t\` → \`zt-fig stack\` in $L/e2e.log |"
  echo "| Instructions, $views-view calibration (init + add_view × $views + solve) | $(num $i_calib) | $( [ "$t" = m4f ] && echo "≤ 20 M: $(goal $i_calib 20000000 instructions)" || echo "—") | \`make target-e2e-$t\` → marks 1→3 in $L/e2e.icount |"
  echo "| … add_view × $views (homographies) / solve | $(num $i_views) / $(num $i_solve) | — | marks 1→2, 2→3 |"
  echo "| … solve as initialize + refine (second session) | $(num $i_init) + $(num $i_refine) | — | marks 4→5, 6→7 |"
  echo "| Instructions per point per LM iteration: refine ÷ ($iters iterations × $pts points) | $(num $ipp) | — | same |"
  if [ -s "$d/e2e.profile" ]; then
    top=$(awk '$1 != "sum" && n < 5 { printf "%s%s %s%%", (n ? ", " : ""), $1, $3; n++ }' "$d/e2e.profile")
    echo "| Where the calibration's instructions go (top 5 functions) | $top | — | $L/e2e.profile (QEMU profile, marks 1→3) |"
  fi
  acc=$(awk '$1 == "e2e:" && ($2 == "fx" || $2 == "cx" || $2 == "rms") { printf "%s%s %s %s", (n++ ? "; " : ""), $2, $8, $9 }' "$d/e2e.log")
  echo "| End-to-end result vs host double (OpenCV left*.jpg corners) | $acc | $( [ "$prec" = float ] && echo "1e-4 rel, 0.05 px, 1e-4 px" || echo "1e-9 rel") | \`make target-e2e-$t\` → $L/e2e.log |"
  if [ "$prec" = float ]; then
    dbl=$(grep -c 'no double-precision routine' "$d/lib-check.txt")
    echo "| Double-precision routines (__aeabi_d*, *2d, double libm) in the library | $( [ "$dbl" -ge 1 ] && echo none || echo '**present**') | none | \`make target-$t\` (\`arm-none-eabi-nm -u\` on every object) |"
  fi
  if [ -s "$d/unit-summary.txt" ]; then
    echo "| Unit-test programs passed | $(sed -n 's/^passed //p' "$d/unit-summary.txt") | all | \`make target-unit-$t\` |"
  fi
  if [ -s "$d/use.log" ] && [ -s "$d/use.icount" ]; then
    use_rows "$t" "$d" "$L" || fail=1
  fi
  echo "| Flash of the modules for using a calibration (text + rodata) | $(awk '$1 == "size" && $3 ~ /^(pose|undistort|umap|remap)/ { printf "%s%s %d B", (n++ ? ", " : ""), $3, $4 + $5 }' "$d/lib-check.txt") | — | \`make target-$t\` → $L/lib-check.txt |"
  echo
  echo "What dominates ($t):"
  echo
  big=$(${ARM_NM:-arm-none-eabi-nm} -S "$d"/lib/*.o 2>/dev/null | awk 'NF == 4 && $3 ~ /^[tT]$/ { v = 0; h = tolower($2); for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1; print v, $4 }' | sort -n | tail -n 6 | awk '{ l[++n] = $2 " " $1 " B" } END { for (i = n; i >= 1; i--) printf "%s%s", l[i], (i > 1 ? ", " : "") }')
  echo "- flash, largest functions: $big; per object (text + rodata): $(awk -v t="$t" '$1 == "size" && $3 != "TOTAL" { printf "%s%s %d", (n++ ? ", " : ""), $3, $4 + $5 }' "$d/lib-check.txt")"
  echo "- deepest stack path (disassembly, bytes per frame): $(awk -v w="${wc_elf#* }" '$1 == "entry" && $2 == w { $1 = $2 = $3 = ""; sub(/^ +/, ""); print }' "$d/stack-elf.txt")"
  echo
  if [ -s "$d/footprint.txt" ]; then
    echo "Footprint of a firmware that calibrates ($t): what four programs (tests/target/footprint/) link of"
    echo "zcal with \`--gc-sections\`. Flash: the library's input sections in the link map (alignment padding"
    echo "not counted); \"C library it brings in\": the libc/libm members the library's references pull in."
    echo
    fp_rows "$t" "$d/footprint.txt" "$L" || fail=1
    echo
  fi
  echo "<details><summary>Stack per public entry point, bytes ($t)</summary>"
  echo
  echo "| Entry point | call graph (library) | disassembly (all code) | measured |"
  echo "|---|---:|---:|---:|"
  awk -v G="$d/stack-graph.txt" -v E="$d/stack-elf.txt" -v L="$d/e2e.log" -v U="$( [ -s "$d/use.log" ] && echo "$d/use.log")" '
    BEGIN {
      while ((getline l < G) > 0) { split(l, a, " "); if (a[1] == "entry") { g[a[2]] = a[3]; order[++n] = a[2] } }
      while ((getline l < E) > 0) { split(l, a, " "); if (a[1] == "entry") e[a[2]] = a[3] }
      while ((getline l < L) > 0) { split(l, a, " "); if (a[1] == "zt-fig" && a[2] == "stack") m[a[3]] = a[4] }
      while (U != "" && (getline l < U) > 0) { split(l, a, " "); if (a[1] == "zt-fig" && a[2] == "stack") m[a[3]] = a[4] }
      for (i = 1; i <= n; i++) { f = order[i]; printf "| %s | %s | %s | %s |\n", f, g[f], (f in e ? e[f] : "—"), (f in m ? m[f] : "—") }
      if ("calibration_total" in m) printf "| whole calibration (init + add_view + solve) | | | %s |\n", m["calibration_total"]
    }'
  echo
  echo "</details>"
done
exit $fail
