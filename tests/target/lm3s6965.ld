/* QEMU lm3s6965evb run with -cpu cortex-m0: an ARMv6-M core model with
   64 KiB of SRAM at 0x20000000 and 256 KiB of flash at 0. Used for the
   Cortex-M0+ build's unit tests that do not fit the microbit's 16 KiB
   (tests/target/exclude-microbit.txt). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 64K
}
ZT_STACK_SIZE = DEFINED(zt_stack_size_override) ? zt_stack_size_override : 8K;
ZT_MIN_HEAP = DEFINED(zt_min_heap_override) ? zt_min_heap_override : 1K;
INCLUDE sections.ld
