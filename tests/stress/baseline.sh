#!/bin/sh
# The stress problems solved by an earlier version of the library, for the
# "before" row of the README's stress table.
#
#   tests/stress/baseline.sh COMMIT [N]
#
# Checks COMMIT out into a temporary git worktree and builds its library
# there; builds this tree's stress driver against that library's header (in
# the mode of the float build: the reference minima come from
# build/stress/full/double.tsv, written by `make stress`, so OpenCV is not run
# again), and prints how many well-posed problems it reaches and how it
# refuses the others.
set -eu
commit=$1 n=${2:-1200}
here=$(cd "$(dirname "$0")/../.." && pwd)
ref=$here/build/stress/full/double.tsv
[ -f "$ref" ] || { echo "baseline.sh: run make stress first ($ref)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'git -C "$here" worktree remove --force "$tmp/src" >/dev/null 2>&1; rm -rf "$tmp"' EXIT
git -C "$here" worktree add --detach "$tmp/src" "$commit" >/dev/null 2>&1
make -s -C "$tmp/src" lib >/dev/null
cxx="g++ -std=c++17 -O2 -ffunction-sections -fdata-sections -isystem /usr/include/opencv4 -I$here/host_tools -I$here/tests/stress"
$cxx -I"$tmp/src/include" -DZCAL_STRESS_NO_OPENCV -DZCAL_STRESS_BASELINE -c "$here/tests/stress/stress.cpp" -o "$tmp/stress.o"
objs="$tmp/stress.o"
for f in tests/stress/gen.cpp host_tools/synth.cpp host_tools/corners.cpp host_tools/calib_zcal.cpp; do
  o=$tmp/$(basename "$f" .cpp).o
  $cxx -I"$here/include" -c "$here/$f" -o "$o"
  objs="$objs $o"
done
# only dist_name() of calib_zcal.cpp is kept; its calls into this tree's API go with the unused sections
g++ -Wl,--gc-sections $objs "$tmp/src/build/libzcal.a" -lpthread -lm -o "$tmp/stress"
"$tmp/stress" --count "$n" --seed 1 --quiet --ref "$ref" --out "$tmp/base.tsv"
awk -F '\t' -v commit="$commit" '
  NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  $c["ref_rms"] < 0.5 { wp++; st[$c["status"]]++
    if ($c["status"] == "ok" && $c["z_rms"] <= $c["ref_rms"] + 1e-5) reached++ }
  END { printf "library at %s: %d of %d well-posed problems reach the reference minimum (%.1f%%)\n",
               commit, reached, wp, 100 * reached / wp
        for (s in st) printf "  %s %d\n", s, st[s] }' "$tmp/base.tsv"
