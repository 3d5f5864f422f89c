#!/bin/sh
# Acceptance tests of the host tools (zcal-cli, zcal-cli-f32).
# Usage: tests/host/run.sh [BUILD]   (make host-test builds what it needs first)
#
#  1. compare on OpenCV's left*/right*.jpg x {k1k2, k1k2p1p2, k1k2p1p2k3}: zcal on
#     OpenCV's minimum (checked independently by check_results, not by the tool);
#     the tool's own verdict can fail too (OpenCV cut to 1 iteration).
#  2. zcal-cli-f32 against the double build on the same data.
#  3. --skew: skew estimated, RMS not above the zero-skew RMS.
#  4. bad input: every malformed file refused with exit 2 naming the line; views the
#     library refuses reported by name and status, the rest calibrated (or exit 3).
#  plus inputs (streams, the size limit, file types, line ends), outputs (YAML read
#  back, ROS YAML, pictures, undistort; all or nothing, write errors), compare without
#  a verdict, the lens's valid radius, undistort through the library (--check against
#  OpenCV, --alpha, --step), pose against cv::solvePnP, synth, detect, CLI;
#  ChArUco boards and the board command (tests/host/charuco.sh);
#  and the library's calls that use a calibration (pose, undistorted points, map,
#  remap) against OpenCV, in both precisions (check_use, check_use_f32).
set -u
B=${1:-build}
CLI=$B/zcal-cli
CLI32=$B/zcal-cli-f32
CHK=$B/host/tests/check_results
H=tests/host
T=$B/host/test-out
IMG=$B/data/opencv
L=$B/data/left.corners
PY=/usr/bin/python3  # the system interpreter: its packages come from scripts/deps.sh
TD=$T/data  # generated inputs that are not malformed-file fixtures ($T/*.corners are)
rm -rf "$T"
mkdir -p "$T" "$TD"
. "$H/lib.sh"  # pass, fail, ok, bad, run, has, png
xfail=0

for f in "$CLI" "$CLI32" "$CHK" "$B/host/tests/test_corners" "$B/host/tests/test_viewcheck" "$B/host/tests/check_use" "$B/host/tests/check_use_f32" \
         "$B/data/left.corners" "$B/data/right.corners"; do
  [ -e "$f" ] || { echo "host-test: $f is missing (run make host-test)"; exit 1; }
done

echo "host tools: parser and view-check unit tests"
if "$B/host/tests/test_corners" >"$T/test_corners.log" 2>&1; then ok "$(tail -n 1 "$T/test_corners.log")"
else bad "test_corners" "$T/test_corners.log"; fi
if "$B/host/tests/test_viewcheck" >"$T/test_viewcheck.log" 2>&1; then ok "$(tail -n 1 "$T/test_viewcheck.log"): merged corners, grid order, partial views"
else bad "test_viewcheck" "$T/test_viewcheck.log"; fi

echo "host tools: acceptance 1, zcal on OpenCV's minimum"
for side in left right; do
  for d in k1k2 k1k2p1p2 k1k2p1p2k3; do
    o=$T/cmp_${side}_$d.json
    if run 0 "$o" "$CLI" compare --dist "$d" --json "$B/data/$side.corners" &&
       "$CHK" compare "$o" >"$o.chk" 2>&1; then
      ok "compare $side $d: $(grep -E 'dfx|dcx|dk|dRMS' "$o.chk" | sed 's/ *ok *//;s/ (<=[^)]*)//' | tr -s ' ' | paste -sd ';' -)"
    else
      cat "$o.chk" >>"$o.err" 2>/dev/null
      bad "compare $side $d" "$o.err"
    fi
  done
done
# Board coordinates rounded to float for zcal too (OpenCV takes cv::Point3f): with a
# 0.02423 square (not a float) the two RMS agree to rounding, not to 1e-6.
o=$T/cmp_square.json
if run 0 "$TD/square.corners" "$CLI" detect -q --square 0.02423 "$IMG"/left0[1-6].jpg &&
   run 0 "$o" "$CLI" compare --json "$TD/square.corners" &&
   "$PY" -c 'import json, sys
j = json.load(open(sys.argv[1])); d = abs(j["zcal"]["rms"] - j["opencv"]["rms"])
print("%.2g" % d); sys.exit(0 if d < 1e-12 else 1)' "$o" >"$o.chk" 2>&1; then
  ok "compare, square 0.02423: |dRMS| $(cat "$o.chk") px (bound 1e-12): both fed float32 board points and pixels"
else cat "$o.chk" >>"$o.err" 2>/dev/null; bad "compare square 0.02423" "$o.err"; fi
o=$T/cmp_text.txt
if run 0 "$o" "$CLI" compare --repeat 3 "$B/data/left.corners" && has "$o" "verdict: AGREE" &&
   has "$o" "cv::setNumThreads(1)" && has "$o" "median of 3"; then ok "compare table: AGREE, single-threaded OpenCV named"
else bad "compare table" "$o.err"; fi
o=$T/cmp_cut.txt
if run 1 "$o" "$CLI" compare --cv-iter 1 "$B/data/left.corners" && has "$o" "verdict: DISAGREE"; then
  ok "compare exits 1 when OpenCV is cut to 1 iteration (the verdict can fail)"
else bad "compare --cv-iter 1 must disagree" "$o.err"; fi
o=$T/cmp_rep.json
if run 0 "$o" "$CLI" compare --repeat 5 --json "$B/data/right.corners" &&
   [ "$("$CHK" get "$o" zcal.repeat)" = 5 ] && [ "$("$CHK" get "$o" opencv.repeat)" = 5 ] &&
   [ "$("$CHK" get "$o" opencv.threads)" = 1 ] && [ "$("$CHK" get "$o" agree)" = true ]; then
  ok "compare --repeat 5 --json: both sides timed 5 times, OpenCV on 1 thread, agree"
else bad "compare --repeat 5 --json" "$o.err"; fi

# 1930 views: OpenCV's dense normal matrix would pass 1 GiB, so it is not run;
# that is no verdict (exit 3), not a disagreement.
"$CLI" synth --board 2x2 --views 1930 --seed 3 --noise 0.1 -o "$TD/large.corners"
o=$T/cmp_large.txt
if run 3 "$o" "$CLI" compare "$TD/large.corners" && has "$o" "OpenCV was not run: its dense normal matrix for 1930 views" &&
   has "$o" "verdict: none: OpenCV was not run" && ! has "$o" "DISAGREE" && ! has "$o.err" "disagree" &&
   has "$o.err" "no verdict" && run 3 "$o.json" "$CLI" compare --json "$TD/large.corners" &&
   [ "$("$CHK" get "$o.json" judged)" = false ] && [ "$("$CHK" get "$o.json" agree)" = null ] &&
   [ "$("$CHK" get "$o.json" opencv.status)" = too_large_for_opencv ]; then
  ok "compare, 1930 views (too large for OpenCV's dense solver): 'OpenCV was not run' and why, no verdict, exit 3"
else bad "compare with OpenCV not run" "$o.err"; fi
# 4-point views: OpenCV's sigma^2 divides by N - p < 0, its standard deviations are NaN.
"$CLI" synth --board 2x2 --views 10 --seed 3 --noise 0.1 -o "$TD/quads.corners"
o=$T/cmp_nan.txt
if run 1 "$o" "$CLI" compare "$TD/quads.corners" && has "$o" "n/a (NaN)" &&
   [ -z "$(grep -i nan "$o" | grep -v 'n/a (NaN)')" ] && has "$o" "N - p = 40 - 69 <= 0" &&
   has "$o" "verdict: DISAGREE" && ! has "$o" "AGREE: every" &&
   run 1 "$o.json" "$CLI" compare --json "$TD/quads.corners" && [ "$("$CHK" get "$o.json" agree)" = false ]; then
  ok "compare, 4-point views: OpenCV's NaN standard deviations print as n/a with the reason, never agreement (exit 1)"
else bad "compare with NaN from OpenCV" "$o.err"; fi

for f in --fix-aspect --fix-principal-point "--dist none"; do
  o=$T/cmp_flag_$(echo "$f" | tr -dc 'a-z').json
  # shellcheck disable=SC2086
  if run 0 "$o" "$CLI" compare $f --json "$B/data/left.corners" && [ "$("$CHK" get "$o" agree)" = true ] &&
     "$CHK" compare "$o" >"$o.chk" 2>&1; then ok "compare $f: equivalent OpenCV flags, agree"
  else cat "$o.chk" >>"$o.err" 2>/dev/null; bad "compare $f" "$o.err"; fi
done

echo "host tools: acceptance 2, float build against double build"
for side in left right; do
  for d in k1k2 k1k2p1p2 k1k2p1p2k3; do
    a=$T/cal_${side}_$d.json; f=$T/cal32_${side}_$d.json
    if run 0 "$a" "$CLI" calibrate --dist "$d" --json "$B/data/$side.corners" &&
       run 0 "$f" "$CLI32" calibrate --dist "$d" --json "$B/data/$side.corners" &&
       "$CHK" f32 "$a" "$f" >"$f.chk" 2>&1; then
      ok "f32 $side $d: $(grep -E 'dfx|dcx|dRMS' "$f.chk" | sed 's/ *ok *//;s/ (<=[^)]*)//' | tr -s ' ' | paste -sd ';' -)"
    else
      cat "$f.chk" >>"$f.err" 2>/dev/null
      bad "f32 $side $d" "$f.err"
    fi
  done
done
o=$T/cmp32.txt
if run 0 "$o" "$CLI32" compare "$B/data/left.corners" && has "$o" "zcal (float)" && has "$o" "verdict: AGREE"; then
  ok "zcal-cli-f32 compare agrees with OpenCV within the float tolerances"
else bad "zcal-cli-f32 compare" "$o.err"; fi

echo "host tools: acceptance 3, skew"
for side in left right; do
  a=$T/cal_${side}_k1k2p1p2k3.json; s=$T/skew_$side.json
  if run 0 "$s" "$CLI" calibrate --skew --json "$B/data/$side.corners" && "$CHK" skew "$a" "$s" >"$s.chk" 2>&1; then
    ok "skew $side: $(grep -E 'skew estimated|RMS with' "$s.chk" | sed 's/ *ok *//' | tr -s ' ' | paste -sd ';' -)"
  else
    cat "$s.chk" >>"$s.err" 2>/dev/null
    bad "skew $side" "$s.err"
  fi
done
o=$T/cmp_skew.json
if run 0 "$o" "$CLI" compare --skew --json "$B/data/left.corners" && [ "$("$CHK" get "$o" opencv.camera.skew)" = null ] &&
   [ "$("$CHK" get "$o" judged)" = false ] && run 0 "$T/cmp_skew.txt" "$CLI" compare --skew "$B/data/left.corners" &&
   has "$T/cmp_skew.txt" "n/a (no skew)" && has "$T/cmp_skew.txt" "not judged"; then
  ok "compare --skew: OpenCV's skew is null / 'n/a', no verdict"
else bad "compare --skew" "$o.err"; fi

echo "host tools: acceptance 4, malformed files refused (exit 2, line named)"
# Each fixture says on its first line what is expected: '# expect: LINE: MESSAGE'.
printf '\211PNG\r\n\032\n\000\000\000\rIHDR\000\000\002\200' >"$T/png_header.corners"
echo '# expect: 1: invalid byte 0x89 at column 1' >"$T/png_header.expect"
awk 'BEGIN { for (i = 0; i < 256; i++) printf "%c", i }' >"$T/all_bytes.corners"
echo '# expect: 1: invalid byte 0x00 at column 1' >"$T/all_bytes.expect"
{ printf 'image_size 640 480\n'; sed -n '/^left01/p' "$B/data/left.corners" | head -n 20; printf 'left01.jpg 2 2 3'; } >"$T/cut.corners"
echo '# expect: 22: truncated line' >"$T/cut.expect"
{ head -n 40 "$B/data/left.corners"; printf 'left01.jpg 0 0 244.4 94.1\0garbage\n'; } >"$T/nul.corners"
echo '# expect: 41: invalid byte 0x00' >"$T/nul.expect"
for f in "$H"/bad/*.corners "$T"/*.corners; do
  if [ -f "${f%.corners}.expect" ]; then exp=$(sed -n '1s/^# expect: //p' "${f%.corners}.expect")
  else exp=$(sed -n '1s/^# expect: //p' "$f"); fi
  line=${exp%%:*}; msg=${exp#*: }
  name=$(basename "$f" .corners)
  o=$T/bad_$name.out
  where="$f:$line: "; [ "$line" = 0 ] && where="$f: "
  if run 2 "$o" "$CLI" calibrate "$f" && [ ! -s "$o" ] && has "$o.err" "$where" && has "$o.err" "$msg" &&
     has "$o.err" "file refused"; then
    ok "$name: exit 2, '$(head -n 1 "$o.err" | cut -c1-110)'"
  else
    echo "expected: $where... $msg; stdout was $(wc -c <"$o") bytes" >>"$o.err"
    bad "$name" "$o.err"
  fi
done
o=$T/bad_compare.out
if run 2 "$o" "$CLI" compare --json "$H/bad/nan.corners" && [ ! -s "$o" ]; then ok "compare refuses a malformed file too (exit 2, nothing on stdout)"
else bad "compare on a malformed file" "$o.err"; fi
o=$T/bad_stdin.out
if run 2 "$o" sh -c "\"$CLI\" calibrate - <\"$H/bad/split_view.corners\"" && has "$o.err" "-:9: view 'a' is split"; then
  ok "corner file on stdin ('-'), refusal names the line"
else bad "stdin" "$o.err"; fi
o=$T/bad_missing.out
if run 2 "$o" "$CLI" calibrate "$T/does-not-exist.corners" && has "$o.err" "cannot read"; then ok "missing file: exit 2"
else bad "missing file" "$o.err"; fi

echo "host tools: inputs read as bounded streams, named by type"
# Endless streams run under timeout and a memory bound, so that a reader that
# slurps fails the test instead of the machine.
o=$T/in_stdin_cap.out
if run 2 "$o" timeout 10 sh -c 'ulimit -v 4194304; yes "# c" | ZCAL_CLI_MAX_INPUT_BYTES=100000 "$1" calibrate -' sh "$CLI" &&
   has "$o.err" "cannot read stdin: more than the input limit of 100000 bytes (lowered by ZCAL_CLI_MAX_INPUT_BYTES)"; then
  ok "endless stdin ('yes | calibrate -'): stopped at the input limit, lowered to 100000 bytes, exit 2"
else bad "stdin without a bound" "$o.err"; fi
o=$T/in_file_cap.out
if run 2 "$o" env ZCAL_CLI_MAX_INPUT_BYTES=1000 "$CLI" calibrate "$L" &&
   has "$o.err" "cannot read $L: it has $(wc -c <"$L" | tr -d ' ') bytes, more than the input limit of 1000 bytes"; then
  ok "a file over the limit: refused before reading, with its size and the limit"
else bad "file over the limit" "$o.err"; fi
o=$T/in_bad_limit.out
if run 2 "$o" env ZCAL_CLI_MAX_INPUT_BYTES=1e6 "$CLI" calibrate "$L" && has "$o.err" "ZCAL_CLI_MAX_INPUT_BYTES='1e6'"; then
  ok "a malformed ZCAL_CLI_MAX_INPUT_BYTES is refused by name"
else bad "malformed input limit" "$o.err"; fi
F=$TD/left.fifo
mkfifo "$F"
timeout 10 sh -c 'cat "$1" >"$2"' sh "$L" "$F" &
wpid=$!
o=$T/in_fifo.json
if run 0 "$o" "$CLI" calibrate --json "$F" && "$CHK" same "$T/cal_left_k1k2p1p2k3.json" "$o" 0 >"$o.chk" 2>&1; then
  ok "a FIFO (named pipe) is read as a stream: the same calibration as the file"
else cat "$o.chk" >>"$o.err" 2>/dev/null; bad "FIFO input" "$o.err"; fi
kill "$wpid" 2>/dev/null
wait "$wpid" 2>/dev/null
o=$T/in_devnull.out
if run 2 "$o" "$CLI" calibrate /dev/null && has "$o.err" "/dev/null: empty input (0 bytes)"; then
  ok "/dev/null: refused as an empty input"
else bad "/dev/null input" "$o.err"; fi
o=$T/in_dir.out
if run 2 "$o" "$CLI" calibrate "$T" && has "$o.err" "cannot read $T: is a directory"; then ok "a directory: refused as a directory"
else bad "directory input" "$o.err"; fi
o=$T/in_zero.out
if run 2 "$o" timeout 10 sh -c 'ulimit -v 4194304; exec "$1" calibrate /dev/zero' sh "$CLI" &&
   has "$o.err" "/dev/zero:1: invalid byte 0x00 at column 1 (a NUL byte: binary data"; then
  ok "a character device (/dev/zero, endless NULs): read as a stream, refused at line 1 at once"
else bad "character device input" "$o.err"; fi
head -c 4000000 /dev/zero >"$TD/zeros.corners"
o=$T/in_zeros.out
if run 2 "$o" "$CLI" calibrate "$TD/zeros.corners" &&
   has "$o.err" "zeros.corners:1: invalid byte 0x00 at column 1 (a NUL byte: binary data, not a text corner file)"; then
  ok "4 MB of NUL bytes: refused at line 1 as binary data"
else bad "file of zeros" "$o.err"; fi
# The same 4 MB through a pipe with a 1 MB limit: a reader that stops at the
# first bad line never reaches the limit.
o=$T/in_zeros_pipe.out
if run 2 "$o" sh -c 'head -c 4000000 /dev/zero | ZCAL_CLI_MAX_INPUT_BYTES=1000000 "$1" calibrate -' sh "$CLI" &&
   has "$o.err" "-:1: invalid byte 0x00 at column 1" && ! has "$o.err" "input limit"; then
  ok "4 MB of NUL bytes on stdin under a 1 MB limit: refused at line 1 before the limit (reading stops at once)"
else bad "zeros through a pipe" "$o.err"; fi
tr '\n' '\r' <"$L" >"$TD/left_cr.corners"
awk '{ printf "%s\r\n", $0 }' "$L" >"$TD/left_crlf.corners"
o=$T/in_cr.json
if run 0 "$o" "$CLI" calibrate --json "$TD/left_cr.corners" && "$CHK" same "$T/cal_left_k1k2p1p2k3.json" "$o" 0 >"$o.chk" 2>&1 &&
   run 0 "$o.crlf" "$CLI" calibrate --json "$TD/left_crlf.corners" &&
   "$CHK" same "$T/cal_left_k1k2p1p2k3.json" "$o.crlf" 0 >>"$o.chk" 2>&1 &&
   run 2 "$o.bad" sh -c 'printf "image_size 640 480\ra 0 0 1 1\ra 1 0 x 1\r" | "$1" calibrate -' sh "$CLI" &&
   has "$o.bad.err" "-:3: u: 'x' is not a number"; then
  ok "CR-only (old Mac) and CRLF line ends: the same calibration as LF; a refusal counts CR lines"
else cat "$o.chk" >>"$o.err" 2>/dev/null; bad "CR and CRLF line ends" "$o.err"; fi

echo "host tools: acceptance 4, views the library refuses"
S=$T/synth8.corners
"$CLI" synth --views 8 --seed 3 --noise 0.1 -o "$S"
cat "$S" "$H"/views/*.corners >"$T/mixed.corners"
refused=""
for f in "$H"/views/*.corners; do refused="$refused $(sed -n '1s/^# expect-refused: \([^ ]*\) \([^ ]*\).*/\1 \2/p' "$f")"; done
o=$T/mixed.json
# shellcheck disable=SC2086
if run 0 "$o" "$CLI" calibrate --json "$T/mixed.corners" && "$CHK" refused "$o" $refused >"$o.chk" 2>&1 &&
   run 0 "$T/synth8.json" "$CLI" calibrate --json "$S" && "$CHK" same "$T/synth8.json" "$o" 1e-12 >>"$o.chk" 2>&1; then
  ok "6 bad views refused by name/status ($refused ), the 8 good ones give the same result as alone"
else
  cat "$o.chk" >>"$o.err" 2>/dev/null
  bad "refused views" "$o.err"
fi
run 0 "$T/mixed.txt" "$CLI" calibrate "$T/mixed.corners"
allnamed=yes
for f in "$H"/views/*.corners; do
  set -- $(sed -n '1s/^# expect-refused: \([^ ]*\) \([^ ]*\).*/\1 \2/p' "$f")
  has "$o.err" "view $1 refused: $2 (" || allnamed="no ($1)"
done
has "$T/mixed.txt" "view fold refused: ZCAL_ERR_DEGENERATE_VIEW (" || allnamed="no (table)"
if [ "$allnamed" = yes ]; then ok "each refused view named (stderr with --json, else the table) with zcal_status_str's name"
else bad "refused views on stderr: $allnamed" "$o.err"; fi
o=$T/mixed_cmp.json
if run 0 "$o" "$CLI" compare --json "$T/mixed.corners" && [ "$("$CHK" get "$o" agree)" = true ]; then
  ok "compare on the same file: OpenCV gets the 8 views zcal kept, they agree"
else bad "compare with refused views" "$o.err"; fi
"$CLI" synth --views 1 --seed 3 -o "$T/synth1.corners"
cat "$T/synth1.corners" "$H"/views/*.corners >"$T/few.corners"
o=$T/few.json
if run 3 "$o" "$CLI" calibrate --json "$T/few.corners" && [ "$("$CHK" get "$o" status)" = ZCAL_ERR_TOO_FEW_VIEWS ] &&
   [ "$("$CHK" get "$o" rms)" = null ] && has "$o.err" "view fold refused"; then
  ok "1 good view left: exit 3, status ZCAL_ERR_TOO_FEW_VIEWS, no numbers"
else bad "too few views left" "$o.err"; fi
{ echo "image_size 640 480"; cat "$H"/views/*.corners; } >"$T/none.corners"
o=$T/none.txt
if run 3 "$o" "$CLI" calibrate "$T/none.corners" && has "$o" "ZCAL_ERR_TOO_FEW_VIEWS" && ! has "$o" "status ok"; then
  ok "every view refused: exit 3"
else bad "every view refused" "$o.err"; fi
# A small file asking for a huge workspace (one 65535-point view and 2000 one-point
# views: 2001 x 65535 points of workspace, ~4 GiB): refused with a message, no crash.
awk 'BEGIN { print "image_size 640 480"; for (i = 0; i < 65535; i++) printf "big %d %d 1 1\n", i % 256, int(i / 256);
             for (v = 0; v < 2000; v++) printf "tiny%d 0 0 1 1\n", v }' >"$T/huge.corners"
o=$T/huge.txt
if run 3 "$o" "$CLI" calibrate "$T/huge.corners" && has "$o" "workspace_too_large" && has "$o.err" "calibration failed"; then
  ok "a file asking for ~4 GiB of workspace: exit 3 with a message"
else bad "huge workspace" "$o.err"; fi

# A valid view of exactly 4 points (the documented minimum) is accepted.
# (a 2x2 board seen by the same synthetic camera, so the view is consistent with the others)
{ cat "$S"; "$CLI" synth --board 2x2 --views 1 --seed 4 | sed -n 's/^view01 /quad /p'; } >"$T/quad.corners"
o=$T/quad.json
if run 0 "$o" "$CLI" calibrate --json "$T/quad.corners" && [ "$("$CHK" get "$o" refused_views)" = "[]" ] &&
   [ "$("$CHK" get "$o" views.8.name)" = quad ]; then
  ok "a valid view of exactly 4 points is accepted"
else bad "4-point view" "$o.err"; fi

echo "host tools: outputs"
o=$T/out.txt
P=$T/plots
mkdir -p "$P"
if run 0 "$o" "$CLI" calibrate -o "$T/left.yml" --ros "$T/left_ros.yaml" --plots "$P" --images "$IMG" "$B/data/left.corners" &&
   has "$T/left.yml" "camera_matrix" && has "$T/left.yml" "distortion_coefficients" &&
   png "$P/rms_per_view.png" && png "$P/residuals.png" && png "$P/distortion.png"; then
  ok "calibrate -o YAML --ros YAML --plots: files written"
else bad "calibrate outputs" "$o.err"; fi
A=$T/aon
mkdir -p "$A"
printf 'old\n' >"$A/keep.yml"
chmod 640 "$A/keep.yml"
o=$T/out_aon.txt
if run 2 "$o" "$CLI" calibrate -o "$A/good.yml" --plots "$A/p" --ros "$T/no-such-dir/r.yaml" "$L" &&
   has "$o.err" "cannot write $T/no-such-dir/r.yaml: folder $T/no-such-dir: No such file or directory" &&
   has "$o.err" "no output file written" && ! has "$o.err" "wrote" && [ "$(ls -A "$A")" = keep.yml ]; then
  ok "-o good.yml --plots DIR --ros into a missing folder: exit 2, none written (no YAML, no folder, no temporary file)"
else ls -A "$A" >>"$o.err"; bad "outputs all or nothing" "$o.err"; fi
o=$T/out_keep.txt
if run 2 "$o" "$CLI" calibrate -o "$A/keep.yml" --ros "$A" "$L" && has "$o.err" "cannot write $A: is a directory" &&
   [ "$(cat "$A/keep.yml")" = old ] &&
   run 2 "$o.dup" "$CLI" calibrate -o "$A/dup.yml" --ros "$A/./dup.yml" "$L" && has "$o.dup.err" "the same file as" &&
   [ "$(ls -A "$A")" = keep.yml ]; then
  ok "a directory as a target, one file for two outputs: refused, the existing target left as it was"
else bad "targets refused" "$o.err"; fi
R=$T/rollback
mkdir -p "$R"
printf 'old yml\n' >"$R/a.yml"
printf 'old ros\n' >"$R/r.yaml"
o=$T/out_rollback.txt
if ZCAL_CLI_TEST_FAIL_RENAME=1 run 2 "$o" "$CLI" calibrate -o "$R/a.yml" --ros "$R/r.yaml" "$L" &&
   has "$o.err" "rolled back" && has "$o.err" "no output file written" &&
   [ "$(cat "$R/a.yml")" = "old yml" ] && [ "$(cat "$R/r.yaml")" = "old ros" ] &&
   [ "$(ls -A "$R" | tr '\n' ' ')" = "a.yml r.yaml " ]; then
  ok "the second rename fails (test hook): the first target renamed back to its old content, no file left behind"
else ls -lA "$R" >>"$o.err"; bad "rename roll-back" "$o.err"; fi
o=$T/out_sigpipe.txt
# stdout is a pipe whose reading end is closed before the program starts
if "$PY" -c 'import os, subprocess, sys
r, w = os.pipe(); os.close(r)
sys.exit(subprocess.run(sys.argv[1:], stdout=w).returncode)' "$CLI" calibrate --json -o "$R/p.yml" "$L" \
   >"$o" 2>"$o.err"; then rc=0; else rc=$?; fi
if [ "$rc" = 2 ] && has "$o.err" "cannot write stdout: Broken pipe" && [ ! -e "$R/p.yml" ] &&
   [ "$(ls -A "$R" | tr '\n' ' ')" = "a.yml r.yaml " ]; then
  ok "stdout a closed pipe: exit 2 naming it (no SIGPIPE death), no output or temporary file left"
else echo "exit $rc" >>"$o.err"; bad "closed pipe on stdout" "$o.err"; fi
o=$T/out_replace.txt
if run 0 "$o" "$CLI" calibrate -o "$A/keep.yml" --ros /dev/null "$L" && has "$A/keep.yml" "camera_matrix" &&
   [ "$(stat -c %a "$A/keep.yml")" = 640 ] && [ "$(ls -A "$A")" = keep.yml ] && [ -c /dev/null ] &&
   has "$o.err" "wrote /dev/null"; then
  ok "a target replaced by rename keeps its permissions; /dev/null is written to, not replaced"
else ls -lA "$A" >>"$o.err"; bad "replacing outputs" "$o.err"; fi
if [ -c /dev/full ]; then
  o=$T/out_full.txt
  if run 2 "$o" "$CLI" calibrate -o /dev/full "$L" && has "$o.err" "cannot write /dev/full: No space left on device" &&
     ! has "$o.err" "wrote" && run 2 "$o.u" "$CLI" undistort --camera "$A/keep.yml" -o /dev/full "$IMG/left01.jpg" &&
     has "$o.u.err" "cannot write /dev/full: No space left on device"; then
    ok "calibrate -o /dev/full, undistort -o /dev/full: exit 2 naming the write error, no 'wrote'"
  else bad "-o /dev/full" "$o.err"; fi
  o=$T/out_stdout.txt
  if run 2 "$o" sh -c '"$1" calibrate --json "$2" >/dev/full' sh "$CLI" "$L" &&
     has "$o.err" "cannot write stdout: No space left on device" &&
     run 2 "$o.s" sh -c '"$1" synth >/dev/full' sh "$CLI" && has "$o.s.err" "cannot write stdout" &&
     run 2 "$o.h" sh -c '"$1" --help >/dev/full' sh "$CLI" && has "$o.h.err" "cannot write stdout"; then
    ok "stdout on /dev/full (calibrate --json, synth, --help): exit 2 naming stdout"
  else bad "stdout write errors" "$o.err"; fi
  o=$T/out_stdout_files.txt
  if run 2 "$o" sh -c '"$1" calibrate -o "$2" "$3" >/dev/full' sh "$CLI" "$A/s.yml" "$L" && [ ! -e "$A/s.yml" ] &&
     run 2 "$o.d" "$CLI" detect -q -o /dev/full --draw "$A/draw" "$IMG/left01.jpg" && [ ! -e "$A/draw" ] &&
     [ "$(ls -A "$A")" = keep.yml ]; then
    ok "stdout or -o failing: the other outputs are not written either (calibrate -o, detect --draw)"
  else ls -A "$A" >>"$o.err"; bad "outputs with a failing stream" "$o.err"; fi
else
  printf '  SKIP  write errors on /dev/full (no /dev/full here)\n'
fi

o=$T/undist.txt
fx=$("$CHK" get "$T/cal_left_k1k2p1p2k3.json" camera.fx)
if run 0 "$o" "$CLI" undistort --camera "$T/left.yml" -o "$T/left01_undistorted.png" "$IMG/left01.jpg" &&
   png "$T/left01_undistorted.png" &&
   awk -v want="$fx" '/camera from/ { split($0, a, "= "); split(a[2], v, " "); d = v[1] - want; if (d < 0) d = -d;
                        exit !(d <= 1e-12 * want) }' "$o.err"; then
  ok "undistort reads the YAML back through cv::FileStorage (fx as written: $fx)"
else bad "undistort / YAML read-back" "$o.err"; fi
o=$T/undist_bad.txt
if run 2 "$o" "$CLI" undistort --camera "$T/left.yml" -o "$T/x.png" "$P/residuals.png" && has "$o.err" "calibration is for 640x480"; then
  ok "undistort refuses an image of another size"
else bad "undistort size check" "$o.err"; fi
if run 2 "$T/undist_garbage.txt" "$CLI" undistort --camera "$H/bad/nan.corners" -o "$T/x.png" "$IMG/left01.jpg"; then
  ok "undistort refuses a camera file that is not a calibration"
else bad "undistort with a non-YAML camera" "$T/undist_garbage.txt.err"; fi
# The system interpreter (scripts/deps.sh core installs python3 and python3-yaml),
# not whichever python3 comes first on PATH; missing, the check fails, it does not skip.
if [ -x "$PY" ] && "$PY" -c 'import yaml' 2>"$T/ros.chk"; then
  if "$PY" - "$T/left_ros.yaml" "$fx" >"$T/ros.chk" 2>&1 <<'EOF'
import sys, yaml
d = yaml.safe_load(open(sys.argv[1]))
fx = float(sys.argv[2])
assert d["image_width"] == 640 and d["image_height"] == 480, d
assert d["distortion_model"] == "plumb_bob"
K = d["camera_matrix"]; assert K["rows"] == 3 and K["cols"] == 3 and len(K["data"]) == 9
assert abs(K["data"][0] - fx) <= 1e-12 * fx, (K["data"][0], fx)
assert len(d["distortion_coefficients"]["data"]) == 5
assert len(d["rectification_matrix"]["data"]) == 9 and len(d["projection_matrix"]["data"]) == 12
EOF
  then ok "ROS camera_info YAML parses with PyYAML, fields as ROS expects"
  else bad "ROS YAML" "$T/ros.chk"; fi
else
  echo "$PY with PyYAML is needed for this check (scripts/deps.sh core installs python3-yaml)" >>"$T/ros.chk"
  bad "ROS YAML check: no $PY with PyYAML" "$T/ros.chk"
fi

echo "host tools: the lens's valid radius"
# A k1-only fit of OpenCV's sample folds beyond every corner the boards reached
# but inside the image: returned, with the flag and the share of the image.
o=$T/valid_k1.json
if run 0 "$o" "$CLI" calibrate --dist k1 --json "$B/data/left.corners" &&
   [ "$("$CHK" get "$o" status)" = ok ] &&
   [ "$("$CHK" get "$o" flags.0)" = corners_beyond_valid_radius ] &&
   [ "$("$CHK" get "$o" valid_radius.corners_inside)" = false ] &&
   awk -v r="$("$CHK" get "$o" valid_radius.normalised)" -v d="$("$CHK" get "$o" data_radius)" \
       -v a="$("$CHK" get "$o" valid_radius.image_fraction)" 'BEGIN { exit !(r > 1.05 * d && a > 0.99 && a < 1) }'; then
  ok "--dist k1 on left*.jpg: ok, valid radius $("$CHK" get "$o" valid_radius.normalised) beyond the data $("$CHK" get "$o" data_radius), image corners flagged"
else bad "valid radius in --json" "$o.err"; fi
# A k1 k2 lens fitted with k1 alone folds inside the points: refused, and the
# message names both radii and what to do; --no-dist-check returns it flagged.
o=$T/fold.txt
"$CLI" synth --views 10 --seed 1 --camera 300,300,319.5,239.5 --dist -0.7,0.3,0,0,0 --noise 0.1 -o "$T/fold.corners" 2>/dev/null
if run 3 "$o" "$CLI" calibrate --dist k1 "$T/fold.corners" && has "$o" "ZCAL_ERR_DISTORTION_NOT_INVERTIBLE" &&
   has "$o" "folds at normalised radius" && has "$o" "that the points cover" && has "$o" "--dist k1k2" &&
   run 0 "$o.ndc" "$CLI" calibrate --dist k1 --no-dist-check --json "$T/fold.corners" &&
   has "$o.ndc" '"fold_in_data"'; then
  ok "a fold inside the data: exit 3 naming the fold and data radii; --no-dist-check flags fold_in_data"
else bad "fold inside the data" "$o.err"; fi
# undistort honours the valid radius read back from the YAML (black beyond
# it): the fitted radius (1.13) lies beyond the output's corners (0.75), so the
# image is the one without a radius; a radius of 0.5 blacks the corners out.
o=$T/valid_undist.txt
if run 0 "$o" "$CLI" calibrate --dist k1 -o "$T/left_k1.yml" "$B/data/left.corners" &&
   has "$T/left_k1.yml" "valid_radius" &&
   grep -v '^valid_radius:' "$T/left_k1.yml" > "$T/left_k1_none.yml" &&
   sed 's/^valid_radius: .*/valid_radius: 0.5/' "$T/left_k1.yml" > "$T/left_k1_05.yml" &&
   run 0 "$o.u" "$CLI" undistort --camera "$T/left_k1.yml" -o "$T/u_fit.png" "$IMG/left01.jpg" &&
   run 0 "$o.n" "$CLI" undistort --camera "$T/left_k1_none.yml" -o "$T/u_none.png" "$IMG/left01.jpg" &&
   run 0 "$o.h" "$CLI" undistort --camera "$T/left_k1_05.yml" -o "$T/u_05.png" "$IMG/left01.jpg" &&
   png "$T/u_fit.png" && png "$T/u_05.png" &&
   cmp -s "$T/u_fit.png" "$T/u_none.png" && ! cmp -s "$T/u_05.png" "$T/u_none.png"; then
  ok "the YAML carries valid_radius and undistort honours it (a smaller radius changes the picture)"
else bad "valid radius through the YAML" "$o.err"; fi
# A hand-written camera (no valid_radius, as in OpenCV's own files) whose k1 = -1
# folds at 1/sqrt(3) = 0.5774, inside the image: drawn within the fold, the rest
# black, said on stderr. With the principal point far outside the image nothing
# of it lies within the radius: refused, nothing written.
camera_yaml() {  # K1 CX
  printf '%%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n'
  printf 'camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 536., 0., %s, 0., 536., 235., 0., 0., 1. ]\n' "$2"
  printf 'distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ %s, 0., 0., 0., 0. ]\n' "$1"
}
camera_yaml -1 342. >"$T/fold_k1.yml"
camera_yaml -1 -1500. >"$T/fold_off.yml"
o=$T/undist_fold.txt
if run 0 "$o" "$CLI" undistort --camera "$T/fold_k1.yml" -o "$T/u_fold.png" "$IMG/left01.jpg" && png "$T/u_fold.png" &&
   has "$o.err" "of the output lies beyond the lens's valid radius 0.5774 (normalised, 309.5 px from the principal point)" &&
   has "$o.err" "has no valid_radius" &&
   run 2 "$o.off" "$CLI" undistort --camera "$T/fold_off.yml" -o "$T/u_off.png" "$IMG/left01.jpg" &&
   has "$o.off.err" "beyond the lens's valid radius 0.5774" && has "$o.off.err" "would be entirely black" &&
   [ ! -e "$T/u_off.png" ]; then
  ok "undistort, k1 = -1 folding inside the image: drawn within radius 0.5774, how much is black said; all black: exit 2"
else bad "undistort with a folding lens" "$o.err"; fi

echo "host tools: undistort through the library (map, streaming remap), --check against OpenCV"
o=$T/uchk.txt
if run 0 "$o" "$CLI" undistort --check --camera "$T/left.yml" -o "$T/u_chk.png" "$IMG/left01.jpg" &&
   has "$o" "verdict: AGREE" && png "$T/u_chk.png" && cmp -s "$T/u_chk.png" "$T/left01_undistorted.png" &&
   run 0 "$o.json" "$CLI" undistort --check --json --camera "$T/left.yml" -o "$T/u_chk.png" "$IMG/left01.jpg" &&
   [ "$("$CHK" get "$o.json" check.agree)" = true ] && [ "$("$CHK" get "$o.json" step)" = 16 ] &&
   run 0 "$o.f32" "$CLI32" undistort --check --camera "$T/left.yml" -o "$T/u_chk32.png" "$IMG/left01.jpg" &&
   has "$o.f32" "verdict: AGREE"; then
  ok "undistort --check left01 (step 16): map error $("$CHK" get "$o.json" check.map_error.max | cut -c1-6) px, within 1 grey level: remap $("$CHK" get "$o.json" check.remap_alone.within_1 | cut -c1-7), map+remap $("$CHK" get "$o.json" check.map_and_remap.within_1 | cut -c1-7); float build agrees"
else bad "undistort --check" "$o.err"; fi
o=$T/uchk_tight.txt
if run 1 "$o" "$CLI" undistort --check --max-map-error 1e-6 --camera "$T/left.yml" -o "$T/u_tight.png" "$IMG/left01.jpg" &&
   has "$o" "verdict: DISAGREE" && has "$o.err" "disagree; map error" && png "$T/u_tight.png"; then
  ok "undistort --check with a map threshold below the measured error: DISAGREE, exit 1 (the verdict can fail), image written"
else bad "undistort --check must be able to fail" "$o.err"; fi
o=$T/ualpha
if run 0 "$o.0" "$CLI" undistort --alpha 0 --check --json --camera "$T/left.yml" -o "$T/u_a0.png" "$IMG/left01.jpg" &&
   run 0 "$o.1" "$CLI" undistort --alpha 1 --check --json --camera "$T/left.yml" -o "$T/u_a1.png" "$IMG/left01.jpg" &&
   png "$T/u_a0.png" && png "$T/u_a1.png" && ! cmp -s "$T/u_a0.png" "$T/u_a1.png" &&
   [ "$("$CHK" get "$o.0" check.agree)" = true ] && [ "$("$CHK" get "$o.1" check.agree)" = true ] &&
   has "$o.0.err" "zcal_undistort_new_camera, alpha 0" &&
   awk -v a0="$("$CHK" get "$o.0" output_camera.fx)" -v a1="$("$CHK" get "$o.1" output_camera.fx)" \
       -v out0="$("$CHK" get "$o.0" outside_input)" -v out1="$("$CHK" get "$o.1" outside_input)" \
       'BEGIN { exit !(a0 > a1 && 10 * out0 < out1) }'; then
  ok "undistort --alpha 0 / 1: fx $("$CHK" get "$o.0" output_camera.fx | cut -c1-7) / $("$CHK" get "$o.1" output_camera.fx | cut -c1-7), output pixels outside the input $("$CHK" get "$o.0" outside_input) / $("$CHK" get "$o.1" outside_input) (black borders); both agree with OpenCV"
else bad "undistort --alpha" "$o.0.err"; fi
o=$T/ustep
if run 0 "$o.8" "$CLI" undistort --step 8 --check --json --camera "$T/left.yml" -o "$T/u_s8.png" "$IMG/left01.jpg" &&
   run 0 "$o.32" "$CLI" undistort --step 32 --check --json --camera "$T/left.yml" -o "$T/u_s32.png" "$IMG/left01.jpg" &&
   [ "$("$CHK" get "$o.8" check.agree)" = true ] && [ "$("$CHK" get "$o.32" check.agree)" = true ] &&
   [ "$("$CHK" get "$o.8" nodes.0)" = 81 ] && [ "$("$CHK" get "$o.32" nodes.0)" = 21 ] &&
   awk -v a="$("$CHK" get "$o.8" check.map_error.max)" -v c="$("$CHK" get "$o.32" check.map_error.max)" \
       'BEGIN { exit !(a < c) }'; then
  ok "undistort --step 8 / 32: map error $("$CHK" get "$o.8" check.map_error.max | cut -c1-7) / $("$CHK" get "$o.32" check.map_error.max | cut -c1-7) px, both agree"
else bad "undistort --step" "$o.8.err"; fi
badopt=""
for a in "--step 12" "--step 128" "--alpha 1.5" "--alpha -0.1" "--alpha x"; do
  # shellcheck disable=SC2086
  run 2 "$T/uopt.txt" "$CLI" undistort $a --camera "$T/left.yml" -o "$T/u_opt.png" "$IMG/left01.jpg" &&
    [ ! -e "$T/u_opt.png" ] && [ -s "$T/uopt.txt.err" ] || badopt="$badopt '$a'"
done
if [ -z "$badopt" ]; then ok "undistort --step 12 / 128, --alpha 1.5 / -0.1 / x: refused, exit 2, nothing written"
else bad "undistort bad options:$badopt" "$T/uopt.txt.err"; fi

echo "host tools: pose (zcal_pose_planar beside cv::solvePnP)"
o=$T/pose.json
if run 0 "$o" "$CLI" pose --json --camera "$T/left.yml" "$L" && [ "$("$CHK" get "$o" agree)" = true ] &&
   [ "$("$CHK" get "$o" views_solved)" = 13 ] && "$CHK" pose "$o" 1e-6 >"$o.chk" 2>&1 &&
   run 0 "$o.txt" "$CLI" pose --camera "$T/left.yml" "$L" && has "$o.txt" "verdict: AGREE"; then
  ok "pose left (13 views): $(grep -E 'drot|dt ' "$o.chk" | sed 's/ *ok *//;s/ (<=[^)]*)//' | tr -s ' ' | paste -sd ';' -), AGREE"
else cat "$o.chk" >>"$o.err" 2>/dev/null; bad "pose left" "$o.err"; fi
o=$T/pose32.json
if run 0 "$o" "$CLI32" pose --json --camera "$T/left.yml" "$L" && [ "$("$CHK" get "$o" agree)" = true ] &&
   "$CHK" pose "$o" 1e-4 >"$o.chk" 2>&1; then
  ok "zcal-cli-f32 pose left: $(grep -E 'drot|dt ' "$o.chk" | sed 's/ *ok *//;s/ (<=[^)]*)//' | tr -s ' ' | paste -sd ';' -), AGREE"
else cat "$o.chk" >>"$o.err" 2>/dev/null; bad "pose f32" "$o.err"; fi
# The fixtures of tests/host/views are refused as calibration views; for a pose
# the lens matters: edge_on's pixels lie on one line, but undistorted they
# do not, and its pose is solved, with two near-equal solutions (ambiguous);
# OpenCV settles in the worse one, zcal's second. coincident repeats one of its
# four distinct points: for a pose that is a repeated measurement, solved.
cat "$L" "$H"/views/*.corners >"$TD/pose_mixed.corners"
o=$T/pose_mixed.txt
if run 0 "$o" "$CLI" pose --camera "$T/left.yml" "$TD/pose_mixed.corners" && has "$o" "verdict: AGREE" &&
   has "$o" "view few refused: ZCAL_ERR_TOO_FEW_POINTS (" && has "$o" "view collinear refused: ZCAL_ERR_COLLINEAR (" &&
   ! has "$o" "view coincident refused" && has "$o" "view bowtie refused: ZCAL_ERR_BEHIND_CAMERA (" &&
   grep -E -q "^  edge_on .* yes .*\(zcal's 2nd\)" "$o" &&
   run 0 "$o.json" "$CLI" pose --json --camera "$T/left.yml" "$TD/pose_mixed.corners" &&
   [ "$("$CHK" get "$o.json" views_solved)" = 15 ] && has "$o.json.err" "view fold refused: ZCAL_ERR_BEHIND_CAMERA" &&
   "$CHK" refused "$o.json" bowtie ZCAL_ERR_BEHIND_CAMERA collinear ZCAL_ERR_COLLINEAR \
     few ZCAL_ERR_TOO_FEW_POINTS fold ZCAL_ERR_BEHIND_CAMERA >"$o.chk" 2>&1 && "$CHK" pose "$o.json" 1e-6 >>"$o.chk" 2>&1; then
  ok "pose: 4 views the library refuses named with their status (table; stderr with --json); edge_on ambiguous, OpenCV in zcal's 2nd solution; coincident solved; the rest agree"
else cat "$o.chk" >>"$o.err" 2>/dev/null; bad "pose refused views" "$o.err"; fi
{ echo "image_size 640 480"; for f in "$H"/views/*.corners; do case $f in *edge_on*|*coincident*) ;; *) cat "$f" ;; esac; done; } >"$TD/pose_none.corners"
o=$T/pose_bad
if run 2 "$o.cam" "$CLI" pose --camera "$T/no-such.yml" "$L" && has "$o.cam.err" "cannot read $T/no-such.yml" &&
   [ ! -s "$o.cam" ] && run 2 "$o.cor" "$CLI" pose --camera "$T/left.yml" "$H/bad/nan.corners" &&
   has "$o.cor.err" "nan.corners:" && has "$o.cor.err" "file refused" && [ ! -s "$o.cor" ] &&
   "$CLI" synth --views 2 --size 800x600 -o "$TD/pose_800.corners" &&
   run 2 "$o.size" "$CLI" pose --camera "$T/left.yml" "$TD/pose_800.corners" && has "$o.size.err" "is for 800x600 images" &&
   run 3 "$o.none" "$CLI" pose --camera "$T/left.yml" "$TD/pose_none.corners" && has "$o.none" "verdict: not judged" &&
   has "$o.none.err" "no verdict (exit 3)"; then
  ok "pose: a missing camera, a malformed corner file, another image size: exit 2 naming the problem; no view solved: exit 3"
else bad "pose bad input" "$o.cam.err"; fi

echo "host tools: synth"
"$CLI" synth --views 6 --seed 9 --noise 0.3 -o "$T/s9a.corners"
"$CLI" synth --views 6 --seed 9 --noise 0.3 -o "$T/s9b.corners"
"$CLI" synth --views 6 --seed 10 --noise 0.3 -o "$T/s10.corners"
if cmp -s "$T/s9a.corners" "$T/s9b.corners" && ! cmp -s "$T/s9a.corners" "$T/s10.corners"; then
  ok "synth: same seed, same file; another seed, another file"
else bad "synth determinism"; fi
"$CLI" synth --views 10 --seed 5 --lens wide -o "$T/truth.corners"
o=$T/truth.json
if run 0 "$o" "$CLI" calibrate --json "$T/truth.corners" && "$CHK" truth "$T/truth.corners" "$o" 1e-10 >"$o.chk" 2>&1; then
  ok "noise-free synth (wide lens): double recovers the truth within 1e-10"
else cat "$o.chk" >>"$o.err"; bad "truth double" "$o.err"; fi
o=$T/truth32.json
if run 0 "$o" "$CLI32" calibrate --json "$T/truth.corners" && "$CHK" truth "$T/truth.corners" "$o" 1e-5 >"$o.chk" 2>&1; then
  ok "noise-free synth (wide lens): float recovers the truth within 1e-5"
else cat "$o.chk" >>"$o.err"; bad "truth float" "$o.err"; fi
"$CLI" synth --views 10 --seed 6 --camera 800,790,330,250,2.5 --dist -0.1,0.02 -o "$T/skewtruth.corners"
o=$T/skewtruth.json
if run 0 "$o" "$CLI" calibrate --skew --dist k1k2 --json "$T/skewtruth.corners" &&
   "$CHK" truth "$T/skewtruth.corners" "$o" 1e-10 >"$o.chk" 2>&1; then
  ok "noise-free synth with skew 2.5 px: --skew recovers it within 1e-10"
else cat "$o.chk" >>"$o.err"; bad "skew truth" "$o.err"; fi
# Robust mode: 12 points moved by 15..30 px in 648 (noise 0.2 px); the model is exact (k1 k2).
"$CLI" synth --views 12 --seed 8 --noise 0.2 --outliers 12 --dist -0.28,0.09 -o "$T/outl.corners"
o=$T/outl_robust.json
if run 0 "$o" "$CLI" calibrate --robust --dist k1k2 --json "$T/outl.corners" &&
   run 0 "$T/outl_plain.json" "$CLI" calibrate --dist k1k2 --json "$T/outl.corners" &&
   awk -v n="$("$CHK" get "$o" outliers)" -v r="$("$CHK" get "$o" rms)" -v p="$("$CHK" get "$T/outl_plain.json" rms)" \
     'BEGIN { exit !(n >= 12 && n <= 14 && r < 0.3 && p > 2) }' &&
   "$CHK" sigma "$T/outl.corners" "$o" 4 >"$o.chk" 2>&1; then
  ok "--robust: $("$CHK" get "$o" outliers) points rejected (12 planted), RMS $("$CHK" get "$o" rms | cut -c1-6) px (plain: $("$CHK" get "$T/outl_plain.json" rms | cut -c1-5)), truth within 4 std devs"
else cat "$o.chk" >>"$o.err" 2>/dev/null; bad "robust" "$o.err"; fi
o=$T/outl_cmp.json
if run 0 "$o" "$CLI" compare --robust --dist k1k2 --json "$T/outl.corners" && [ "$("$CHK" get "$o" judged)" = true ] &&
   [ "$("$CHK" get "$o" agree)" = true ] && [ "$("$CHK" get "$o" opencv.points_used)" = "$("$CHK" get "$o" zcal.points_used)" ]; then
  ok "compare --robust: OpenCV on the $("$CHK" get "$o" opencv.points_used) points zcal kept, they agree"
else bad "compare --robust" "$o.err"; fi
if run 2 "$T/synth_bad.txt" "$CLI" synth --board 9y6; then ok "synth --board 9y6: exit 2"
else bad "synth bad board" "$T/synth_bad.txt.err"; fi
if run 2 "$T/synth_fold.txt" "$CLI" synth --lens wide --dist -0.32,0.11,0,0,-0.017 && has "$T/synth_fold.txt.err" "folds inside the image"; then
  ok "synth refuses a lens that folds inside the image"
else bad "synth folding lens" "$T/synth_fold.txt.err"; fi

echo "host tools: calibrate flags views far above the median view RMS, with the cause"
# From left.corners: in left03.jpg the pixels of corners (3,2) and (4,2) swapped (grid order);
# in left05.jpg corner (3,2) moved onto (4,2) (merged); in left07.jpg corner (3,2) moved 12 px
# (one outlier).
awk 'function pt(n, k) { return $1 == n && idx[n] == k }
     /^left0[357].jpg / { idx[$1]++ }
     pt("left03.jpg", 22) { sx = $2; sy = $3; su = $4; sv = $5; next }
     pt("left03.jpg", 23) { print $1, sx, sy, $4, $5; print $1, $2, $3, su, sv; next }
     pt("left05.jpg", 22) { getline nxt; split(nxt, q, " "); print $1, $2, $3, q[4] + 0.001, q[5]; print nxt; idx[$1]++; next }
     pt("left07.jpg", 22) { print $1, $2, $3, $4 + 8.5, $5 + 8.5; next }
     { print }' "$L" >"$TD/flags.corners"
o=$T/cal_flags.txt
if run 0 "$o" "$CLI" calibrate "$TD/flags.corners" && has "$o" "3 view(s) flagged: RMS above 3 x the median view RMS" &&
   grep -q "left03.jpg .*<< FLAGGED .*x median: grid order" "$o" &&
   grep -q "left05.jpg .*<< FLAGGED .*x median: merged corners" "$o" &&
   grep -q "left07.jpg .*<< FLAGGED .*x median: outlier points" "$o" &&
   has "$o" "left05.jpg: merged corners: (3,2)-(4,2) 0.00" &&
   has "$o" "left03.jpg: grid order: the cell at (3,1) is folded or not convex" &&
   has "$o" "left07.jpg: outlier points: 1 of its 54 points carry the error" &&
   [ "$(grep -c '<< FLAGGED' "$o")" = 3 ]; then
  ok "calibrate: a view with swapped, one with merged corners and one with an outlier flagged in the table, each with its cause"
else bad "calibrate flags (table)" "$o.err"; fi
o=$T/cal_flags.json
if run 0 "$o" "$CLI" calibrate --json "$TD/flags.corners" &&
   has "$o.err" "zcal-cli: warning: view left05.jpg flagged: RMS" && [ "$(grep -c 'warning: view' "$o.err")" = 3 ] &&
   "$PY" - "$o" >"$o.chk" 2>&1 <<'EOF'
import json, sys
j = json.load(open(sys.argv[1]))
v = {x["name"]: x for x in j["views"]}
assert j["flagged_views"] == 3, j["flagged_views"]
assert v["left03.jpg"]["flag"]["cause"] == "grid order", v["left03.jpg"]
assert v["left05.jpg"]["flag"]["cause"] == "merged corners"
assert v["left07.jpg"]["flag"]["cause"] == "outlier points"
assert v["left05.jpg"]["spacing_ratio"] < 0.001 and v["left01.jpg"]["spacing_ratio"] > 0.8
others = [x for n, x in v.items() if n not in ("left03.jpg", "left05.jpg", "left07.jpg")]
assert all(x["flag"] is None and x["rms_ratio"] < 3 for x in others)
assert all(x["rms"] > 3 * j["median_view_rms"] for n, x in v.items() if x["flag"])
assert j["flag_rule"] == "view RMS > 3 x median view RMS and > 0.01 px, or corners merged or out of order"
EOF
then ok "calibrate --json: flag, cause, rms_ratio, spacing_ratio per view; the rule; a warning per flagged view on stderr"
else cat "$o.chk" >>"$o.err"; bad "calibrate flags (JSON)" "$o.err"; fi
o=$T/cmp_flags.json
if run 0 "$o" "$CLI" compare --json "$TD/flags.corners" && [ "$(grep -c 'warning: view .* flagged' "$o.err")" = 3 ] &&
   "$PY" -c 'import json, sys
z = json.load(open(sys.argv[1]))["zcal"]; sys.exit(0 if z["flagged_views"] == 3 else 1)' "$o"; then
  ok "compare --json: the same three flags, on stderr and in zcal's side of the JSON"
else bad "compare flags" "$o.err"; fi
if run 0 "$o.clean" "$CLI" calibrate "$L" && ! has "$o.clean" "FLAGGED" && ! has "$o.clean" "flagged"; then
  ok "calibrate: OpenCV's left views, detected with the per-corner window: no view flagged"
else bad "calibrate left: no flags" "$o.clean.err"; fi

echo "host tools: detect"
D=$T/draw
o=$T/det.corners
if run 0 "$o" "$CLI" detect --pattern 9x6 --draw "$D" "$IMG/left01.jpg" "$IMG/left02.jpg" "$IMG/right03.jpg" &&
   [ "$(grep -c '^left01.jpg ' "$o")" = 54 ] && [ "$(grep -c '^right03.jpg ' "$o")" = 54 ] &&
   has "$o" "left01.jpg 0 0 244.41716 94.1302" && has "$o.err" "[3/3]" &&
   has "$o" "cornerSubPix window auto (0.3 x neighbour distance, 2..11)" &&
   has "$o.err" "detect: wrote 3 views (162 corners) to stdout" && [ "$(tail -n 1 "$o.err")" = "detect: wrote 3 views (162 corners) to stdout" ] &&
   png "$D/left01.png" && png "$D/right03.png"; then
  ok "detect (classic): 54 corners per image, the example point of docs/DESIGN.md section 5, progress, overlays, last line says what was written"
else bad "detect classic" "$o.err"; fi
o=$T/det_sb.corners
if run 0 "$o" "$CLI" detect --detector sb "$IMG/left03.jpg" "$IMG/left06.jpg" "$IMG/left12.jpg" &&
   [ "$(grep -c '^left03.jpg ' "$o")" = 54 ] && [ "$(grep -c '^left12.jpg ' "$o")" = 54 ] &&
   run 0 "$T/det_sb.parse" "$CLI" calibrate --dist k1k2 "$o"; then
  ok "detect --detector sb: 54 corners per image, file parses and calibrates"
else bad "detect sb" "$o.err"; fi
o=$T/det_larger.corners
if run 0 "$o" "$CLI" detect --detector sb --larger --pattern 7x5 "$IMG/left01.jpg" "$IMG/left03.jpg" &&
   has "$o.err" "left01.jpg: 54 corners (a 6x9 board)" && [ "$(grep -c '^left03.jpg ' "$o")" = 54 ] &&
   has "$o" "findChessboardCornersSB, CALIB_CB_LARGER, pattern 7x5" && has "$o" "left01.jpg 5 8 " &&
   run 2 "$o.bad" "$CLI" detect --larger "$IMG/left01.jpg" && has "$o.bad.err" "--larger needs --detector sb"; then
  ok "detect --detector sb --larger --pattern 7x5: the whole 9x6 board (54 corners, its own size named); --larger alone: exit 2"
else bad "detect --larger" "$o.err"; fi
# OpenCV's left views scaled to 0.35 (squares of about 12 px): a fixed 11 window (23 px,
# OpenCV's samples) pulls corners onto their neighbours' saddles; the per-corner window does not.
SC=$TD/scaled
mkdir -p "$SC"
for f in "$IMG"/left0[1-9].jpg "$IMG"/left1[1-4].jpg; do
  "$B/host/tests/render_board" scale "$f" "$SC/$(basename "$f" .jpg)s.png" 0.35 || bad "render_board scale $f"
done
o=$T/det_merge11.corners
if run 0 "$o" "$CLI" detect --subpix-win 11 --draw "$T/det_merge11.draw" -o "$o.out" "$SC"/*.png &&
   nref=$(grep -c "warning: view refused" "$o.err") && [ "$nref" -ge 8 ] &&
   grep -q "detect: warning: view refused: .*: merged corners: ([0-9],[0-9])-([0-9],[0-9]) .* px apart, local spacing .* px (less than 0.5 of it)" "$o.err" &&
   grep -q "view refused: .*: grid order: the cell at ([0-9],[0-9]) is folded or not convex" "$o.err" &&
   has "$o.err" "$nref refused" && png "$T/det_merge11.draw/left01s.png" &&
   run 0 "$o.auto" "$CLI" detect -o "$o.auto.out" "$SC"/*.png && ! has "$o.auto.err" "refused:" &&
   run 0 "$o.json" "$CLI" calibrate --json "$o.auto.out" &&
   "$PY" -c 'import json, sys
v = json.load(open(sys.argv[1]))["views"]
m = min(x["spacing_ratio"] for x in v); print("%d views, smallest spacing ratio %.3f" % (len(v), m)); sys.exit(0 if m >= 0.25 and len(v) >= 8 else 1)' "$o.json" >"$o.chk"; then
  ok "detect on views with 12-px squares: --subpix-win 11 merges or misorders corners, $nref views refused, each named with the pair or cell (overlays drawn); the per-corner window: none refused, $(cat "$o.chk")"
else cat "$o.chk" >>"$o.err" 2>/dev/null; bad "detect merged corners" "$o.err"; fi
o=$T/det_merge_keep.corners
if run 0 "$o" "$CLI" detect --subpix-win 11 --no-view-check -o "$o.out" "$SC"/*.png &&
   has "$o.err" "; kept (--no-view-check) although: merged corners:" && ! has "$o.err" "warning: view refused" &&
   run 0 "$o.cal" "$CLI" calibrate --dist k1k2 "$o.out" && grep -q "<< FLAGGED: merged corners" "$o.cal" &&
   grep -q "<< FLAGGED: grid order" "$o.cal"; then
  ok "detect --no-view-check keeps them (said per view); calibrate then flags them with the cause merged corners"
else bad "detect --no-view-check" "$o.err"; fi
G=$T/grey.pgm  # 640x480 mid-grey: no board in it
{ printf 'P5\n640 480\n255\n'; head -c 307200 /dev/zero | tr '\0' '\200'; } >"$G"
o=$T/det_skip.corners
if run 0 "$o" "$CLI" detect "$IMG/left04.jpg" "$G" && has "$o.err" "detect: skipped $G: no 9x6 board found" &&
   [ "$(grep -c '^left04.jpg ' "$o")" = 54 ] && ! has "$o" "grey.pgm"; then
  ok "detect: an image without a board is reported and skipped"
else bad "detect skip" "$o.err"; fi
if run 3 "$T/det_none.corners" "$CLI" detect "$G"; then ok "detect: no board anywhere: exit 3"
else bad "detect no board" "$T/det_none.corners.err"; fi
# Images of another size or unreadable: skipped with a warning each, the rest written (exit 0);
# --strict writes nothing (exit 2); nothing usable at all: exit 3, and the last line says so.
o=$T/det_size.corners
if run 0 "$o" "$CLI" detect -o "$o.out" "$IMG/left05.jpg" "$P/rms_per_view.png" "$H/bad/nan.corners" "$IMG/left06.jpg" &&
   grep -q "$P/rms_per_view.png: [0-9]*x[0-9]*, not 640x480 (2 of the 3 readable images), skipped" "$o.err" &&
   grep -q "detect: warning: image of another size: $P/rms_per_view.png ([0-9]*x[0-9]*) (skipped)" "$o.err" &&
   has "$o.err" "$H/bad/nan.corners: cannot read the image (not an image OpenCV can decode), skipped" &&
   has "$o.err" "detect: warning: cannot read $H/bad/nan.corners (not an image OpenCV can decode) (skipped)" &&
   run 0 "$o.nf" "$CLI" detect "$IMG/left05.jpg" "$T/no-such-image.png" &&
   has "$o.nf.err" "$T/no-such-image.png: cannot open: No such file or directory, skipped" &&
   has "$o.nf.err" "detect: warning: cannot read $T/no-such-image.png (No such file or directory) (skipped)" &&
   ! has "$o.nf.err" "WARN" &&
   has "$o.err" "board found and kept in 2 of 4 images (0 without a board, 0 refused, 1 unreadable, 1 of another size)" &&
   [ "$(tail -n 1 "$o.err")" = "detect: wrote 2 views (108 corners) to $o.out" ] &&
   [ "$(grep -c '^left0[56].jpg ' "$o.out")" = 108 ]; then
  ok "detect: an image of another size and an unreadable one are skipped with a warning each, the rest written (exit 0)"
else bad "detect size / unreadable" "$o.err"; fi
o=$T/det_oddfirst.corners
if run 0 "$o" "$CLI" detect "$P/rms_per_view.png" "$IMG/left05.jpg" "$IMG/left06.jpg" && has "$o" "image_size 640 480" &&
   [ "$(grep -c '^left0[56].jpg ' "$o")" = 108 ] && grep -q "rms_per_view.png: [0-9]*x[0-9]*, not 640x480 (2 of the 3 readable images), skipped" "$o.err"; then
  ok "detect: the odd-sized image first: the size most images have is kept, not the first image's"
else bad "detect odd image first" "$o.err"; fi
o=$T/det_args
if run 2 "$o.1" "$CLI" detect --pattern 2x2 "$IMG/left05.jpg" && has "$o.1.err" "3..200 inner corners each (OpenCV's detectors need 3)" &&
   run 2 "$o.2" "$CLI" detect --pattern 12x4 --square 1e5 "$IMG/left05.jpg" && has "$o.2.err" "beyond the corner file's 1e6 board units" &&
   run 2 "$o.3" "$CLI" detect --detector sb --subpix-win 5 "$IMG/left05.jpg" && has "$o.3.err" "--subpix-win is for the classic detector" &&
   run 2 "$o.4" "$CLI" board --pattern 2x2 -o "$T/b22.png" && has "$o.4.err" "3..200 inner corners each" && [ ! -e "$T/b22.png" ] &&
   run 0 "$o.5" "$CLI" detect --help && has "$o.5" "detect exit status:" &&
   has "$o.5" "0 a corner file was written, also when some images were skipped"; then
  ok "detect: --pattern 2x2, corners beyond 1e6 board units, --subpix-win with sb refused (exit 2, named); board 2x2 too; --help gives detect's exit statuses"
else bad "detect argument checks" "$o.1.err"; fi
# A PNG whose header claims 40000 x 40000 pixels: OpenCV refuses to decode it (it throws); that image only is skipped.
"$PY" -c 'import struct, sys, zlib
ihdr = struct.pack(">IIBBBBB", 40000, 40000, 8, 0, 0, 0, 0)
chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
sys.stdout.buffer.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IEND", b""))' >"$TD/huge.png"
o=$T/det_huge.corners
if run 0 "$o" "$CLI" detect "$IMG/left05.jpg" "$TD/huge.png" && [ "$(grep -c '^left05.jpg ' "$o")" = 54 ] &&
   grep -q "detect: warning: cannot read $TD/huge.png (.*) (skipped)" "$o.err"; then
  ok "detect: an image OpenCV refuses to decode (a 40000x40000 PNG header) is skipped with the reason, the rest written"
else bad "detect huge image" "$o.err"; fi
o=$T/det_strict.corners
if run 2 "$o" "$CLI" detect --strict -o "$o.out" "$IMG/left05.jpg" "$P/rms_per_view.png" && [ ! -e "$o.out" ] &&
   [ "$(tail -n 1 "$o.err")" = "zcal-cli: detect: nothing written: --strict, and 1 image(s) could not be read or are of another size" ]; then
  ok "detect --strict: an image of another size: exit 2, nothing written, said on the last line"
else bad "detect --strict" "$o.err"; fi
o=$T/det_sizeopt.corners
if run 3 "$o" "$CLI" detect --size 900x1020 -o "$o.out" "$IMG/left05.jpg" && [ ! -e "$o.out" ] &&
   has "$o.err" "640x480, not 900x1020 (--size), skipped" &&
   [ "$(tail -n 1 "$o.err")" = "zcal-cli: detect: nothing written: no usable board in any of the 1 images" ] &&
   run 2 "$o.bad" "$CLI" detect --size 640 "$IMG/left05.jpg" && has "$o.bad.err" "--size must be WxH"; then
  ok "detect --size: images of another size skipped, nothing usable: exit 3 and the last line says nothing was written; --size 640: exit 2"
else bad "detect --size" "$o.err"; fi
if run 2 "$T/det_win" "$CLI" detect --subpix-win 1 "$IMG/left05.jpg" && has "$T/det_win.err" "--subpix-win must be auto or a half side 2..50, not '1'" &&
   run 0 "$T/det_win11" "$CLI" detect --subpix-win 11 "$IMG/left05.jpg" && has "$T/det_win11" "cornerSubPix window 11,"; then
  ok "detect --subpix-win: 1 refused (exit 2, named), 11 the fixed window of OpenCV's samples (named in the file)"
else bad "detect --subpix-win" "$T/det_win.err"; fi
o=$T/det_square.corners
if run 0 "$o" "$CLI" detect --square 0.02423 "$IMG/left05.jpg" && has "$o" "left05.jpg 0.12115 0.07269 " &&
   ! grep -q '0000000' "$o"; then
  ok "detect --square 0.02423: board coordinates in shortest form (0.12115, not 0.12115000000000001)"
else bad "detect board coordinates" "$o.err"; fi

echo "host tools: command line"
if run 2 "$T/cli1" "$CLI" calibrate --no-such-option "$B/data/left.corners"; then ok "unknown option: exit 2"
else bad "unknown option" "$T/cli1.err"; fi
if run 2 "$T/cli2" "$CLI"; then ok "no command: exit 2"; else bad "no command" "$T/cli2.err"; fi
if run 2 "$T/cli3" "$CLI" calibrate --dist k9 "$B/data/left.corners"; then ok "--dist k9: exit 2"
else bad "--dist k9" "$T/cli3.err"; fi
if run 0 "$T/cli4" "$CLI" calibrate --help && has "$T/cli4" "|X|, |Y| <= 1e6" && has "$T/cli4" "1024 characters"; then
  ok "calibrate --help documents the accepted ranges"
else bad "--help" "$T/cli4.err"; fi

echo "use the calibration: agreement with OpenCV"
# Every figure is printed with its bound (the lines under each PASS / FAIL);
# the program exits 1 when one is missed.
for prog in check_use check_use_f32; do
  o=$T/$prog.txt
  if run 0 "$o" "$B/host/tests/$prog" "$B"; then ok "$prog: $(tail -n 1 "$o")"
  else bad "$prog: $(tail -n 1 "$o")" "$o.err"; fi
  grep -v '^verdict' "$o" | sed 's/^/        /'
done

# ChArUco boards, the board command: its own script, its PASS / FAIL lines counted here.
"$H/charuco.sh" "$B" >"$T/charuco.log" 2>&1
crc=$?
cat "$T/charuco.log"
cpass=$(grep -c '^  PASS  ' "$T/charuco.log") cfail=$(grep -c '^  FAIL  ' "$T/charuco.log")
pass=$((pass + cpass)) fail=$((fail + cfail))
if [ "$crc" != 0 ] && [ "$cfail" = 0 ]; then bad "tests/host/charuco.sh exited $crc" "$T/charuco.log"; fi

echo "host tools: $pass passed, $fail failed, $xfail expected failures (output in $T)"
[ "$fail" = 0 ]
