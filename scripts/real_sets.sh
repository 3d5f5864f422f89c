#!/bin/sh
# Detection and calibration on real image sets, today's detect defaults beside
# the previous ones (a fixed 11 cornerSubPix window for every corner, no view
# checks). Writes a Markdown table to OUT (default BUILD/real-sets.md) and
# prints it. Usage: scripts/real_sets.sh BUILD REAL_DIR [OUT]
#   REAL_DIR holds udacity_lane/images/*.jpg (9x6 inner corners; Udacity's
#   CarND-Advanced-Lane-Lines camera_cal/, 1280x720, two of 1281x721) and
#   udacity_gopro/images/*.jpg (8x6; Udacity's CarND-Camera-Calibration
#   calibration_wide/, a GoPro at 1280x960); OpenCV's left/right samples come
#   from BUILD/data/opencv (scripts/fetch_samples.sh).
#   `make real-sets REAL_SETS=REAL_DIR` runs it.
set -eu
B=${1:?usage: real_sets.sh BUILD REAL_DIR [OUT]}
R=${2:?usage: real_sets.sh BUILD REAL_DIR [OUT]}
OUT=${3:-$B/real-sets.md}
CLI=$B/zcal-cli
PY=/usr/bin/python3
W=$B/real-sets
for d in "$R/udacity_lane/images" "$R/udacity_gopro/images" "$B/data/opencv"; do
  [ -d "$d" ] || { echo "real_sets: $d is missing" >&2; exit 2; }
done
rm -rf "$W"
mkdir -p "$W"

# set label pattern dist images...
row() {
  set_name=$1; label=$2; pat=$3; dist=$4; shift 4
  f=$W/$set_name.$label
  case $label in
    previous) opts="--subpix-win 11 --no-view-check" ;;
    sb-larger) opts="--detector sb --larger" ;;
    *) opts="" ;;
  esac
  # shellcheck disable=SC2086
  "$CLI" detect -q --pattern "$pat" $opts -o "$f.corners" "$@" 2>"$f.detect.txt" || true
  if [ -s "$f.corners" ]; then
    "$CLI" calibrate --dist "$dist" --json "$f.corners" >"$f.json" 2>"$f.calibrate.txt" || true
    "$CLI" compare --dist "$dist" --json "$f.corners" >"$f.compare.json" 2>"$f.compare.txt" || true
  else
    : >"$f.json"
    : >"$f.compare.json"
  fi
  "$PY" - "$set_name" "$label" "$opts" "$dist" "$f" "$#" >>"$W/rows.md" <<'EOF'
import json, re, sys
name, label, opts, dist, f, n = sys.argv[1:]
det = open(f + ".detect.txt").read()
m = re.search(r"kept in (\d+) of (\d+) images(?: \((\d+) without a board, (\d+) refused, (\d+) unreadable, (\d+) of another size\))?", det)
kept, total = (m.group(1), m.group(2)) if m else ("0", n)
refused = m.group(4) if m and m.group(4) else "0"
other = int(m.group(5) or 0) + int(m.group(6) or 0) if m else 0
try:
    j = json.load(open(f + ".json"))
except ValueError:
    j = {"status": "no corner file"}
if j.get("status") != "ok":
    print(f"| {name} | {label} | {total} | {kept} | {refused} | {other} | — | — | — | — | — | {j.get('status')} | | |")
    sys.exit(0)
try:
    c = json.load(open(f + ".compare.json"))
    cmp = "%s, \\|Δfx\\|/fx %.1e" % ("AGREE" if c["agree"] else "DISAGREE",
                                   abs(c["zcal"]["camera"]["fx"] - c["opencv"]["camera"]["fx"]) / c["opencv"]["camera"]["fx"])
except (ValueError, KeyError, TypeError):
    cmp = "not compared"
v = j["views"]
r = sorted(x["rms"] for x in v)
med = j["median_view_rms"]
over = sum(1 for x in v if x["rms"] > 3 * med)
flagged = [x["name"] + " (" + x["flag"]["cause"] + ")" for x in v if x["flag"]]
sp = [x["spacing_ratio"] for x in v if x["spacing_ratio"] is not None]
print(f"| {name} | {label} | {total} | {kept} | {refused} | {other} | {min(sp) if sp else 0:.3f} | "
      f"{max(x['rms'] for x in v) / med if med > 0 else 0:.2f} | {over} | {len(flagged)} | {j['rms']:.4f} | "
      f"fx {j['camera']['fx']:.2f} ({dist}) | {cmp} |{' flagged: ' + ', '.join(flagged) if flagged else ''} |")
EOF
}

lane=$(ls "$R"/udacity_lane/images/*.jpg)
gopro=$(ls "$R"/udacity_gopro/images/*.jpg)
left=$(ls "$B"/data/opencv/left[0-9]*.jpg)
right=$(ls "$B"/data/opencv/right[0-9]*.jpg)
: >"$W/rows.md"
# shellcheck disable=SC2086
for label in default previous; do
  row udacity_lane $label 9x6 k1k2p1p2k3 $lane
  row udacity_gopro $label 8x6 k1k2p1p2 $gopro
  row opencv_left $label 9x6 k1k2p1p2k3 $left
  row opencv_right $label 9x6 k1k2p1p2k3 $right
done
# shellcheck disable=SC2086
row udacity_lane sb-larger 9x6 k1k2p1p2k3 $lane
{
  echo "| set | detect | images | views kept | refused at detect | unreadable or other size | min neighbour distance / spacing | max view RMS / median | views > 3x median | flagged | RMS px | zcal | against cv::calibrateCamera | flagged views |"
  echo "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---|"
  sort -s -t'|' -k2,2 "$W/rows.md"
  echo
  echo "detect: default = per-corner cornerSubPix window and view checks; previous = \`--subpix-win 11 --no-view-check\`"
  echo "(the defaults before; they also refused a whole run with an image of another size, so udacity_lane gave no file);"
  echo "sb-larger = \`--detector sb --larger\`. udacity_gopro is calibrated with k1k2p1p2 (with k3 the fit folds inside the data)."
} >"$OUT"
cat "$OUT"
