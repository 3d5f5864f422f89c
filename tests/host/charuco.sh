#!/bin/sh
# ChArUco boards and the board command, on synthetic camera images with a known truth.
# Usage: tests/host/charuco.sh [BUILD]   (make host-test builds what it needs; run.sh calls it)
#
#  1. render_board draws 15 views of charuco:11x8:0.02423:0.0175:DICT_5X5_100 through a
#     known distorted camera (5 of them cut by the image frame) and 4 of a 9x6 chessboard;
#  2. zcal-cli detect: every view kept, the cut ones with fewer corners; the corners
#     against the truth (RMS and largest error);
#  3. zcal-cli calibrate on them, and again with 0.2 px of Gaussian noise on every
#     corner: fx, fy within 0.1 %, cx, cy within 1 px of the truth;
#  4. zcal-cli board: the PNG's size and pHYs (dpi), the chessboard and ChArUco images
#     detected, refused sizes; views refused for too few or collinear corners; bad
#     ChArUco patterns (exit 2, naming the fault).
set -u
B=${1:-build}
CLI=$B/zcal-cli
RB=$B/host/tests/render_board
CHK=$B/host/tests/check_results
T=$B/host/test-out/charuco
PAT=charuco:11x8:0.02423:0.0175:DICT_5X5_100
rm -rf "$T"
mkdir -p "$T/img" "$T/chess"
. "$(dirname "$0")/lib.sh"  # pass, fail, ok, bad, run, has, png
# val FILE KEY: the value of KEY=... in the summary line of render_board compare
val() { tr ' ' '\n' <"$1" | sed -n "s/^$2=//p"; }
# within A B BOUND: |A - B| <= BOUND
within() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

for f in "$CLI" "$RB" "$CHK"; do
  [ -x "$f" ] || { echo "charuco.sh: $f is missing (run make host-test)"; exit 1; }
done

echo "ChArUco: rendered views through a known camera"
o=$T/render.txt
if run 0 "$o" "$RB" charuco "$PAT" "$T/img" 7 && [ "$(grep -c '^view ' "$o")" = 15 ] &&
   [ "$(grep -c 'cut by the frame' "$o")" -ge 5 ]; then
  ok "render_board: 15 views, $(grep -c 'cut by the frame' "$o") cut by the frame"
else bad "render_board charuco" "$o.err"; fi
TR=$T/img/charuco.truth
D=$T/det.corners
if run 0 "$D" "$CLI" detect --pattern "$PAT" --draw "$T/draw" -o "$D" "$T"/img/charuco_*.png &&
   has "$D.err" "board found and kept in 15 of 15 images" && has "$D" "pattern $PAT, corner k at ((k % 10) * 0.02423" &&
   [ "$(awk 'NF == 5 { print $2 }' "$D" | sort -u | paste -sd ' ' -)" = "$(awk 'BEGIN { for (k = 0; k < 10; k++) printf "%.15g\n", k * 0.02423 }' | sort -u | paste -sd ' ' -)" ] &&
   [ "$(awk 'NF == 5 { print $3 }' "$D" | sort -u | paste -sd ' ' -)" = "$(awk 'BEGIN { for (k = 0; k < 7; k++) printf "%.15g\n", k * 0.02423 }' | sort -u | paste -sd ' ' -)" ] &&
   grep -q '^charuco_01.png 0.12115 0.04846 ' "$D" && [ -s "$T/draw/charuco_11.png" ]; then
  ok "detect: 15 of 15 views kept, the pattern named, board coordinates k x 0.02423 in shortest form (0.12115, not 0.12115000000000001), overlays"
else bad "detect $PAT" "$D.err"; fi
o=$T/compare.txt
if run 0 "$o" "$RB" compare "$TR" "$D"; then
  s=$(tail -n 1 "$o")
  echo "$s" >"$o.sum"
  cut=$(val "$o.sum" cut_truth)
  # (A cut view has fewer corners than the board's by construction: only the kept count is a check.)
  if [ "$(val "$o.sum" views)" = 15 ] && [ "$cut" -ge 5 ] && [ "$(val "$o.sum" cut_kept)" = "$cut" ]; then
    ok "cut views: $cut of $cut kept, with $(grep '(cut)' "$o" | sed 's/^view \([^:]*\): \([0-9]*\) corners.*/\2/' | paste -sd ' ' -) of the board's 70 corners"
  else bad "cut views: $s" "$o"; fi
  # Bounds: OpenCV 4.6's own ChArUco corners are 0.5 px off in u and v (RMS 0.69 px here).
  rms=$(val "$o.sum" rms_px); mx=$(val "$o.sum" max_px)
  found=$(val "$o.sum" corners) inside=$(val "$o.sum" corners_truth)
  if [ "$(val "$o.sum" unmatched)" = 0 ] && [ "$(val "$o.sum" far)" = 0 ] && within "$rms" 0 0.1 && within "$mx" 0 0.5 &&
     [ "$((found * 10))" -ge "$((inside * 9))" ]; then
    ok "corners against the truth: $found of $inside in the images found (>= 90%), none mislabelled; RMS $rms px (<= 0.1), max $mx px (<= 0.5)"
  else bad "corners against the truth: $s" "$o"; fi
else bad "render_board compare" "$o.err"; fi

# The truth camera: "# truth fx fy cx cy k1 k2 p1 p2 k3: ..."
set -- $(sed -n 's/^# truth fx fy cx cy k1 k2 p1 p2 k3: //p' "$TR")
tfx=${1:-0} tfy=${2:-0} tcx=${3:-0} tcy=${4:-0}
# calib NAME CORNERS: calibrate, fx fy within 0.1 %, cx cy within 1 px
calib() {
  o=$T/cal_$1.json
  if run 0 "$o" "$CLI" calibrate --json "$2"; then
    fx=$("$CHK" get "$o" camera.fx) fy=$("$CHK" get "$o" camera.fy)
    cx=$("$CHK" get "$o" camera.cx) cy=$("$CHK" get "$o" camera.cy)
    e=$(awk -v fx="$fx" -v fy="$fy" -v cx="$cx" -v cy="$cy" -v a="$tfx" -v b="$tfy" -v c="$tcx" -v d="$tcy" \
        'BEGIN { printf "fx %+.4f %%, fy %+.4f %%, cx %+.3f px, cy %+.3f px", 100*(fx-a)/a, 100*(fy-b)/b, cx-c, cy-d }')
    if within "$fx" "$tfx" "$(awk -v f="$tfx" 'BEGIN { print f * 0.001 }')" &&
       within "$fy" "$tfy" "$(awk -v f="$tfy" 'BEGIN { print f * 0.001 }')" &&
       within "$cx" "$tcx" 1 && within "$cy" "$tcy" 1; then
      ok "calibrate ($1): $e (bounds 0.1 %, 1 px); RMS $("$CHK" get "$o" rms | cut -c1-6) px"
    else bad "calibrate ($1): $e (bounds 0.1 %, 1 px)" "$o.err"; fi
  else bad "calibrate ($1)" "$o.err"; fi
}
calib detected "$D"
if run 0 "$T/perturb.txt" "$RB" perturb "$D" "$T/noisy.corners" 0.2 11; then calib "detected + 0.2 px noise" "$T/noisy.corners"
else bad "render_board perturb" "$T/perturb.txt.err"; fi

echo "ChArUco: a chessboard through the same camera"
o=$T/chess.corners
if run 0 "$T/chess/render.txt" "$RB" chess 9x6 0.025 "$T/chess" 8 &&
   run 0 "$o" "$CLI" detect --pattern 9x6 --square 0.025 -o "$o" "$T"/chess/chess_*.png &&
   run 0 "$o.cmp" "$RB" compare "$T/chess/chess.truth" "$o" --flip && tail -n 1 "$o.cmp" >"$o.sum" &&
   [ "$(val "$o.sum" corners)" = 216 ] && [ "$(val "$o.sum" unmatched)" = 0 ] && within "$(val "$o.sum" rms_px)" 0 0.1; then
  ok "detect 9x6 (classic) on 4 rendered views: 216 corners, RMS $(val "$o.sum" rms_px) px (<= 0.1), max $(val "$o.sum" max_px) px"
else bad "chessboard renders" "$o.err"; fi

echo "board: printable board images"
# pnginfo FILE: "W H PPM_X PPM_Y UNIT" when every chunk's CRC is right and pHYs follows IHDR
pnginfo() {
  /usr/bin/python3 -c 'import struct, sys, zlib
d = open(sys.argv[1], "rb").read()
assert d[:8] == b"\x89PNG\r\n\x1a\n"
at, chunks = 8, []
while at < len(d):
    n, = struct.unpack(">I", d[at:at + 4]); t = d[at + 4:at + 8]; body = d[at + 8:at + 8 + n]
    crc, = struct.unpack(">I", d[at + 8 + n:at + 12 + n])
    assert zlib.crc32(t + body) & 0xffffffff == crc, t
    chunks.append((t, body)); at += 12 + n
assert chunks[0][0] == b"IHDR" and chunks[1][0] == b"pHYs" and chunks[-1][0] == b"IEND"
w, h = struct.unpack(">II", chunks[0][1][:8]); px, py, u = struct.unpack(">IIB", chunks[1][1])
print(w, h, px, py, u)' "$1"
}
o=$T/board_cb.txt
if run 0 "$o" "$CLI" board --pattern 9x6 --square-mm 25 --dpi 300 --margin-mm 10 -o "$T/cb.png" && pnginfo "$T/cb.png" >"$o.info" 2>>"$o.err"; then
  set -- $(cat "$o.info")
  # 10x7 squares of round(25 * 300 / 25.4) = 295 px, margins of round(10 * 300 / 25.4) = 118 px
  ew=$(awk 'BEGIN { s = int(25 * 300 / 25.4 + 0.5); m = int(10 * 300 / 25.4 + 0.5); print 10 * s + 2 * m, 7 * s + 2 * m }')
  if [ "$1 $2" = "$ew" ] && within "$1" "$(awk 'BEGIN { print 270 * 300 / 25.4 }')" 6 &&
     within "$2" "$(awk 'BEGIN { print 195 * 300 / 25.4 }')" 4.5 && [ "$3" = "$4" ] && [ "$5" = 1 ] &&
     within "$(awk -v p="$3" 'BEGIN { print p * 0.0254 }')" 300 0.01 &&
     has "$o.err" "board: wrote $T/cb.png ($1 x $2 px, " && has "$o.err" "mm at 300 dpi)"; then
    ok "board 9x6, 25 mm, 300 dpi: $1 x $2 px (squares 295 px; (270 x 195 mm) * 300 / 25.4 = 3189 x 2303), pHYs $3 px/m = 300 dpi, CRCs right"
  else bad "board 9x6 size or pHYs: $(cat "$o.info")" "$o.err"; fi
else bad "board 9x6" "$o.err"; fi
# 3186 x 2301: the board in [118, 3068) x [118, 2183); the caption in the bottom margin only,
# the quarter of the margin below the board white, the side and top margins white.
if [ "$("$RB" range "$T/cb.png" 0 2183 3186 2213)" = "255 255" ] && [ "$("$RB" range "$T/cb.png" 0 0 3186 118)" = "255 255" ] &&
   [ "$("$RB" range "$T/cb.png" 3068 0 3186 2301)" = "255 255" ] && [ "$("$RB" range "$T/cb.png" 0 0 118 2183)" = "255 255" ] &&
   [ "$("$RB" range "$T/cb.png" 118 2213 3068 2301 | cut -d' ' -f1)" -lt 128 ]; then
  ok "board: the caption is in the bottom margin and clear of the board (30 px of white between)"
else bad "board caption placement"; fi
o=$T/board_cb.corners
if run 0 "$o" "$CLI" detect --pattern 9x6 "$T/cb.png" && [ "$(grep -c '^cb.png ' "$o")" = 54 ] &&
   run 0 "$o.def" "$CLI" board --pattern 9x6 --square-mm 25 --dpi 300 -o "$T/cbdef.png" &&
   has "$o.def.err" "margin 295 px" && ! has "$o.def.err" "note:"; then
  ok "findChessboardCorners finds the 54 corners of the chessboard image board wrote"
else bad "detect on board 9x6" "$o.err"; fi
o=$T/board_ch.txt
if run 0 "$o" "$CLI" board --pattern "$PAT" --square-mm 24 --dpi 150 -o "$T/ch.png" && has "$o.err" "squares of 142 px = 24.045 mm" &&
   run 0 "$o.corners" "$CLI" detect --pattern charuco:11x8:0.02423:0.0175:5x5_100 "$T/ch.png" &&
   [ "$(grep -c '^ch.png ' "$o.corners")" = 70 ] && has "$o.corners" "pattern $PAT,"; then
  ok "the ChArUco image board wrote: all 70 corners detected (dictionary given as 5x5_100); its square (142 px at 150 dpi = 24.045 mm) said"
else bad "board / detect ChArUco" "$o.err"; fi

echo "ChArUco: refused views and patterns"
# Only the first two rows of squares kept: the corners between them, one line of the board.
m=$(awk 'BEGIN { print int(10 * 150 / 25.4 + 0.5) }')
o=$T/refused.corners
if run 0 "$T/mask.txt" "$RB" mask "$T/ch.png" "$T/row.png" 0 0 100000 $((m + 2 * 142 + 10)) &&
   run 0 "$T/small.txt" "$RB" mask "$T/ch.png" "$T/small.png" 0 0 $((m + 3 * 142 + 10)) $((m + 3 * 142 + 10)) &&
   run 0 "$o" "$CLI" detect --pattern "$PAT" "$T/row.png" "$T/ch.png" &&
   has "$o.err" "row.png: 10 ChArUco corners, all on one line of the board (corners collinear), skipped" &&
   has "$o.err" "detect: skipped $T/row.png: 10 ChArUco corners, all on one line" && [ "$(grep -c '^ch.png ' "$o")" = 70 ] &&
   ! has "$o" "row.png" &&
   run 3 "$o.small" "$CLI" detect --pattern "$PAT" "$T/small.png" &&
   grep -q "small.png: [0-5] ChArUco corners (fewer than 6)" "$o.small.err" &&
   run 2 "$o.tiny" "$CLI" board --pattern charuco:3x3:1:0.7:DICT_4X4_50 --square-mm 20 --dpi 150 -o "$T/tiny.png" &&
   has "$o.tiny.err" "4 inner corners, fewer than the 6 a view needs" && [ ! -e "$T/tiny.png" ]; then
  ok "views of one line of corners or of fewer than 6 corners skipped, with the reason; the others kept"
else bad "refused views" "$o.err"; cat "$o.small.err" 2>/dev/null | sed 's/^/        /'; fi
n=0
for c in "charuco:11x8:0.03:0.04:DICT_5X5_100|marker '0.04': a decimal number above 0 and at most 0.95 of the square side" \
            "charuco:12x10:0.03:0.022:DICT_4X4_50|DICT_4X4_50 holds 50 markers, a 12x10 board needs 60" \
            "charuco:11x8:0.03:0.022:DICT_9X9_10|dictionary 'DICT_9X9_10' unknown; OpenCV's are DICT_4X4_50" \
            "charuco:2x8:0.03:0.022:DICT_5X5_100|squares '2x8': COLSxROWS with 3..100 squares each" \
            "charuco:11x8:0.03:0.022|a ChArUco pattern is charuco:COLSxROWS:SQUARE:MARKER:DICT" \
            "charuco:11x8:inf:0.022:DICT_5X5_100|square 'inf': a decimal number in 1e-6..1e5" \
            "charuco:5x5:1:0.99999999:DICT_4X4_50|at most 0.95 of the square side"; do
  p=${c%%|*} msg=${c#*|}
  n=$((n + 1))
  o=$T/badpat$n.txt
  if ! run 2 "$o" "$CLI" detect --pattern "$p" "$T/ch.png" || ! has "$o.err" "$msg"; then bad "bad pattern $p" "$o.err"; n=-100; fi
done
[ "$n" -gt 0 ] && ok "7 bad ChArUco patterns refused, exit 2, each naming the field at fault and what is accepted"
if run 2 "$T/lc.txt" "$CLI" detect --pattern "$PAT" --square 2 "$T/ch.png" &&
   has "$T/lc.txt.err" "--square, --detector, --subpix-win and --larger are for chessboards"; then
  ok "detect: --square with a ChArUco pattern refused (the pattern gives the square), exit 2"
else bad "charuco with --square" "$T/lc.txt.err"; fi
o=$T/board_big.txt
if run 2 "$o" "$CLI" board --pattern 9x6 --square-mm 1000 --dpi 1200 -o "$T/big.png" && has "$o.err" "at most 20000 a side" &&
   [ ! -e "$T/big.png" ] &&
   run 2 "$o.small" "$CLI" board --pattern 9x6 --square-mm 2 --dpi 100 -o "$T/tiny.png" &&
   has "$o.small.err" "is 8 pixels; at least 10 are needed" && [ ! -e "$T/tiny.png" ] &&
   run 2 "$o.zero" "$CLI" board --square-mm 0 -o "$T/zero.png" && [ ! -e "$T/zero.png" ] &&
   run 2 "$o.mk" "$CLI" board --pattern charuco:5x5:1:0.3:DICT_7X7_50 --square-mm 10 --dpi 100 -o "$T/mk.png" &&
   has "$o.mk.err" "at least 18 pixels are needed"; then
  ok "board: an image over 20000 px a side, squares under 10 px, --square-mm 0, markers too small: exit 2, nothing written"
else bad "board bad sizes" "$o.err"; for f in "$o.small.err" "$o.zero.err" "$o.mk.err"; do [ -f "$f" ] && sed 's/^/        /' "$f"; done; fi

if run 0 "$T/help_detect.txt" "$CLI" detect --help && has "$T/help_detect.txt" "charuco:COLSxROWS:SQUARE:MARKER:DICT" &&
   run 0 "$T/help_board.txt" "$CLI" board --help && has "$T/help_board.txt" "--square-mm" && has "$T/help_board.txt" "--dpi"; then
  ok "detect --help gives the ChArUco pattern form; board --help its options"
else bad "--help" "$T/help_detect.txt.err"; fi

echo "charuco.sh: $pass passed, $fail failed (output in $T)"
[ "$fail" = 0 ]
