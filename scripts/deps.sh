#!/bin/sh
# Install what zcal needs, through apt, only when something is missing.
# Usage: scripts/deps.sh GROUP...   groups: core host target all
# core:   CMocka (unit tests), clang (second compiler, fuzzing), valgrind, cppcheck,
#         cmake and pkgconf (consumer-test; pkgconf gives /usr/bin/pkg-config),
#         python3 with PyYAML (the host tests read the ROS YAML and JSON with /usr/bin/python3)
# host:   OpenCV 4.6 components, nlohmann-json, CLI11 (host tools); libopencv-contrib-dev:
#         ChArUco through OpenCV's aruco module
# target: arm-none-eabi GCC + newlib, QEMU (Cortex-M tests)
set -eu
pkgs=""
for g in "$@"; do
  case "$g" in
    core)   pkgs="$pkgs libcmocka-dev clang libclang-rt-14-dev valgrind cppcheck make gcc cmake pkgconf python3 python3-yaml" ;;
    host)   pkgs="$pkgs g++ libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-calib3d-dev libopencv-contrib-dev nlohmann-json3-dev libcli11-dev" ;;
    target) pkgs="$pkgs gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm" ;;
    all)    exec "$0" core host target ;;
    *) echo "deps.sh: unknown group '$g' (core host target all)" >&2; exit 2 ;;
  esac
done
missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "deps: installing:$missing" >&2
if [ "$(id -u)" != 0 ]; then SUDO=sudo; else SUDO=; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >&2 || true
$SUDO apt-get install -y -qq --no-install-recommends $missing >&2
