#!/bin/sh
# The body of `make bench` (mk/bench.mk installs, fetches and builds first):
# time zcal against cv::calibrateCamera on synthetic scenes and on OpenCV's
# sample views, count the work with callgrind, then write bench/RESULTS.md and
# bench/time_vs_views.png from what was measured.
# Usage: bench/run.sh [BUILD]   (BENCH_FULL=1: OpenCV at 400 views too;
#        BENCH_VIEWS=5,10,25: another list of view counts, for a quick look)
set -eu
B=${1:-build}
D=$B/bench
BIN=$D/zcal-bench
BIN32=$D/zcal-bench-f32
CG=$D/callgrind
CORNERS=$B/data/left.corners
FULL=${BENCH_FULL:-0}
VIEWS=${BENCH_VIEWS:-5,10,25,50,100,200,400}
# OpenCV's time grows with the cube of the views (here ~10 s at 100, ~1.5 min
# at 200): single-threaded up to 200 views, with its default threads up to 100.
CVMAX=200
CVDMAX=100
if [ "$FULL" = 1 ]; then CVMAX=100000; CVDMAX=100000; fi
start=$(date +%s)
say() { echo "bench: $*" >&2; }

for f in "$BIN" "$BIN32" "$CORNERS"; do
  [ -e "$f" ] || { echo "bench/run.sh: $f missing (run: make bench)" >&2; exit 2; }
done
rm -rf "$CG"
mkdir -p "$D" "$CG"

say "1/5 synthetic sweep, double build and OpenCV in one process (views $VIEWS)"
"$BIN" sweep --views "$VIEWS" --cv-max-views "$CVMAX" --cvd-max-views "$CVDMAX" --out "$D/sweep-f64.json"
say "2/5 synthetic sweep, float build"
"$BIN32" sweep --views "$VIEWS" --zcal-only --out "$D/sweep-f32.json"

say "3/5 real views: $CORNERS"
"$BIN" real "$CORNERS" --out "$D/real-f64.json"
"$BIN32" real "$CORNERS" --zcal-only --out "$D/real-f32.json"

say "4/5 callgrind (deterministic instruction and flop counts)"
objdump -d --no-show-raw-insn "$BIN" > "$CG/zcal-bench.objdump"
objdump -d --no-show-raw-insn "$BIN32" > "$CG/zcal-bench-f32.objdump"
# cg NAME BINARY [--instr] -- ARGS...: one solve under callgrind
cg() {
  name=$1; bin=$2; shift 2
  extra=""
  if [ "$1" = --instr ]; then extra=--dump-instr=yes; shift; fi
  [ "$1" = -- ] && shift
  say "  callgrind $name"
  valgrind --tool=callgrind --toggle-collect=bench_measured_solve $extra \
    --callgrind-out-file="$CG/$name.out" "$bin" once "$@" > "$CG/$name.txt" 2> "$CG/$name.log" || {
      # max_iterations runs end in ZCAL_ERR_NO_CONVERGENCE (exit 3) by design
      rc=$?; [ $rc = 3 ] || { echo "bench/run.sh: callgrind $name failed ($rc), see $CG/$name.log" >&2; exit 1; }
  }
}
cg real-zcal-f64 "$BIN" --instr -- --solver zcal --corners "$CORNERS"
cg real-zcal-f32 "$BIN32" --instr -- --solver zcal --corners "$CORNERS"
cg real-zcal-f64-it3 "$BIN" --instr -- --solver zcal --corners "$CORNERS" --max-iter 3
cg real-zcal-f64-it4 "$BIN" --instr -- --solver zcal --corners "$CORNERS" --max-iter 4
cg real-opencv "$BIN" -- --solver opencv --corners "$CORNERS"
cg real-opencv-lu "$BIN" -- --solver opencv-lu --corners "$CORNERS"
for n in 10 25 50 100 200 400; do
  cg syn-zcal-f64-$n "$BIN" --instr -- --solver zcal --views $n --dist k1k2p1p2
done
cg syn-zcal-f64-100-it3 "$BIN" --instr -- --solver zcal --views 100 --dist k1k2p1p2 --max-iter 3
cg syn-zcal-f64-100-it4 "$BIN" --instr -- --solver zcal --views 100 --dist k1k2p1p2 --max-iter 4
cvcg="10 25"
[ "$FULL" = 1 ] && cvcg="10 25 50"
for n in $cvcg; do
  cg syn-opencv-$n "$BIN" -- --solver opencv --views $n --dist k1k2p1p2
done

say "5/5 report"
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=""
if git rev-parse --git-dir >/dev/null 2>&1 && ! git diff --quiet HEAD -- src include 2>/dev/null; then
  dirty=" (src/ or include/ modified in the working tree)"
fi
cpu=$(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | sed 's/.*: //' || echo unknown)
machine="$cpu, $(nproc) CPU(s), $(uname -sr)"
compiler=$(${CC:-gcc} --version | head -n 1)
full=""
[ "$FULL" = 1 ] && full=--full
command="make bench"
[ "$FULL" = 1 ] && command="make bench BENCH_FULL=1"
[ -n "${BENCH_VIEWS:-}" ] && command="BENCH_VIEWS=$VIEWS $command"
"$BIN" report --sweep "$D/sweep-f64.json" --sweep-f32 "$D/sweep-f32.json" \
  --real "$D/real-f64.json" --real-f32 "$D/real-f32.json" --callgrind "$CG" --outdir bench \
  --command "$command" --machine "$machine" --compiler "$compiler" --commit "commit $commit$dirty" \
  --flags "library: Makefile's LIB_CFLAGS (-std=c99 ... -ffp-contract=off ${BENCH_OPT:--O2 -g}); benchmark: -std=c++17 ${BENCH_OPT:--O2 -g} -no-pie" $full
say "done in $(( $(date +%s) - start )) s: bench/RESULTS.md, bench/time_vs_views.png"
