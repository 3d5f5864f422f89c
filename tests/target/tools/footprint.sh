#!/bin/sh
# The footprint figures of the programs in tests/target/footprint/, from the
# files mk/target.mk leaves in DIR (build/target/<target>/fp):
#   DIR/<variant>/<program>.map    link map -> tools/mapsize.awk
#   DIR/<variant>/<program>.elf    the caller's RAM: fp_session, fp_workspace,
#                                  fp_record, fp_flash, fp_store_work
#                                  (arm-none-eabi-nm -S)
#   DIR/<variant>/stack-<program>.txt  tools/stackgraph.awk's entry lines
#   DIR/<variant>/<program>.log    the QEMU run, and its .icount marks
#   HOST                           fp_host.c's line (the smallest configuration
#                                  on the host, in double)
#
#   tests/target/tools/footprint.sh DIR "VARIANTS" "PROGRAMS" "MIN-FLAGS" HOST
#
# Prints mapsize.awk's lines with the variant in front of the program
# ("fp default/calib_only zcal ..."), then per program and variant
#   fp-ram V/P library BYTES session BYTES workspace BYTES record BYTES flash BYTES storework BYTES
#                                       (record: the blob; flash: the NOR flash image
#                                       kept in RAM; storework: the store's work buffer;
#                                       0 where the program has none)
#   fp-stack V/P BYTES ENTRY PATH...    the worst of the program's entry points
#   fp-run V/P PASS|FAIL views INSTR solve INSTR | the log's result lines
# and one fp-summary line per program. Fails when a map or an image is
# missing, or a run did not pass.
set -u
dir=$1 variants=$2 progs=$3 minflags=$4 host=$5
here=$(dirname "$0")
NM=${ARM_NM:-arm-none-eabi-nm}
fail=0
echo "fp-config min $minflags"
grep '^fp-host ' "$host" || { echo "footprint: $host: no fp-host line" >&2; fail=1; }
for v in $variants; do
  for p in $progs; do
    m=$dir/$v/$p.map e=$dir/$v/$p.elf
    if [ ! -s "$m" ] || [ ! -s "$e" ]; then echo "footprint: $m or $e missing" >&2; fail=1; continue; fi
    awk -f "$here/mapsize.awk" -v prog="$v/$p" -v top=15 "$m" || fail=1
    lib=$(awk -f "$here/mapsize.awk" -v prog=x "$m" | awk '$1 == "fp" && $3 == "zcal" { print $5 }')
    $NM -S "$e" | awk -v id="$v/$p" -v lib="$lib" '
      function hex(s,   v, i, h) { v = 0; h = tolower(s); for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1; return v }
      NF == 4 && $4 == "fp_session" { s = hex($2) }
      NF == 4 && $4 == "fp_workspace" { w = hex($2) }
      NF == 4 && $4 == "fp_record" { r = hex($2) }
      NF == 4 && $4 == "fp_flash" { f = hex($2) }
      NF == 4 && $4 == "fp_store_work" { sw = hex($2) }
      END { printf "fp-ram %s library %d session %d workspace %d record %d flash %d storework %d\n", id, lib, s, w, r, f, sw }'
    st=$dir/$v/stack-$p.txt
    if [ -s "$st" ]; then
      awk -v id="$v/$p" '$1 == "entry" && ($3 + 0 > best || n == "") { best = $3 + 0; n = $2; line = $0 }
        END { sub(/ \|outside:.*$/, "", line); split(line, a, " "); path = ""; for (i = 4; i <= length(a); i++) path = path " " a[i]
              printf "fp-stack %s %d %s%s\n", id, best, n, path }' "$st"
    fi
    lg=$dir/$v/$p.log
    if [ -f "$lg" ]; then
      ok=$(grep -c 'reference: PASS' "$lg")
      set -- $(sed -n 's/^mark //p' "$dir/$v/$p.icount" 2>/dev/null)
      iv="?" is="?"
      if [ $# -ge 3 ]; then iv=$(($2 - $1)) is=$(($3 - $2)); fi
      res=$(sed -n 's/^footprint: //p' "$lg" | tr '\n' '|')
      if [ "$ok" -ge 1 ]; then r=PASS; else r=FAIL; fail=1; fi
      echo "fp-run $v/$p $r views $iv solve $is | $res"
    fi
  done
done
for p in $progs; do
  d=$(awk -f "$here/mapsize.awk" -v prog=x "$dir/default/$p.map" 2>/dev/null | awk '$3 == "zcal" { print $4 }')
  n=$(awk -f "$here/mapsize.awk" -v prog=x "$dir/min/$p.map" 2>/dev/null | awk '$3 == "zcal" { print $4 }')
  echo "fp-summary $p: library flash $d B (default), $n B (smallest configuration)"
done
exit $fail
