/*
 * The runner behind tests/target/cmocka/cmocka.h. Output follows CMocka
 * 1.1's lines ("[ RUN      ]", "[       OK ]", "[  FAILED  ]", ...), so a
 * log reads the same on host and target. Integers are printed by hand:
 * newlib-nano's printf has no %ll.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmocka.h"

enum { ZT_PASS = 0, ZT_FAIL = 1, ZT_SKIP = 2 };

static jmp_buf zt_jmp;      /* the running test's exit (the runner's own state) */
static int zt_in_test;      /* a test is running: failures longjmp */

void print_message(const char *const format, ...)
{
    va_list ap;
    va_start(ap, format);
    vprintf(format, ap);
    va_end(ap);
}

void print_error(const char *const format, ...)
{
    va_list ap;
    fflush(stdout);
    va_start(ap, format);
    vfprintf(stderr, format, ap);
    va_end(ap);
    fflush(stderr);
}

/* Decimal and hexadecimal of a 64-bit value, without %ll. */
static const char *dec(char *buf, LargestIntegralType v, int is_signed)
{
    char tmp[24];
    int n = 0, neg = 0;
    char *p = buf;
    if (is_signed && (intmax_t)v < 0) {
        neg = 1;
        v = (LargestIntegralType)0 - v;
    }
    do {
        tmp[n++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u);
    if (neg) {
        *p++ = '-';
    }
    while (n > 0) {
        *p++ = tmp[--n];
    }
    *p = '\0';
    return buf;
}

static const char *hex(char *buf, LargestIntegralType v)
{
    char tmp[20];
    int n = 0;
    char *p = buf;
    do {
        tmp[n++] = "0123456789abcdef"[(int)(v & 0xFu)];
        v >>= 4;
    } while (v != 0u);
    *p++ = '0';
    *p++ = 'x';
    while (n > 0) {
        *p++ = tmp[--n];
    }
    *p = '\0';
    return buf;
}

/* Leave the running test; outside a test (a group fixture) there is
   nowhere to go back to, so the program ends with a failure. */
static void stop(int how)
{
    if (zt_in_test) {
        longjmp(zt_jmp, how);
    }
    print_error("[  ERROR   ] failure outside a test\n");
    exit(1);
}

static void failure_at(const char *file, int line)
{
    print_error("[   LINE   ] --- %s:%d: error: Failure!\n", file, line);
    stop(ZT_FAIL);
}

void _assert_true(const LargestIntegralType result, const char *const expression,
                  const char *const file, const int line)
{
    if (!result) {
        print_error("%s\n", expression);
        failure_at(file, line);
    }
}

void _assert_int_ge0(const LargestIntegralType result, const char *const expression,
                     const char *const file, const int line)
{
    if ((intmax_t)result < 0) {
        char b[24];
        print_error("%s < 0, value %s\n", expression, dec(b, result, 1));
        failure_at(file, line);
    }
}

static void print_pair(const char *op, LargestIntegralType a, LargestIntegralType b)
{
    char da[24], db[24], ha[20], hb[20];
    print_error("%s (%s) %s %s (%s)\n", dec(da, a, 1), hex(ha, a), op, dec(db, b, 1), hex(hb, b));
}

void _assert_int_equal(const LargestIntegralType a, const LargestIntegralType b,
                       const char *const file, const int line)
{
    if (a != b) {
        print_pair("!=", a, b);
        failure_at(file, line);
    }
}

void _assert_int_not_equal(const LargestIntegralType a, const LargestIntegralType b,
                           const char *const file, const int line)
{
    if (a == b) {
        print_pair("==", a, b);
        failure_at(file, line);
    }
}

void _assert_in_range(const LargestIntegralType value, const LargestIntegralType minimum,
                      const LargestIntegralType maximum, const char *const file,
                      const int line)
{
    if (value < minimum || value > maximum) {
        char a[24], b[24], c[24];
        print_error("%s is not within the range %s-%s\n", dec(a, value, 0), dec(b, minimum, 0),
                    dec(c, maximum, 0));
        failure_at(file, line);
    }
}

void _assert_string_equal(const char *const a, const char *const b, const char *const file,
                          const int line)
{
    if (a == NULL || b == NULL ? a != b : strcmp(a, b) != 0) {
        print_error("\"%s\" != \"%s\"\n", a ? a : "(null)", b ? b : "(null)");
        failure_at(file, line);
    }
}

void _assert_string_not_equal(const char *const a, const char *const b,
                              const char *const file, const int line)
{
    if (a == NULL || b == NULL ? a == b : strcmp(a, b) == 0) {
        print_error("\"%s\" == \"%s\"\n", a ? a : "(null)", b ? b : "(null)");
        failure_at(file, line);
    }
}

void _assert_memory_equal(const void *const a, const void *const b, const size_t size,
                          const char *const file, const int line)
{
    const unsigned char *pa = a, *pb = b;
    size_t i, differ = 0, first = 0;
    if (a == NULL || b == NULL) {
        print_error("memory compare with a NULL pointer\n");
        failure_at(file, line);
        return;
    }
    for (i = 0; i < size; ++i) {
        if (pa[i] != pb[i]) {
            if (differ == 0) {
                first = i;
            }
            ++differ;
        }
    }
    if (differ != 0) {
        print_error("difference at offset %lu 0x%02x 0x%02x\n%lu bytes of %p and %p differ\n",
                    (unsigned long)first, pa[first], pb[first], (unsigned long)differ, a, b);
        failure_at(file, line);
    }
}

void _assert_memory_not_equal(const void *const a, const void *const b, const size_t size,
                              const char *const file, const int line)
{
    if (a == NULL || b == NULL || memcmp(a, b, size) == 0) {
        print_error("%lu bytes of %p and %p the same\n", (unsigned long)size, a, b);
        failure_at(file, line);
    }
}

void _fail(const char *const file, const int line)
{
    failure_at(file, line);
    exit(1); /* not reached: failure_at() does not return */
}

void _fail_msg(const char *const file, const int line, const char *const format, ...)
{
    va_list ap;
    fflush(stdout);
    fputs("ERROR: ", stderr);
    va_start(ap, format);
    vfprintf(stderr, format, ap);
    va_end(ap);
    fputs("\n", stderr);
    _fail(file, line);
}

void _skip(const char *const file, const int line)
{
    (void)file;
    (void)line;
    if (zt_in_test) {
        longjmp(zt_jmp, ZT_SKIP);
    }
    print_error("[  ERROR   ] skip() outside a test at %s:%d\n", file, line);
    exit(1);
}

static int run_one(const struct CMUnitTest *t, void *group_state)
{
    /* volatile: read after longjmp */
    volatile int result = ZT_PASS;
    void *volatile state = t->initial_state != NULL ? t->initial_state : group_state;
    int how;

    printf("[ RUN      ] %s\n", t->name);
    fflush(stdout);
    if (t->setup_func != NULL) {
        int rc = t->setup_func((void **)&state);
        if (rc != 0) {
            print_error("[  ERROR   ] %s: test setup failed (%d)\n", t->name, rc);
            return ZT_FAIL;
        }
    }
    zt_in_test = 1;
    how = setjmp(zt_jmp);
    if (how == 0) {
        t->test_func((void **)&state);
    } else {
        result = how;
    }
    zt_in_test = 0;
    if (t->teardown_func != NULL) {
        int rc = t->teardown_func((void **)&state);
        if (rc != 0 && result == ZT_PASS) {
            print_error("[  ERROR   ] %s: test teardown failed (%d)\n", t->name, rc);
            result = ZT_FAIL;
        }
    }
    if (result == ZT_PASS) {
        printf("[       OK ] %s\n", t->name);
    } else if (result == ZT_SKIP) {
        printf("[  SKIPPED ] %s\n", t->name);
    } else {
        printf("[  FAILED  ] %s\n", t->name);
    }
    fflush(stdout);
    return result;
}

int _cmocka_run_group_tests(const char *group_name, const struct CMUnitTest *const tests,
                            const size_t num_tests, CMFixtureFunction group_setup,
                            CMFixtureFunction group_teardown)
{
    size_t i, passed = 0, failed = 0, skipped = 0, group_errors = 0;
    void *group_state = NULL;
    /* Indices of the failed and skipped tests, for the summary. */
    enum { MAX_LISTED = 256 };
    static unsigned short failed_idx[MAX_LISTED];
    static unsigned short skipped_idx[MAX_LISTED];

    printf("[==========] %s: Running %lu test(s).\n", group_name, (unsigned long)num_tests);
    if (group_setup != NULL && group_setup(&group_state) != 0) {
        printf("[  ERROR   ] %s: group setup failed\n", group_name);
        return (int)(num_tests > 0 ? num_tests : 1);
    }
    for (i = 0; i < num_tests; ++i) {
        int r;
        if (tests[i].test_func == NULL) {
            continue; /* CMocka skips entries without a test (fixtures only) */
        }
        r = run_one(&tests[i], group_state);
        if (r == ZT_PASS) {
            ++passed;
        } else if (r == ZT_SKIP) {
            if (skipped < MAX_LISTED) {
                skipped_idx[skipped] = (unsigned short)i;
            }
            ++skipped;
        } else {
            if (failed < MAX_LISTED) {
                failed_idx[failed] = (unsigned short)i;
            }
            ++failed;
        }
    }
    if (group_teardown != NULL && group_teardown(&group_state) != 0) {
        printf("[  ERROR   ] %s: group teardown failed\n", group_name);
        group_errors = 1;
    }
    printf("[==========] %s: %lu test(s) run.\n", group_name, (unsigned long)num_tests);
    printf("[  PASSED  ] %lu test(s).\n", (unsigned long)passed);
    if (skipped != 0) {
        printf("[  SKIPPED ] %s: %lu test(s), listed below:\n", group_name,
               (unsigned long)skipped);
        for (i = 0; i < skipped && i < MAX_LISTED; ++i) {
            printf("[  SKIPPED ] %s\n", tests[skipped_idx[i]].name);
        }
    }
    if (failed != 0) {
        printf("[  FAILED  ] %s: %lu test(s), listed below:\n", group_name,
               (unsigned long)failed);
        for (i = 0; i < failed && i < MAX_LISTED; ++i) {
            printf("[  FAILED  ] %s\n", tests[failed_idx[i]].name);
        }
        printf("\n %lu FAILED TEST(S)\n", (unsigned long)failed);
    }
    fflush(stdout);
    return (int)(failed + group_errors);
}
