/* QEMU mps2-an386 (Cortex-M4F) and mps2-an500 (Cortex-M7): code at 0, 4 MiB;
   RAM at 0x20000000, 4 MiB. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
ZT_STACK_SIZE = DEFINED(zt_stack_size_override) ? zt_stack_size_override : 256K;
ZT_MIN_HEAP = DEFINED(zt_min_heap_override) ? zt_min_heap_override : 64K;
INCLUDE sections.ld
