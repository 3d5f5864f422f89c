#!/bin/sh
# Link a test program for the first board whose RAM holds it.
#
#   tests/target/tools/link_fit.sh ELF BOARD=LDSCRIPT [BOARD=LDSCRIPT...] -- CC ARGS...
#
# Tries each linker script in turn (CC ARGS -T LDSCRIPT -o ELF); a link
# that fails only because RAM overflows moves on to the next board. Writes
# ELF.board: "board NAME" (or "board none" when no board holds it, and then
# no ELF) and "note ..." saying which boards were too small and what the
# program needs. tools/run_all.sh runs the ELF on that board and prints the
# note. Exit 1 on any other link error.
set -u
elf=$1
shift
boards=""
while [ $# -gt 0 ] && [ "$1" != "--" ]; do boards="$boards $1"; shift; done
[ "${1:-}" = "--" ] || { echo "usage: $0 ELF BOARD=LD... -- CC ARGS..." >&2; exit 2; }
shift
SIZE=${ARM_SIZE:-arm-none-eabi-size}
note=""
# What the program's own objects ask for (the C library adds about 1 KiB).
objs=""
for a in "$@"; do case $a in *.o) objs="$objs $a" ;; esac; done
need=$($SIZE -A $objs 2>/dev/null | awk '$1 ~ /^\.(data|bss)/ {s += $2} END {print s + 0}')
rm -f "$elf" "$elf.board"
for b in $boards; do
  name=${b%%=*} ld=${b#*=}
  if "$@" -T"$ld" -o "$elf" 2>"$elf.err"; then
    rm -f "$elf.err"
    { echo "board $name"; [ -n "$note" ] && echo "note$note"; } > "$elf.board"
    exit 0
  fi
  if grep -q 'RAM overflow\|will not fit in region\|region .RAM. overflowed' "$elf.err"; then
    ram=$(sed -n 's/.*LENGTH = \([0-9]*K\).*/\1/p' "$ld" | sed -n 2p)
    stack=$(sed -n 's/.*: \([0-9]*K\);$/\1/p' "$ld" | head -n 1)
    note="$note does not fit $name ($ram RAM with a $stack stack; its objects have $need B of .data + .bss);"
    continue
  fi
  cat "$elf.err" >&2
  rm -f "$elf.err" "$elf"
  exit 1
done
rm -f "$elf.err" "$elf"
# No board holds it: say how much it asks for (.data + .bss, unbounded RAM).
{ echo "board none"; echo "note$note"; } > "$elf.board"
exit 0
