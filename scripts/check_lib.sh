#!/bin/sh
# Library hygiene, for every compiler (gcc, clang) x optimisation (-O0, -O2)
# x precision (double, float), and at -O2 the smallest configuration
# (ZCAL_MIN_DEFS from the Makefile: every optional stage compiled out):
#  - builds clean with the strict warning set (-Werror);
#  - no allocator symbol among the undefined symbols (nm -u);
#  - .data + .bss of the library objects is 0 bytes.
# And for the source tree:
#  - no function in src/ longer than ZCAL_MAX_FUNCTION_LINES (80) lines, from
#    its first line to its closing brace (house style: both at column 0);
#  - the source map in docs/DESIGN.md (section 1.1) names every file of src/,
#    and every file it names exists; README.md's src/ map names every file;
#  - CMakeLists.txt's strict warning set (ZCAL_WARNINGS, ZCAL_WERROR) is WARN
#    (it builds every file of src/ by a glob: no list to keep in step).
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
WARN="-std=c99 -pedantic -Wall -Wextra -Werror -Wdouble-promotion -Wfloat-conversion -Wshadow -Wvla -Wstrict-prototypes -Wmissing-prototypes -Wundef -Wcast-qual"
fail=0
for cc in gcc clang; do
  command -v $cc >/dev/null || { echo "check_lib: $cc not found" >&2; exit 1; }
  for opt in -O0 -O2; do
    precs="f64 f32"
    [ $opt = -O2 ] && [ -n "${ZCAL_MIN_DEFS:-}" ] && precs="f64 f32 min-f64 min-f32"
    for prec in $precs; do
      d=build/check/$cc$opt-$prec
      rm -rf "$d"; mkdir -p "$d"
      def=""
      case $prec in *f32) def=-DZCAL_REAL_FLOAT ;; esac
      case $prec in min-*) def="$def $ZCAL_MIN_DEFS" ;; esac
      for f in src/*.c; do
        $cc $WARN -ffp-contract=off $opt $def -Iinclude -Isrc -c "$f" -o "$d/$(basename "$f" .c).o"
      done
      alloc=$(nm -u "$d"/*.o | grep -E '\b(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|alloca|__builtin_alloca)\b' || true)
      if [ -n "$alloc" ]; then echo "check_lib: $cc $opt $prec: allocator symbols: $alloc"; fail=1; fi
      db=$(size -A "$d"/*.o | awk '$1 ~ /^\.(data|bss)/ {s += $2} END {print s + 0}')
      if [ "$db" != 0 ]; then echo "check_lib: $cc $opt $prec: .data+.bss = $db bytes"; size -A "$d"/*.o | grep -E '^\.(data|bss)'; fail=1; fi
    done
  done
done

maxlines=${ZCAL_MAX_FUNCTION_LINES:-80}
long=$(awk -v limit="$maxlines" '
  /^[A-Za-z_]/ && !/^(typedef|struct|enum|union)/ && !/;[ \t]*$/ { if (!inhdr) { hstart = FNR; inhdr = 1 } }
  /^\{/ { start = hstart; inhdr = 0 }
  /;[ \t]*$/ && !/^ / { inhdr = 0 }
  /^\}/ { if (start) { n = FNR - start + 1; if (n > max) max = n
                        if (n > limit) printf "  %s:%d: function of %d lines\n", FILENAME, start, n; start = 0 }
          inhdr = 0 }
  END { printf "longest %d\n", max }' src/*.c)
longest=$(echo "$long" | sed -n 's/^longest //p')
if echo "$long" | grep -q ': function of'; then
  echo "check_lib: functions in src/ over $maxlines lines:"; echo "$long" | grep ': function of'; fail=1
fi
mapped=$(sed -n '/^### 1.1 Structure/,/^## /p' docs/DESIGN.md | sed -n 's/^| `\([A-Za-z0-9_.]*\)` |.*/\1/p' | sort)
present=$(cd src && ls | sort)
if [ "$mapped" != "$present" ]; then
  echo "check_lib: docs/DESIGN.md section 1.1 and src/ differ (< in the map only, > in src/ only):"
  echo "$mapped" > build/check/map.txt; echo "$present" > build/check/src.txt
  diff build/check/map.txt build/check/src.txt | grep '^[<>]' | sed 's/^/  /'; fail=1
fi
readme_map=$(sed -n '/^| `src\/` file | what |/,/^$/p' README.md)
for f in $present; do
  echo "$readme_map" | grep -q "\`$f\`" || { echo "check_lib: README.md's src/ map does not name $f"; fail=1; }
done
cmake_warn=$(sed -n '/^  if(ZCAL_WARNINGS)/,/^    endif()/p' CMakeLists.txt | tr -s ' \t()' '\n' | grep -E '^-(W|pedantic)' | sort -u)
make_warn=$(printf '%s\n' $WARN | grep -v '^-std=' | sort -u)
if [ -z "$cmake_warn" ] || [ "$cmake_warn" != "$make_warn" ]; then
  echo "check_lib: CMakeLists.txt's warning set differs from WARN (< CMake only, > WARN only):"
  echo "$cmake_warn" > build/check/cmake-warn.txt; echo "$make_warn" > build/check/make-warn.txt
  diff build/check/cmake-warn.txt build/check/make-warn.txt | grep '^[<>]' | sed 's/^/  /'; fail=1
fi
[ $fail = 0 ] && echo "lib-check: gcc+clang x -O0,-O2 x double,float${ZCAL_MIN_DEFS:+ (and -O2 smallest configuration)}: clean build, no allocator, .data+.bss = 0; longest function in src/ $longest lines (limit $maxlines); docs/DESIGN.md and README.md source maps = src/ ($(echo "$present" | wc -l) files); CMakeLists.txt warnings = WARN"
exit $fail
