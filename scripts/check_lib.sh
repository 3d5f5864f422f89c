#!/bin/sh
# Library hygiene, for every compiler (gcc, clang) x optimisation (-O0, -O2)
# x precision (double, float):
#  - builds clean with the strict warning set (-Werror);
#  - no allocator symbol among the undefined symbols (nm -u);
#  - .data + .bss of the library objects is 0 bytes.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
WARN="-std=c99 -pedantic -Wall -Wextra -Werror -Wdouble-promotion -Wfloat-conversion -Wshadow -Wvla -Wstrict-prototypes -Wmissing-prototypes -Wundef -Wcast-qual"
fail=0
for cc in gcc clang; do
  command -v $cc >/dev/null || { echo "check_lib: $cc not found" >&2; exit 1; }
  for opt in -O0 -O2; do
    for prec in f64 f32; do
      d=build/check/$cc$opt-$prec
      rm -rf "$d"; mkdir -p "$d"
      def=""; [ $prec = f32 ] && def=-DZCAL_REAL_FLOAT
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
[ $fail = 0 ] && echo "lib-check: gcc+clang x -O0,-O2 x double,float: clean build, no allocator, .data+.bss = 0"
exit $fail
