/*
 * Run-time support for zcal's test programs on QEMU Cortex-M boards:
 * start-up, semihosting exit, fault reporting, stack painting and the
 * instruction-count marker. See tests/target/README.md.
 */
#ifndef ZT_RT_H
#define ZT_RT_H

#include <stdint.h>

/** Exit code of a program that took a fault (HardFault, MemManage, ...). */
#define ZT_EXIT_FAULT 99
/** Exit code when the stack reached its limit (paint gone at the bottom). */
#define ZT_EXIT_STACK 98

/** Paint the stack from its limit up to the caller's SP. */
void zt_stack_paint(void);
/** Lowest stack address written since the last paint (the caller's SP if none). */
uintptr_t zt_stack_low(void);
/** Current stack pointer. */
uintptr_t zt_stack_sp(void);
/** Stack region, from the linker script. */
uintptr_t zt_stack_top(void);
uintptr_t zt_stack_size(void);

/** Bytes the test program's heap has handed out (malloc via _sbrk). */
uintptr_t zt_heap_used(void);

/**
 * Instruction-count marker: does nothing, but tests/target/tools/icount.c
 * (the QEMU plugin) records the running instruction count each time it
 * executes, tagged with the value printed just before (see zt_mark()).
 */
void zt_mark(uint32_t id);

/** Exit through semihosting with a status, flushing stdio (never returns). */
void zt_exit(int status) __attribute__((noreturn));

#endif
