/*
 * Start-up for the QEMU Cortex-M boards zcal's tests run on (mps2-an386
 * Cortex-M4F, mps2-an500 Cortex-M7, microbit Cortex-M0). Thumb-1 only, so
 * the same file assembles for ARMv6-M and ARMv7E-M.
 *
 * Reset: paint the whole stack with ZT_STACK_PAINT (so the high-water mark
 * can be read at exit), turn the FPU on when there is one (QEMU faults on
 * the first VFP instruction otherwise), then zt_start() in rt.c does the
 * rest in C.
 *
 * Also here, because they must not touch the stack they measure:
 *   zt_stack_paint()  paint from __stack_limit up to the caller's SP;
 *   zt_stack_low()    lowest stack address written since the last paint.
 */
        .syntax unified
        .thumb

#define ZT_STACK_PAINT 0xC5A3E96B

        .section .vectors, "a", %progbits
        .align  2
        .global zt_vectors
zt_vectors:
        .word   __stack_top
        .word   Reset_Handler
        .word   zt_fault_nmi
        .word   zt_fault_hard
        .word   zt_fault_mem
        .word   zt_fault_bus
        .word   zt_fault_usage
        .word   0, 0, 0, 0
        .word   zt_fault_other          /* SVC */
        .word   zt_fault_other          /* DebugMon */
        .word   0
        .word   zt_fault_other          /* PendSV */
        .word   zt_fault_other          /* SysTick */
        .rept   48
        .word   zt_fault_other          /* external interrupts: none expected */
        .endr

        .text
        .align  1

        .global Reset_Handler
        .type   Reset_Handler, %function
        .thumb_func
Reset_Handler:
        ldr     r0, =__stack_limit
        ldr     r1, =__stack_top
        ldr     r2, =ZT_STACK_PAINT
1:      cmp     r0, r1
        bhs     2f
        str     r2, [r0]
        adds    r0, r0, #4
        b       1b
2:
#if defined(__ARM_FP)
        /* CPACR: full access to CP10 and CP11. */
        ldr     r0, =0xE000ED88
        ldr     r1, [r0]
        ldr     r2, =(0xF << 20)
        orrs    r1, r1, r2
        str     r1, [r0]
        dsb
        isb
#endif
        bl      zt_start
3:      b       3b                      /* zt_start does not return */
        .size   Reset_Handler, . - Reset_Handler

/* void zt_stack_paint(void): a leaf without a frame, so SP here is the
   caller's SP. Paints [__stack_limit, SP). */
        .global zt_stack_paint
        .type   zt_stack_paint, %function
        .thumb_func
zt_stack_paint:
        ldr     r0, =__stack_limit
        mov     r1, sp
        ldr     r2, =ZT_STACK_PAINT
1:      cmp     r0, r1
        bhs     2f
        str     r2, [r0]
        adds    r0, r0, #4
        b       1b
2:      bx      lr
        .size   zt_stack_paint, . - zt_stack_paint

/* uintptr_t zt_stack_sp(void): the caller's SP (leaf, no frame). */
        .global zt_stack_sp
        .type   zt_stack_sp, %function
        .thumb_func
zt_stack_sp:
        mov     r0, sp
        bx      lr
        .size   zt_stack_sp, . - zt_stack_sp

/* uintptr_t zt_stack_low(void): first word from __stack_limit upwards that
   no longer holds the paint (the lowest address used), or the caller's SP
   if the paint is intact up to it. Leaf, no frame. */
        .global zt_stack_low
        .type   zt_stack_low, %function
        .thumb_func
zt_stack_low:
        ldr     r0, =__stack_limit
        mov     r1, sp
        ldr     r2, =ZT_STACK_PAINT
1:      cmp     r0, r1
        bhs     2f
        ldr     r3, [r0]
        cmp     r3, r2
        bne     3f
        adds    r0, r0, #4
        b       1b

2:      mov     r0, r1
3:      bx      lr
        .size   zt_stack_low, . - zt_stack_low

/* Fault entry: hand the exception frame (MSP or PSP) and the vector name
   to zt_fault() in rt.c, which reports and exits with code 99. */
        .macro  ZT_FAULT name, id
        .global \name
        .type   \name, %function
        .thumb_func
\name:
        movs    r1, #\id
        b       zt_fault_entry
        .size   \name, . - \name
        .endm

        ZT_FAULT zt_fault_nmi, 0
        ZT_FAULT zt_fault_hard, 1
        ZT_FAULT zt_fault_mem, 2
        ZT_FAULT zt_fault_bus, 3
        ZT_FAULT zt_fault_usage, 4
        ZT_FAULT zt_fault_other, 5

/* r1 = vector id. Read the stacked PC and LR unless the frame lies below
   the stack (an overflow), then restart on a fresh stack and call
   zt_fault(pc, id, lr), which never returns. */
        .type   zt_fault_entry, %function
        .thumb_func
zt_fault_entry:
        mov     r0, lr
        movs    r2, #4
        tst     r0, r2
        beq     1f
        mrs     r3, psp
        b       2f
1:      mrs     r3, msp
2:      movs    r0, #0
        movs    r2, #0
        ldr     r4, =__stack_limit
        cmp     r3, r4
        blo     3f
        ldr     r4, =__stack_top
        subs    r4, r4, #32
        cmp     r3, r4
        bhi     3f
        ldr     r0, [r3, #24]
        ldr     r2, [r3, #20]
3:      ldr     r3, =__stack_top
        mov     sp, r3
        ldr     r3, =zt_fault
        bx      r3
        .size   zt_fault_entry, . - zt_fault_entry

        .ltorg
