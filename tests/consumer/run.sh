#!/bin/sh
# make consumer-test: tests/consumer/consumer.c built and run against every way
# a project gets zcal, each out of tree in $BUILD/consumer/, one line each:
#   pkg-config, make install   make install PREFIX=..., then cc $(pkg-config ...)
#   CMake build + install      zcal as the top-level project (its -Werror set),
#                              cmake --install --prefix (not the configured one)
#   find_package               the installed CMake package, both components
#   pkg-config, cmake install  the .pc files the CMake install wrote
#   add_subdirectory, native   with a user config header (ZCAL_USER_CONFIG)
#   add_subdirectory, Cortex-M4F  cross-built with cmake/arm-none-eabi-m4f.cmake,
#                              the float library only: must link an ELF (not
#                              run: the target suites run the library under
#                              QEMU); its size is shown
#   DESTDIR staging            both installs staged, prefix in the .pc files
#                              without DESTDIR; make uninstall removes all
# Natively each program is built for double (zcal, zcal::zcal) and float
# (zcal_f32, zcal::zcal_f32) and run. Any failure stops the suite with the end
# of its log. Environment (from mk/install.mk): BUILD, CC, MAKE, NPROC.
set -eu
top=$(cd "$(dirname "$0")/../.." && pwd)
cd "$top"
BUILD=${BUILD:-build}
case $BUILD in /*) ;; *) BUILD=$top/$BUILD ;; esac
CC=${CC:-cc}
MAKE=${MAKE:-make}
out=$BUILD/consumer
src=$top/tests/consumer
version=$(sed -n 1p VERSION)
# Each CMake build runs NPROC jobs of its own: cmake --build (3.25) does not
# hand make's job server on to the make it starts, which then runs one job at
# a time; the variables of the calling make are dropped so that it does not try.
unset MAKEFLAGS MFLAGS
par="-j${NPROC:-2}"
rm -rf "$out"
mkdir -p "$out/logs"
suite_start=$(date +%s)

# step NAME LABEL COMMAND...: runs COMMAND, its output into logs/NAME.log.
step() {
  s_log=$out/logs/$1.log; s_label=$2; shift 2
  if ! "$@" >"$s_log" 2>&1; then
    printf '  FAIL  %-30s (log: %s)\n' "$s_label" "$s_log"
    tail -n 25 "$s_log" | sed 's/^/        /'
    exit 1
  fi
}
# run_pair NAME LABEL DIR: runs DIR/consumer_zcal and DIR/consumer_zcal_f32, and
# prints the line of this build with what each printed.
run_pair() {
  r_res=""
  for r_lib in zcal zcal_f32; do
    step "$1-run-$r_lib" "$2" "$3/consumer_$r_lib"
    r_res="$r_res${r_res:+, }$(cat "$out/logs/$1-run-$r_lib.log")"
  done
  pass "$2" "$r_res"
}
pass() {
  printf '  PASS  %-30s %s (%s s)\n' "$1" "$2" $(( $(date +%s) - t0 ))
}
# Same checks as the CMake consumer's warnings, for the pkg-config builds.
CONSUMER_CFLAGS="-std=c99 -pedantic -Wall -Wextra -Werror -Wdouble-promotion -Wfloat-conversion -Wundef"
pc_build() {
  pcdir=$1; dir=$2
  mkdir -p "$dir"
  for lib in zcal zcal_f32; do
    def=; [ $lib = zcal_f32 ] && def=-DZCAL_CONSUMER_FLOAT
    v=$(PKG_CONFIG_LIBDIR=$pcdir pkg-config --modversion $lib)
    [ "$v" = "$version" ] || { echo "$lib.pc: version '$v', VERSION says $version"; return 1; }
    cflags=$(PKG_CONFIG_LIBDIR=$pcdir pkg-config --cflags $lib)
    libs=$(PKG_CONFIG_LIBDIR=$pcdir pkg-config --libs $lib)
    echo "$CC $CONSUMER_CFLAGS $def $cflags $src/consumer.c $libs -o $dir/consumer_$lib"
    $CC $CONSUMER_CFLAGS $def $cflags "$src/consumer.c" $libs -o "$dir/consumer_$lib"
  done
}
# The top-level zcal build: configured for one prefix, installed into another.
# Debug (-O0 -g) for speed: the strict warnings at -O2 and -Os are lib-check's
# and the target builds' business; this one checks the flags' plumbing.
cmake_zcal() {
  cmake -S "$top" -B "$out/zcal-cmake" -DCMAKE_BUILD_TYPE=Debug \
        -DCMAKE_INSTALL_PREFIX="$out/configured-prefix" &&
  cmake --build "$out/zcal-cmake" $par &&
  cmake --install "$out/zcal-cmake" --prefix "$out/prefix-cmake" &&
  grep -qx "prefix=$out/prefix-cmake" "$out/prefix-cmake/lib/pkgconfig/zcal.pc"
}
consumer_cmake() {
  dir=$1; shift
  cmake -S "$src" -B "$dir" "$@" && cmake --build "$dir" $par
}
staging() {
  sm=$out/stage-make; sc=$out/stage-cmake
  "$MAKE" --no-print-directory install PREFIX=/opt/zcal DESTDIR="$sm" BUILD="$BUILD" &&
  DESTDIR=$sc cmake --install "$out/zcal-cmake" --prefix /opt/zcal || return 1
  for f in "$sm/opt/zcal/lib/pkgconfig/zcal.pc" "$sm/opt/zcal/lib/pkgconfig/zcal_f32.pc" \
           "$sc/opt/zcal/lib/pkgconfig/zcal.pc" "$sc/opt/zcal/lib/pkgconfig/zcal_f32.pc" \
           "$sc/opt/zcal/lib/cmake/zcal/zcalConfig.cmake" "$sc/opt/zcal/lib/libzcal_f32.a" \
           "$sm/opt/zcal/include/zcal.h" "$sm/opt/zcal/lib/libzcal_f32.a"; do
    [ -f "$f" ] || { echo "staged install: $f missing"; return 1; }
    case $f in *.pc) grep -qx 'prefix=/opt/zcal' "$f" || { echo "$f: prefix is not /opt/zcal"; cat "$f"; return 1; } ;; esac
  done
  "$MAKE" --no-print-directory uninstall PREFIX=/opt/zcal DESTDIR="$sm" BUILD="$BUILD" || return 1
  left=$(find "$sm" -type f)
  [ -z "$left" ] || { echo "make uninstall left: $left"; return 1; }
  nc=$(wc -l <"$out/zcal-cmake/install_manifest.txt")
  echo "staged: make install and cmake --install ($nc files) under /opt/zcal; make uninstall left nothing"
}

echo "consumer-test: zcal $version, $(cmake --version | sed -n 's/^cmake version //p' | sed 's/^/cmake /'), pkg-config $(pkg-config --version)"

# The two add_subdirectory builds need nothing of the others: they run in the
# background, their configure steps beside the other builds' compiles.
# A failure waits for them before the suite exits (nothing left running).
trap 'wait' EXIT
# bg NAME COMMAND...: COMMAND in the background, output in logs/NAME.log, its
# status and seconds in NAME.rc and NAME.sec.
bg() {
  b_name=$1; shift
  ( b_t0=$(date +%s); b_rc=0
    "$@" >"$out/logs/$b_name.log" 2>&1 || b_rc=$?
    echo $(( $(date +%s) - b_t0 )) >"$out/$b_name.sec"; echo $b_rc >"$out/$b_name.rc" ) &
}
# collect NAME LABEL PID: waits for it; a failure stops the suite as in step.
collect() {
  wait "$3" || true
  if [ "$(cat "$out/$1.rc" 2>/dev/null)" != 0 ]; then
    printf '  FAIL  %-30s (log: %s)\n' "$2" "$out/logs/$1.log"
    tail -n 25 "$out/logs/$1.log" | sed 's/^/        /'
    exit 1
  fi
  t0=$(( $(date +%s) - $(cat "$out/$1.sec") ))
}
# Natively with CMake's default build type, as a plain consumer configures.
bg subdir consumer_cmake "$out/subdir" -DZCAL_CONSUMER=subdir \
  -DZCAL_USER_CONFIG="$src/consumer_config.h" -DZCAL_CONSUMER_MAX_VIEWS=12
subdir_pid=$!
# The float library only, as a Cortex-M4F firmware builds it (ZCAL_BUILD_F64 OFF).
bg arm consumer_cmake "$out/arm-m4f" -DZCAL_CONSUMER=subdir -DZCAL_BUILD_F64=OFF \
  -DCMAKE_TOOLCHAIN_FILE="$top/cmake/arm-none-eabi-m4f.cmake" -DCMAKE_BUILD_TYPE=MinSizeRel
arm_pid=$!

t0=$(date +%s)
step make-install "pkg-config, make install" \
  "$MAKE" --no-print-directory install PREFIX="$out/prefix-make" BUILD="$BUILD"
step pc-make "pkg-config, make install" pc_build "$out/prefix-make/lib/pkgconfig" "$out/pkgconfig-make"
run_pair pc-make "pkg-config, make install" "$out/pkgconfig-make"

t0=$(date +%s)
step zcal-cmake "CMake build + install" cmake_zcal
pass "CMake build + install" "$(cd "$out/prefix-cmake" && ls lib/*.a lib/cmake/zcal/*.cmake lib/pkgconfig/*.pc | wc -l) files in lib/, $(ls "$out/prefix-cmake/include" | wc -l) headers, prefix given at install"

t0=$(date +%s)
step package "find_package(zcal)" consumer_cmake "$out/package" -DZCAL_CONSUMER=package \
  -DCMAKE_PREFIX_PATH="$out/prefix-cmake" -DZCAL_CONSUMER_VERSION="$version"
run_pair package "find_package(zcal)" "$out/package"

t0=$(date +%s)
step pc-cmake "pkg-config, cmake install" pc_build "$out/prefix-cmake/lib/pkgconfig" "$out/pkgconfig-cmake"
run_pair pc-cmake "pkg-config, cmake install" "$out/pkgconfig-cmake"

collect subdir "add_subdirectory, native" $subdir_pid
run_pair subdir "add_subdirectory, native" "$out/subdir"

collect arm "add_subdirectory, Cortex-M4F" $arm_pid
elf=$out/arm-m4f/consumer_zcal_f32.elf
[ ! -e "$out/arm-m4f/consumer_zcal.elf" ] || { echo "  FAIL  add_subdirectory, Cortex-M4F: ZCAL_BUILD_F64=OFF still built zcal"; exit 1; }
step arm-elf "add_subdirectory, Cortex-M4F" sh -c \
  "arm-none-eabi-readelf -h '$elf' | grep -q 'Machine: *ARM' && arm-none-eabi-size '$elf'"
pass "add_subdirectory, Cortex-M4F" "$(awk 'NR == 2 {print "consumer_zcal_f32.elf linked: text " $1 ", data " $2 ", bss " $3 " B"}' "$out/logs/arm-elf.log")"

t0=$(date +%s)
step staging "DESTDIR staging" staging
pass "DESTDIR staging" "$(tail -n 1 "$out/logs/staging.log")"

echo "consumer-test: 7 checks passed in $(( $(date +%s) - suite_start )) s (logs in $out/logs)"
