#!/bin/sh
# The harness must fail: run the selftest programs (tests/target/selftest)
# through run.sh -u and check each verdict. Exit 1 if any verdict is wrong.
#
#   tests/target/tools/selftest.sh BOARD DIR   (DIR holds selftest-<mode>.elf)
set -u
board=$1 dir=$2
here=$(dirname "$0")/..
bad=0
check() { # mode, expected exit of run.sh, pattern the verdict line must match
  out=$("$here/run.sh" -u "$board" "$dir/selftest-$1.elf" "$dir/selftest-$1.log" 10 2>&1)
  rc=$?
  line=$(printf '%s\n' "$out" | head -n 1)
  if [ $rc = "$2" ] && printf '%s\n' "$line" | grep -Eq "$3"; then
    printf '  ok    %-9s selftest %s: %s\n' "$board" "$1" "$(printf '%s' "$line" | sed 's/^ *//')"
  else
    printf '  WRONG %-9s selftest %s: expected exit %s and /%s/, got exit %s: %s\n' "$board" "$1" "$2" "$3" "$rc" "$line"
    bad=1
  fi
}
check 0 0 'PASS'
check 1 1 'FAIL .*exit 1: 1 test\(s\) failed'
check 2 1 'FAIL .*FAULT: (BusFault|HardFault)'
check 3 1 'FAIL .*HANG'
check 4 1 'FAIL .*(FAULT|STACK OVERFLOW)'
check 5 1 'FAIL .*no CMocka summary'
check 6 1 'FAIL .*exit [1-9]'
[ $bad = 0 ] && echo "target selftest ($board): the harness catches failures, faults, hangs, overflows, missing summaries, aborts"
exit $bad
