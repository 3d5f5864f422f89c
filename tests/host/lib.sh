# Shared by the host-tool test scripts (run.sh, charuco.sh): sourced, not run.
# Counters pass and fail, and the helpers every check is written with.
pass=0
fail=0

ok() { pass=$((pass + 1)); printf '  PASS  %s\n' "$1"; }
bad() {
  fail=$((fail + 1))
  printf '  FAIL  %s\n' "$1"
  if [ -n "${2:-}" ] && [ -f "$2" ]; then sed 's/^/        /' "$2" | head -40; fi
}
# run WANT_RC OUT CMD...: stdout to OUT, stderr to OUT.err; true when the exit status is WANT_RC.
run() {
  want=$1; out=$2; shift 2
  "$@" >"$out" 2>"$out.err"
  rc=$?
  [ "$rc" = "$want" ] && return 0
  echo "exit status $rc, expected $want; command: $*" >>"$out.err"
  return 1
}
has() { grep -F -q -- "$2" "$1"; }  # has FILE TEXT
png() { [ -s "$1" ] && [ "$(head -c 4 "$1" | od -An -c | tr -d ' ')" = "211PNG" ]; }
