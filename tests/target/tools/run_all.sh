#!/bin/sh
# Run a target's unit-test programs one after the other (tests/target/run.sh
# -u for each), list the exclusions of the board, print a summary line and
# fail if any run failed.
#
#   tests/target/tools/run_all.sh NAME BOARD SECONDS SUMMARY-FILE ELF...
# (SUMMARY-FILE gets "passed N/M ..." for tools/report.sh.)
set -u
name=$1 board=$2 secs=$3 summary=$4
shift 4
here=$(dirname "$0")/..
n=0 fail=0
[ $# -gt 0 ] || { echo "target-test $name ($board): no unit-test programs to run"; exit 1; }
for elf in "$@"; do
  n=$((n + 1))
  "$here/run.sh" -u "$board" "$elf" "${elf%.elf}.log" "$secs" || fail=$((fail + 1))
done
if [ -f "$here/exclude-$board.txt" ]; then
  grep -v '^[ \t]*#' "$here/exclude-$board.txt" | grep . | while read -r t reason; do
    printf '  EXCL  %-9s %-28s not run on %s: %s\n' "$board" "$t" "$board" "$reason"
  done
fi
nx=0
[ -f "$here/exclude-$board.txt" ] && nx=$(grep -v '^[ \t]*#' "$here/exclude-$board.txt" | grep -c .)
echo "target-test $name ($board): $((n - fail))/$n unit-test programs passed"
if [ "$nx" -gt 0 ]; then x=", $nx excluded (tests/target/exclude-$board.txt)"; else x=""; fi
echo "passed $((n - fail))/$n$x" > "$summary"
[ $fail = 0 ]
