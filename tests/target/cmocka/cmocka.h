/*
 * A small CMocka-compatible runner for zcal's unit tests on Cortex-M
 * targets (tests/target/cmocka/cmocka.c). It provides the subset of
 * CMocka 1.1 the tests use, with the same names, the same output lines
 * and the same exit-status convention (cmocka_run_group_tests returns the
 * number of failed tests). No mocking, no allocation tracking, no signal
 * catching: on the target a fault ends the run through the fault handler
 * (exit 99), which the QEMU runner reports as a failure.
 *
 * Like the real header it expects <stdarg.h>, <stddef.h>, <setjmp.h> and
 * <stdint.h> first; it includes them itself as well.
 */
#ifndef ZT_CMOCKA_H
#define ZT_CMOCKA_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

typedef uintmax_t LargestIntegralType;
#define cast_to_largest_integral_type(value) ((LargestIntegralType)(value))
#define cast_ptr_to_largest_integral_type(value) ((LargestIntegralType)(uintptr_t)(value))

typedef void (*CMUnitTestFunction)(void **state);
typedef int (*CMFixtureFunction)(void **state);

struct CMUnitTest {
    const char *name;
    CMUnitTestFunction test_func;
    CMFixtureFunction setup_func;
    CMFixtureFunction teardown_func;
    void *initial_state;
};

#define cmocka_unit_test(f) {#f, f, NULL, NULL, NULL}
#define cmocka_unit_test_setup(f, setup) {#f, f, setup, NULL, NULL}
#define cmocka_unit_test_teardown(f, teardown) {#f, f, NULL, teardown, NULL}
#define cmocka_unit_test_setup_teardown(f, setup, teardown) {#f, f, setup, teardown, NULL}
#define cmocka_unit_test_prestate(f, state) {#f, f, NULL, NULL, state}
#define cmocka_unit_test_prestate_setup_teardown(f, setup, teardown, state)                  \
    {#f, f, setup, teardown, state}

#define cmocka_run_group_tests(group_tests, group_setup, group_teardown)                      \
    _cmocka_run_group_tests(#group_tests, group_tests,                                         \
                            sizeof(group_tests) / sizeof((group_tests)[0]), group_setup,       \
                            group_teardown)
#define cmocka_run_group_tests_name(group_name, group_tests, group_setup, group_teardown)     \
    _cmocka_run_group_tests(group_name, group_tests,                                           \
                            sizeof(group_tests) / sizeof((group_tests)[0]), group_setup,       \
                            group_teardown)

int _cmocka_run_group_tests(const char *group_name, const struct CMUnitTest *const tests,
                            const size_t num_tests, CMFixtureFunction group_setup,
                            CMFixtureFunction group_teardown);

/* ---- assertions --------------------------------------------------------- */
#define assert_true(c) _assert_true(!!(c), #c, __FILE__, __LINE__)
#define assert_false(c) _assert_true(!(c), "!(" #c ")", __FILE__, __LINE__)
#define assert_non_null(c) _assert_true((c) != NULL, #c " != NULL", __FILE__, __LINE__)
#define assert_null(c) _assert_true((c) == NULL, #c " == NULL", __FILE__, __LINE__)
#define assert_return_code(rc, error)                                                        \
    _assert_int_ge0(cast_to_largest_integral_type(rc), #rc, __FILE__, __LINE__)
#define assert_int_equal(a, b)                                                               \
    _assert_int_equal(cast_to_largest_integral_type(a), cast_to_largest_integral_type(b),    \
                      __FILE__, __LINE__)
#define assert_int_not_equal(a, b)                                                           \
    _assert_int_not_equal(cast_to_largest_integral_type(a),                                 \
                          cast_to_largest_integral_type(b), __FILE__, __LINE__)
#define assert_ptr_equal(a, b)                                                               \
    _assert_int_equal(cast_ptr_to_largest_integral_type(a),                                 \
                      cast_ptr_to_largest_integral_type(b), __FILE__, __LINE__)
#define assert_ptr_not_equal(a, b)                                                           \
    _assert_int_not_equal(cast_ptr_to_largest_integral_type(a),                             \
                          cast_ptr_to_largest_integral_type(b), __FILE__, __LINE__)
#define assert_in_range(value, minimum, maximum)                                             \
    _assert_in_range(cast_to_largest_integral_type(value),                                  \
                     cast_to_largest_integral_type(minimum),                                \
                     cast_to_largest_integral_type(maximum), __FILE__, __LINE__)
#define assert_string_equal(a, b) _assert_string_equal((a), (b), __FILE__, __LINE__)
#define assert_string_not_equal(a, b) _assert_string_not_equal((a), (b), __FILE__, __LINE__)
#define assert_memory_equal(a, b, size)                                                      \
    _assert_memory_equal((const void *)(a), (const void *)(b), (size_t)(size), __FILE__,     \
                         __LINE__)
#define assert_memory_not_equal(a, b, size)                                                  \
    _assert_memory_not_equal((const void *)(a), (const void *)(b), (size_t)(size),           \
                             __FILE__, __LINE__)

#define fail() _fail(__FILE__, __LINE__)
#define fail_msg(...) _fail_msg(__FILE__, __LINE__, __VA_ARGS__)
#define skip() _skip(__FILE__, __LINE__)

void print_message(const char *const format, ...) __attribute__((format(printf, 1, 2)));
void print_error(const char *const format, ...) __attribute__((format(printf, 1, 2)));

void _assert_true(const LargestIntegralType result, const char *const expression,
                  const char *const file, const int line);
void _assert_int_ge0(const LargestIntegralType result, const char *const expression,
                     const char *const file, const int line);
void _assert_int_equal(const LargestIntegralType a, const LargestIntegralType b,
                       const char *const file, const int line);
void _assert_int_not_equal(const LargestIntegralType a, const LargestIntegralType b,
                           const char *const file, const int line);
void _assert_in_range(const LargestIntegralType value, const LargestIntegralType minimum,
                      const LargestIntegralType maximum, const char *const file,
                      const int line);
void _assert_string_equal(const char *const a, const char *const b, const char *const file,
                          const int line);
void _assert_string_not_equal(const char *const a, const char *const b,
                              const char *const file, const int line);
void _assert_memory_equal(const void *const a, const void *const b, const size_t size,
                          const char *const file, const int line);
void _assert_memory_not_equal(const void *const a, const void *const b, const size_t size,
                              const char *const file, const int line);
void _fail(const char *const file, const int line) __attribute__((noreturn));
void _fail_msg(const char *const file, const int line, const char *const format, ...)
    __attribute__((noreturn, format(printf, 3, 4)));
void _skip(const char *const file, const int line) __attribute__((noreturn));

#endif /* ZT_CMOCKA_H */
