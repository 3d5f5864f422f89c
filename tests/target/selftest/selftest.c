/*
 * Programs that must FAIL under tests/target/run.sh, one per ZT_MODE, so
 * that the harness is shown to catch each way a test can go wrong (and one
 * that must pass). Built and judged by tests/target/tools/selftest.sh.
 *   0 a passing CMocka test          -> PASS
 *   1 a failing assertion            -> FAIL (exit 1)
 *   2 a bus fault                    -> FAIL (FAULT, exit 99)
 *   3 an endless loop                -> FAIL (HANG, timeout)
 *   4 runaway recursion              -> FAIL (FAULT or STACK OVERFLOW)
 *   5 exit 0 without running a test  -> FAIL (no CMocka summary)
 *   6 abort()                        -> FAIL (exit 1... from abort)
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#ifndef ZT_MODE
#define ZT_MODE 0
#endif

static volatile uint32_t sink;

static uint32_t deep(uint32_t n)
{
    volatile unsigned char frame[256];
    memset((void *)frame, (int)n, sizeof frame);
    /* not a tail call: the frame is read after the recursive call */
    return n == 0u ? 0u : deep(n - 1u) + frame[n % sizeof frame];
}

static void test_mode(void **state)
{
    (void)state;
    switch (ZT_MODE) {
    case 1: assert_int_equal(1, 2); break;
    case 2: sink = *(volatile uint32_t *)0xE0100000u; /* unmapped on every board */ break;
    case 3: for (;;) { sink++; } break;
    case 4: sink = deep(1000000u); break;
    case 6: abort(); break;
    default: assert_true(1); break;
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_mode)};
    if (ZT_MODE == 5) {
        return 0;
    }
    return cmocka_run_group_tests(tests, NULL, NULL);
}
