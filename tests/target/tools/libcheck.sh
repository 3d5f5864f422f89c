#!/bin/sh
# Hygiene and size of the library objects of one Cortex-M target.
#
#   tests/target/tools/libcheck.sh NAME "PRECISION-FLAGS" OBJ...
#
# Fails (exit 1) when an object
#  - needs an allocator (malloc, free, ... among its undefined symbols);
#  - has anything in .data or .bss (or a COMMON symbol);
#  - in a float build (-DZCAL_REAL_FLOAT), calls a double-precision
#    routine: __aeabi_d* (software double arithmetic and compares),
#    __aeabi_*2d conversions to double, or a double libm function.
# Then prints the size of each object and the total, in bytes, as
#   size NAME OBJECT text rodata data bss
set -u
name=$1 prec=$2
shift 2
NM=${ARM_NM:-arm-none-eabi-nm}
SIZE=${ARM_SIZE:-arm-none-eabi-size}
fail=0
alloc='^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|memalign|valloc|pvalloc|reallocarray|_malloc_r|_calloc_r|_realloc_r|_free_r|sbrk|_sbrk|alloca|__builtin_alloca)$'
dbl='^(__aeabi_d[a-z0-9]*|__aeabi_[a-z0-9]*2d|__aeabi_cd[a-z0-9]*|sqrt|cbrt|hypot|sin|cos|tan|asin|acos|atan|atan2|sinh|cosh|tanh|exp|exp2|expm1|log|log2|log10|log1p|pow|fabs|floor|ceil|round|trunc|fmod|remainder|copysign|frexp|ldexp|modf|fmin|fmax|nextafter)$'
for o in "$@"; do
  und=$($NM -u "$o" | awk '{print $NF}')
  bad=$(printf '%s\n' "$und" | grep -E "$alloc" | tr '\n' ' ')
  if [ -n "$bad" ]; then echo "lib-check $name: $(basename "$o"): allocator symbols: $bad"; fail=1; fi
  com=$($NM "$o" | awk '$2 == "C" || $2 == "c" {print $3}' | tr '\n' ' ')
  if [ -n "$com" ]; then echo "lib-check $name: $(basename "$o"): COMMON symbols: $com"; fail=1; fi
  case " $prec " in *" -DZCAL_REAL_FLOAT "*)
    bad=$(printf '%s\n' "$und" | grep -E "$dbl" | tr '\n' ' ')
    if [ -n "$bad" ]; then echo "lib-check $name: $(basename "$o"): double-precision routines in the float build: $bad"; fail=1; fi ;;
  esac
done
# Sizes by section family; .data/.bss must be empty.
$SIZE -A "$@" | awk -v name="$name" '
  /:\s*\(ex / || /\(ex [^)]*\):$/ { next }
  /^[^ \t].*:[ \t]*$/ || /:$/ { obj = $1; sub(/:$/, "", obj); n = split(obj, p, "/"); obj = p[n]; if (!(obj in seen)) { seen[obj] = 1; order[++no] = obj }; next }
  $1 ~ /^\.text/   { t[obj] += $2; next }
  $1 ~ /^\.rodata/ { r[obj] += $2; next }
  $1 ~ /^\.data/   { d[obj] += $2; next }
  $1 ~ /^\.bss/    { b[obj] += $2; next }
  END {
    for (i = 1; i <= no; i++) {
      o = order[i]
      printf "size %s %s %d %d %d %d\n", name, o, t[o], r[o], d[o], b[o]
      T += t[o]; R += r[o]; D += d[o]; B += b[o]
    }
    printf "size %s TOTAL %d %d %d %d\n", name, T, R, D, B
    if (D + B != 0) { printf "lib-check %s: .data + .bss = %d bytes (must be 0)\n", name, D + B; exit 1 }
  }' || fail=1
# Cross-check with the Berkeley totals (text there = .text + .rodata + any
# other read-only section, so an unexpected section shows up as a difference).
$SIZE -t "$@" | awk -v name="$name" '/\(TOTALS\)/ {printf "size-berkeley %s text %d data %d bss %d\n", name, $1, $2, $3}'
if [ $fail = 0 ]; then
  case " $prec " in
    *" -DZCAL_REAL_FLOAT "*) echo "lib-check $name: ok: no allocator symbol, .data + .bss = 0, no double-precision routine (float build)" ;;
    *) echo "lib-check $name: ok: no allocator symbol, .data + .bss = 0" ;;
  esac
fi
exit $fail
