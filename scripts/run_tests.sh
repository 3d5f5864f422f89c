#!/bin/sh
# Run test executables, print one line per executable, fail if any failed.
# Each executable's own output goes to build/test-logs/<precision>-<name>.log
# and is printed in full when it fails.
set -u
logdir=build/test-logs
mkdir -p "$logdir"
fail=0; n=0
for t in "$@"; do
  n=$((n + 1))
  prec=$(basename "$(dirname "$t")")
  log="$logdir/$prec-$(basename "$t").log"
  start=$(date +%s)
  if "$t" >"$log" 2>&1; then
    printf '  PASS  %-40s (%ss)\n' "$t" "$(( $(date +%s) - start ))"
  else
    rc=$?
    printf '  FAIL  %-40s exit %s\n' "$t" "$rc"
    sed 's/^/        /' "$log"
    fail=$((fail + 1))
  fi
done
echo "unit tests: $((n - fail))/$n executables passed"
[ "$fail" = 0 ]
