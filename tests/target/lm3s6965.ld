/* QEMU lm3s6965evb run with -cpu cortex-m0: an ARMv6-M core model with
   64 KiB of SRAM at 0x20000000 and 256 KiB of flash at 0. Used for the
   Cortex-M0+ build's unit tests that do not fit the microbit's 16 KiB:
   tests/target/tools/link_fit.sh links each test program for the first
   board whose RAM holds it (microbit.ld, then this one; mk/target.mk,
   m0p_FIT) and tests/target/tools/run_all.sh runs it there. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 64K
}
ZT_STACK_SIZE = DEFINED(zt_stack_size_override) ? zt_stack_size_override : 8K;
ZT_MIN_HEAP = DEFINED(zt_min_heap_override) ? zt_min_heap_override : 1K;
INCLUDE sections.ld
