#!/bin/sh
# The stress test: random hard problems (tests/stress/gen.cpp) solved by zcal in
# double and float and by OpenCV from its own start and from the truth.
#
#   tests/stress/run.sh OUTDIR N SEED BINDIR [full]
#
# Writes OUTDIR/double.tsv, OUTDIR/float.tsv (one line per problem) and
# OUTDIR/report.md; exits non-zero when the verdict fails (see
# tests/stress/report.cpp). With `full` it also runs the shallow family (every
# board tilted 3..12 degrees: weakly determined focal lengths) on N/3
# problems and reports it, without a verdict.
set -eu
out=$1 n=$2 seed=$3 bin=$4 mode=${5:-smoke}
mkdir -p "$out"
t0=$(date +%s)
echo "stress: $n problems (seed $seed), double build and OpenCV references..." >&2
"$bin/stress" --count "$n" --seed "$seed" --quiet --out "$out/double.tsv"
echo "stress: float build..." >&2
"$bin/stress-f32" --count "$n" --seed "$seed" --quiet --ref "$out/double.tsv" --out "$out/float.tsv"
rc=0
"$bin/stress-report" --check --title "Stress test: $n problems, seed $seed" --out "$out/report.md" \
  "$out/double.tsv" "$out/float.tsv" || rc=$?
if [ "$mode" = full ]; then
  ns=$((n / 3))
  echo "stress: shallow family, $ns problems..." >&2
  "$bin/stress" --count "$ns" --seed "$seed" --shallow --quiet --out "$out/shallow_double.tsv"
  "$bin/stress-f32" --count "$ns" --seed "$seed" --shallow --quiet --ref "$out/shallow_double.tsv" \
    --out "$out/shallow_float.tsv"
  "$bin/stress-report" --title "Shallow family (boards tilted 3-12 degrees): $ns problems, seed $seed" \
    "$out/shallow_double.tsv" "$out/shallow_float.tsv" >> "$out/report.md"
  echo >&2
  sed -n '/Shallow family/,$p' "$out/report.md"
fi
echo "stress: $(($(date +%s) - t0)) s; report in $out/report.md" >&2
exit $rc
