#!/bin/sh
# Run test executables, print one line per executable (in the order given),
# fail if any failed. Each executable's own output goes to
# build/test-logs/<precision>-<name>.log and is printed in full when it fails.
# ZCAL_TEST_JOBS=N runs N executables at a time (default 1).
set -u
logdir=build/test-logs
mkdir -p "$logdir"
jobs=${ZCAL_TEST_JOBS:-1}
res=$(mktemp -d "${TMPDIR:-/tmp}/zcal-tests.XXXXXX") || exit 2
trap 'rm -rf "$res"' EXIT

# run_one INDEX EXECUTABLE: runs it, leaves its report line(s) in $res/INDEX
run_one() {
  i=$1 t=$2
  prec=$(basename "$(dirname "$t")")
  log="$logdir/$prec-$(basename "$t").log"
  start=$(date +%s)
  if "$t" >"$log" 2>&1; then
    printf '  PASS  %-40s (%ss)\n' "$t" "$(( $(date +%s) - start ))" > "$res/$i"
  else
    rc=$?
    { printf '  FAIL  %-40s exit %s\n' "$t" "$rc"; sed 's/^/        /' "$log"; } > "$res/$i.fail"
  fi
}

n=0
for t in "$@"; do
  n=$((n + 1))
  if [ "$jobs" -le 1 ]; then
    run_one $n "$t"
    cat "$res/$n" "$res/$n.fail" 2>/dev/null
  else
    run_one $n "$t" &
    # at most $jobs at a time: wait for the oldest when the window is full
    if [ $((n % jobs)) = 0 ]; then wait; fi
  fi
done
wait
if [ "$jobs" -gt 1 ]; then
  i=0
  while [ $i -lt $n ]; do
    i=$((i + 1))
    cat "$res/$i" "$res/$i.fail" 2>/dev/null
  done
fi
fail=$(ls "$res" | grep -c '\.fail$')
echo "unit tests: $((n - fail))/$n executables passed"
[ "$fail" = 0 ]
