#!/bin/sh
# Run a target's unit-test programs one after the other (tests/target/run.sh
# -u for each), list the exclusions of the board, print a summary line and
# fail if any run failed.
#
#   tests/target/tools/run_all.sh NAME BOARD SECONDS ELF...
set -u
name=$1 board=$2 secs=$3
shift 3
here=$(dirname "$0")/..
logdir=$(dirname "${1:-build/target/$name/tests/x}")
n=0 fail=0
for elf in "$@"; do
  n=$((n + 1))
  "$here/run.sh" -u "$board" "$elf" "${elf%.elf}.log" "$secs" || fail=$((fail + 1))
done
if [ -f "$here/exclude-$board.txt" ]; then
  grep -v '^[ \t]*#' "$here/exclude-$board.txt" | grep . | while read -r t reason; do
    printf '  EXCL  %-9s %-28s not run on %s: %s\n' "$board" "$t" "$board" "$reason"
  done
fi
echo "target-test $name ($board): $((n - fail))/$n unit-test programs passed"
[ $fail = 0 ]
