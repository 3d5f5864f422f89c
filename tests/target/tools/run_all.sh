#!/bin/sh
# Run a target's unit-test programs (tests/target/run.sh -u for each), ZT_JOBS
# at a time (default 1), print their lines in the given order and a summary
# line, and fail if any run failed.
#
#   tests/target/tools/run_all.sh NAME BOARD SECONDS SUMMARY-FILE ELF...
#
# An ELF with an ELF.board file (tools/link_fit.sh) runs on the board named
# there, with its note printed; "board none" means no board's RAM holds it:
# the program is listed as excluded, visibly, and not run. SUMMARY-FILE gets
# one line for tools/report.sh.
set -u
name=$1 board=$2 secs=$3 summary=$4
shift 4
here=$(dirname "$0")/..
[ $# -gt 0 ] || { echo "target-test $name ($board): no unit-test programs to run"; exit 1; }
jobs=${ZT_JOBS:-1}
res=$(mktemp -d "${TMPDIR:-/tmp}/zt-run.XXXXXX") || exit 2
trap 'rm -rf "$res"' EXIT
n=0 fail=0 moved=0 excluded=0 moved_names="" excl_names=""
for elf in "$@"; do
  b=$board
  if [ -f "$elf.board" ]; then
    b=$(sed -n 's/^board //p' "$elf.board")
    why=$(sed -n 's/^note //p' "$elf.board")
    t=$(basename "$elf" .elf)
    if [ "$b" = none ]; then
      printf '  EXCL  %-9s %-28s not run:%s\n' "$board" "$t" " $why"
      excluded=$((excluded + 1)); excl_names="$excl_names $t"
      continue
    fi
    if [ "$b" != "$board" ]; then
      printf '  NOTE  %-9s %-28s runs on %s:%s\n' "$board" "$t" "$b" " $why"
      moved=$((moved + 1)); moved_names="$moved_names $t"
    fi
  fi
  n=$((n + 1))
  if [ "$jobs" -le 1 ]; then
    "$here/run.sh" -u "$b" "$elf" "${elf%.elf}.log" "$secs" || fail=$((fail + 1))
  else
    { "$here/run.sh" -u "$b" "$elf" "${elf%.elf}.log" "$secs" > "$res/$n.out" 2>&1 || touch "$res/$n.fail"; } &
    if [ $((n % jobs)) = 0 ]; then wait; fi
  fi
done
wait
if [ "$jobs" -gt 1 ]; then
  i=0
  while [ $i -lt $n ]; do
    i=$((i + 1))
    cat "$res/$i.out"
  done
  fail=$(ls "$res" | grep -c '\.fail$')
fi
x=""
[ $moved -gt 0 ] && x="$x; on a larger ARMv6-M board:$moved_names"
[ $excluded -gt 0 ] && x="$x; excluded (fit no board):$excl_names"
echo "target-test $name ($board): $((n - fail))/$n unit-test programs passed$x"
echo "passed $((n - fail))/$n$x" > "$summary"
[ $fail = 0 ]
