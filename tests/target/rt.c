/*
 * C half of the start-up (startup.S paints the stack and enables the FPU,
 * then calls zt_start): copy .data, clear .bss, open the semihosting
 * handles, give stdout/stderr small static buffers (no malloc, bounded
 * stack in printf), run main() and exit with its status through
 * semihosting, which QEMU turns into its own exit status.
 *
 * At exit it prints the stack high-water mark of the whole run; a run that
 * wore the paint off the bottom of the stack exits ZT_EXIT_STACK. Faults
 * print the vector, PC, LR and the fault status registers and exit
 * ZT_EXIT_FAULT. A program that hangs is stopped by `timeout` in run.sh.
 */
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rt.h"

extern uint32_t __data_load[], __data_start[], __data_end[];
extern uint32_t __bss_start__[], __bss_end__[];
extern char __heap_start[], __heap_end[];
extern uint32_t __stack_limit[], __stack_top[];

extern void initialise_monitor_handles(void);
extern int main(void);
void zt_start(void) __attribute__((noreturn, used));
void zt_fault(uint32_t pc, uint32_t id, uint32_t lr) __attribute__((noreturn, used));
void *_sbrk(ptrdiff_t incr);

/* ---- semihosting, raw (usable from a fault handler) -------------------- */
#define SH_SYS_WRITE0 0x04
#define SH_SYS_EXIT 0x18
#define SH_SYS_EXIT_EXTENDED 0x20
#define SH_ADP_STOPPED_APPLICATION_EXIT 0x20026

static uint32_t sh_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static void sh_puts(const char *s)
{
    (void)sh_call(SH_SYS_WRITE0, s);
}

static void __attribute__((noreturn)) sh_exit(int status)
{
    uint32_t block[2] = {SH_ADP_STOPPED_APPLICATION_EXIT, (uint32_t)status};
    (void)sh_call(SH_SYS_EXIT_EXTENDED, block);
    /* QEMU always supports the extended call; if not, at least stop. */
    (void)sh_call(SH_SYS_EXIT, (const void *)(uintptr_t)SH_ADP_STOPPED_APPLICATION_EXIT);
    for (;;) {
    }
}

static char *hex32(char *p, uint32_t v)
{
    int i;
    *p++ = '0';
    *p++ = 'x';
    for (i = 28; i >= 0; i -= 4) {
        *p++ = "0123456789abcdef"[(v >> i) & 0xFu];
    }
    return p;
}

/* ---- stack -------------------------------------------------------------- */
uintptr_t zt_stack_top(void) { return (uintptr_t)__stack_top; }
uintptr_t zt_stack_size(void) { return (uintptr_t)__stack_top - (uintptr_t)__stack_limit; }

void __attribute__((noinline)) zt_mark(uint32_t id)
{
    /* The plugin watches this function's first instruction; the asm keeps
       the call from being optimised away. */
    __asm__ volatile("" : : "r"(id) : "memory");
}

static void report_stack(void)
{
    uintptr_t low = zt_stack_low();
    unsigned long used = (unsigned long)((uintptr_t)__stack_top - low);
    fflush(stdout);
    fprintf(stderr, "zt: stack high-water %lu of %lu bytes; heap used %lu of %lu bytes\n", used,
            (unsigned long)zt_stack_size(), (unsigned long)zt_heap_used(),
            (unsigned long)(__heap_end - __heap_start));
    fflush(stderr);
    if (low <= (uintptr_t)__stack_limit) {
        sh_puts("zt: STACK OVERFLOW: the paint is gone at the stack limit\n");
        sh_exit(ZT_EXIT_STACK);
    }
}

void zt_exit(int status)
{
    exit(status); /* atexit: report_stack; then librdimon's _exit (SYS_EXIT_EXTENDED) */
}

/* ---- heap: a fixed region between .bss and the stack guard -------------- */
static char *brk_now = NULL; /* the test program's heap (the library has none) */

uintptr_t zt_heap_used(void)
{
    return brk_now == NULL ? 0u : (uintptr_t)(brk_now - __heap_start);
}

void *_sbrk(ptrdiff_t incr)
{
    char *prev;
    if (brk_now == NULL) {
        brk_now = __heap_start;
    }
    if (incr < 0 ? (brk_now + incr < __heap_start)
                 : ((size_t)incr > (size_t)(__heap_end - brk_now))) {
        sh_puts("zt: heap exhausted (an allocation failed)\n");
        errno = ENOMEM;
        return (void *)-1;
    }
    prev = brk_now;
    brk_now += incr;
    return prev;
}

/* ---- MPU guard below the stack (ARMv7-M only; the M0 of microbit has no MPU)
   A 32-byte no-access region at __stack_guard turns a stack overflow into
   a MemManage fault at once instead of silent corruption of the heap. */
#if defined(__ARM_ARCH_7M__) || defined(__ARM_ARCH_7EM__)
extern uint32_t __stack_guard[];
static void mpu_guard(void)
{
    volatile uint32_t *const mpu_type = (volatile uint32_t *)0xE000ED90u;
    volatile uint32_t *const mpu_ctrl = (volatile uint32_t *)0xE000ED94u;
    volatile uint32_t *const mpu_rnr = (volatile uint32_t *)0xE000ED98u;
    volatile uint32_t *const mpu_rbar = (volatile uint32_t *)0xE000ED9Cu;
    volatile uint32_t *const mpu_rasr = (volatile uint32_t *)0xE000EDA0u;
    volatile uint32_t *const shcsr = (volatile uint32_t *)0xE000ED24u;
    volatile uint32_t *const ccr = (volatile uint32_t *)0xE000ED14u;
    if (((*mpu_type >> 8) & 0xFFu) == 0u) {
        return; /* no MPU regions */
    }
    *mpu_rnr = 0;
    *mpu_rbar = (uint32_t)(uintptr_t)__stack_guard; /* 32-byte aligned */
    /* SIZE = 4 (2^(4+1) = 32 bytes), AP = 000 (no access), XN, enable. */
    *mpu_rasr = (1u << 28) | (4u << 1) | 1u;
    /* PRIVDEFENA: the default map for everything else; enable. */
    *mpu_ctrl = (1u << 2) | 1u;
    /* MemManage, BusFault, UsageFault get their own vectors; integer
       division by zero traps instead of yielding 0. */
    *shcsr |= (1u << 16) | (1u << 17) | (1u << 18);
    *ccr |= (1u << 4);
    __asm__ volatile("dsb\n\tisb" ::: "memory");
}
#endif

static char out_buf[128];
static char err_buf[128];

/* The guest's environment (getenv), from the build: -DZT_ENV='"NAME=value"'.
   The unit tests read a few knobs this way (ZCAL_TEST_QUICK). */
extern char **environ;
#ifdef ZT_ENV
static char zt_env_0[] = ZT_ENV;
static char *zt_env[] = {zt_env_0, NULL};
#endif

void zt_start(void)
{
    const uint32_t *src = __data_load;
    uint32_t *dst;
    for (dst = __data_start; dst < __data_end; ++dst) {
        *dst = *src++;
    }
    for (dst = __bss_start__; dst < __bss_end__; ++dst) {
        *dst = 0;
    }
#if defined(__ARM_ARCH_7M__) || defined(__ARM_ARCH_7EM__)
    mpu_guard();
#endif
#ifdef ZT_ENV
    environ = zt_env;
#endif
    initialise_monitor_handles();
    setvbuf(stdout, out_buf, _IOLBF, sizeof out_buf);
    setvbuf(stderr, err_buf, _IOLBF, sizeof err_buf);
    atexit(report_stack);
    exit(main());
}

/* ---- faults ------------------------------------------------------------- */
void zt_fault(uint32_t pc, uint32_t id, uint32_t lr)
{
    static const char *const names[] = {"NMI", "HardFault", "MemManage", "BusFault",
                                        "UsageFault", "unexpected exception"};
    char line[256]; /* longest message: about 180 characters */
    char *p = line;
    const char *s = "\nzt: FAULT: ";
    while (*s) {
        *p++ = *s++;
    }
    s = names[id < 6u ? id : 5u];
    while (*s) {
        *p++ = *s++;
    }
    s = " pc=";
    while (*s) {
        *p++ = *s++;
    }
    p = hex32(p, pc);
    s = " lr=";
    while (*s) {
        *p++ = *s++;
    }
    p = hex32(p, lr);
#if defined(__ARM_ARCH_7M__) || defined(__ARM_ARCH_7EM__)
    s = " cfsr=";
    while (*s) {
        *p++ = *s++;
    }
    p = hex32(p, *(volatile uint32_t *)0xE000ED28u);
    s = " hfsr=";
    while (*s) {
        *p++ = *s++;
    }
    p = hex32(p, *(volatile uint32_t *)0xE000ED2Cu);
    s = " mmfar=";
    while (*s) {
        *p++ = *s++;
    }
    p = hex32(p, *(volatile uint32_t *)0xE000ED34u);
#endif
    if (pc == 0u && lr == 0u) {
        s = " (exception frame outside the stack: stack overflow)";
        while (*s) {
            *p++ = *s++;
        }
    }
    *p++ = '\n';
    *p = '\0';
    sh_puts(line);
    sh_exit(ZT_EXIT_FAULT);
}
