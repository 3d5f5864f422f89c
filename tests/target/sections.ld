/*
 * Sections shared by the board scripts (mps2.ld, microbit.ld), which define
 * MEMORY { FLASH, RAM } and ZT_STACK_SIZE, then INCLUDE this file.
 *
 * RAM, bottom to top: .data, .bss, heap (the test program's; the library
 * uses none), a 32-byte guard (an MPU no-access region on ARMv7-M), the
 * stack. The vector table sits at the code origin, where QEMU loads the
 * initial SP and PC from.
 */
ENTRY(Reset_Handler)

SECTIONS
{
    .vectors : { KEEP(*(.vectors)) } > FLASH

    .text : {
        *(.text .text.*)
        *(.rodata .rodata.*)
        KEEP(*(.init)) KEEP(*(.fini))
        . = ALIGN(4);
        __preinit_array_start = .; KEEP(*(.preinit_array)) __preinit_array_end = .;
        __init_array_start = .; KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) __init_array_end = .;
        __fini_array_start = .; KEEP(*(SORT(.fini_array.*))) KEEP(*(.fini_array)) __fini_array_end = .;
    } > FLASH

    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx : {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > FLASH

    . = ALIGN(4);
    __data_load = LOADADDR(.data);
    .data : ALIGN(4) {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH

    .bss (NOLOAD) : ALIGN(4) {
        __bss_start__ = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        __bss_end__ = .;
    } > RAM

    __stack_top = ORIGIN(RAM) + LENGTH(RAM);
    __stack_limit = __stack_top - ZT_STACK_SIZE;
    __stack_guard = __stack_limit - 32;
    __heap_start = ALIGN(__bss_end__, 8);
    __heap_end = __stack_guard;
    end = __heap_start;

    ASSERT(__stack_guard % 32 == 0, "stack guard must be 32-byte aligned")
    ASSERT(__heap_end >= __heap_start + ZT_MIN_HEAP, "RAM overflow: .data + .bss + heap + stack do not fit")

    /DISCARD/ : { *(.ARM.attributes.discard) }
}
