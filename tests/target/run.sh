#!/bin/sh
# Run one test program on an emulated Cortex-M board and judge the run.
#
#   tests/target/run.sh [-u] BOARD ELF LOG SECONDS [QEMU-ARGS...]
#
# BOARD is a QEMU machine, or MACHINE+CPU for a machine run with another
# CPU model (lm3s6965evb+cortex-m0). With ZT_ICOUNT_PLUGIN set to the
# instruction-count plugin (tools/icount.c), the run also counts its
# instructions (into LOG's .icount) and the PASS line shows them.
# -u: a CMocka-style unit test: besides exit status 0 the log must carry
#     the runner's "[  PASSED  ]" summary and no "[  FAILED  ]" line.
# The run is under `timeout`: a guest that does not exit within SECONDS is
# a hang. Exit status 99 is a fault (rt.c's handler), 98 a stack overflow
# found at exit, anything else non-zero a failed test. Prints one line,
# PASS or FAIL with the reason, and on failure the whole log. Exit 0 only
# for PASS.
set -u
unit=0
if [ "${1:-}" = -u ]; then unit=1; shift; fi
[ $# -ge 4 ] || { echo "usage: $0 [-u] BOARD ELF LOG SECONDS [QEMU-ARGS...]" >&2; exit 2; }
board=$1 elf=$2 log=$3 secs=$4
shift 4
QEMU=${QEMU_ARM:-qemu-system-arm}
mkdir -p "$(dirname "$log")"
name=$(basename "$elf" .elf)
start=$(date +%s)
icount=""
if [ -n "${ZT_ICOUNT_PLUGIN:-}" ]; then
  icount=${log%.log}.icount
  rm -f "$icount"
  set -- -plugin "$ZT_ICOUNT_PLUGIN,out=$icount" "$@"
fi
case $board in
  *+*) machine=${board%%+*}; set -- -cpu "${board#*+}" "$@" ;;
  *)   machine=$board ;;
esac
timeout -k 5 "$secs" "$QEMU" -M "$machine" -nographic -monitor none \
    -semihosting-config enable=on,target=native -kernel "$elf" "$@" </dev/null >"$log" 2>&1
rc=$?
el=$(( $(date +%s) - start ))
why=""
case $rc in
  0)   if [ $unit = 1 ]; then
         grep -q '^\[  PASSED  \]' "$log" || why="no CMocka summary in the output"
         grep -q '^\[  FAILED  \]' "$log" && why="a test failed but the exit status was 0"
       fi ;;
  124|137) why="HANG: no exit within ${secs}s (killed by timeout)" ;;
  99)  why="FAULT: $(grep 'zt: FAULT' "$log" | head -n 1 | sed 's/^zt: FAULT: //')" ;;
  98)  why="STACK OVERFLOW (paint gone at the stack limit)" ;;
  *)   if [ $unit = 1 ] && grep -q '^\[  FAILED  \]' "$log"; then
         why="exit $rc: $(sed -n 's/^ \([0-9]*\) FAILED TEST(S)$/\1/p' "$log" | tail -n 1) test(s) failed"
       else
         why="exit $rc"
       fi ;;
esac
hw=$(sed -n 's/^zt: stack high-water \([0-9]*\) of.*/\1/p' "$log" | tail -n 1)
ins=""
if [ -n "$icount" ] && [ -s "$icount" ]; then
  ins=$(awk '$1 == "total" { printf ", %.2f G instructions", $2 / 1e9 }' "$icount")
fi
if [ -z "$why" ]; then
  printf '  PASS  %-9s %-28s (%ss%s, stack %s B)\n' "$board" "$name" "$el" "$ins" "${hw:-?}"
  exit 0
fi
printf '  FAIL  %-9s %-28s %s%s\n' "$board" "$name" "$why" "${ins:+ (${ins#, })}"
if [ $unit = 1 ]; then
  last=$(grep '^\[ RUN      \]' "$log" | tail -n 1 | sed 's/^\[ RUN      \] //')
  [ -n "$last" ] && ! grep -q "^\[  *\(OK\|FAILED\|SKIPPED\)  *\] $last\$" "$log" && \
    printf '        (stopped inside %s)\n' "$last"
fi
sed 's/^/        /' "$log"
exit 1
