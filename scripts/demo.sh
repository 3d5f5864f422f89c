#!/bin/sh
# The body of `make demo` (mk/host.mk runs scripts/deps.sh and fetch_samples.sh
# first, then builds the tools): OpenCV's sample images left01..14.jpg ->
# corner file -> zcal calibration -> comparison with cv::calibrateCamera ->
# YAML files and pictures in BUILD/demo/.
# Usage: scripts/demo.sh [BUILD]
set -eu
B=${1:-build}
CLI=$B/zcal-cli
IMG=$B/data/opencv
D=$B/demo
rm -rf "$D"
mkdir -p "$D/corners"

echo "== 1/4 detect: OpenCV's sample images left*.jpg, 9x6 inner corners"
"$CLI" detect --pattern 9x6 --draw "$D/corners" -o "$D/left.corners" "$IMG"/left[0-9]*.jpg

echo
echo "== 2/4 calibrate with zcal (double), median time of 5 solves"
"$CLI" calibrate --repeat 5 -o "$D/left.yml" --ros "$D/left_ros.yaml" --plots "$D" --images "$IMG" \
  "$D/left.corners"

echo
echo "== 3/4 compare with OpenCV's cv::calibrateCamera, same data, same process"
"$CLI" compare --repeat 5 "$D/left.corners"

echo
echo "== 4/4 undistort left01.jpg with the zcal calibration"
"$CLI" undistort --camera "$D/left.yml" -o "$D/left01_undistorted.png" "$IMG/left01.jpg"

echo
echo "== results in $D/"
(cd "$D" && ls -1 left.corners left.yml left_ros.yaml rms_per_view.png residuals.png distortion.png \
  left01_undistorted.png && echo "corners/ ($(ls corners | wc -l) overlays: corners/left01.png ...)")
