/* QEMU microbit (nRF51, Cortex-M0): flash at 0, 256 KiB; RAM at 0x20000000,
   16 KiB. The stack is sized down so test programs fit beside it. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
ZT_STACK_SIZE = DEFINED(zt_stack_size_override) ? zt_stack_size_override : 6K;
ZT_MIN_HEAP = DEFINED(zt_min_heap_override) ? zt_min_heap_override : 512;
INCLUDE sections.ld
