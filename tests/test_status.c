/* test_status.c - every status, stop reason and init kind has a distinct name. */
#include "ztest.h"

#include <limits.h>
#include <string.h>

static void test_status_names_unique(void **state)
{
    int i, j;
    (void)state;
    for (i = 0; i < ZCAL_STATUS_COUNT; ++i) {
        const char *a = zcal_status_str((zcal_status)-i);
        assert_non_null(a);
        assert_true(strncmp(a, "ZCAL_", 5) == 0);
        assert_true(strcmp(a, "ZCAL_ERR_UNKNOWN") != 0);
        assert_true(strlen(zcal_status_message((zcal_status)-i)) > 5);
        for (j = 0; j < i; ++j) {
            assert_true(strcmp(a, zcal_status_str((zcal_status)-j)) != 0);
        }
    }
    assert_string_equal(zcal_status_str(ZCAL_OK), "ZCAL_OK");
    assert_string_equal(zcal_status_str(ZCAL_ERR_COLLINEAR), "ZCAL_ERR_COLLINEAR");
    assert_string_equal(zcal_status_str(ZCAL_ERR_BLOB_CONTENT), "ZCAL_ERR_BLOB_CONTENT");
    assert_string_equal(zcal_status_str(ZCAL_ERR_NOT_BUILT), "ZCAL_ERR_NOT_BUILT");
#if ZCAL_STATUS_MESSAGES
    assert_string_equal(zcal_status_message(ZCAL_ERR_NOT_BUILT),
                        "this build of zcal has the stage the call needs compiled out");
#else
    assert_string_equal(zcal_status_message(ZCAL_ERR_NOT_BUILT), "ZCAL_ERR_NOT_BUILT");
#endif
    assert_string_equal(zcal_status_str((zcal_status)1), "ZCAL_ERR_UNKNOWN");
    assert_string_equal(zcal_status_str((zcal_status)-ZCAL_STATUS_COUNT), "ZCAL_ERR_UNKNOWN");
    assert_string_equal(zcal_status_message((zcal_status)-1000), "unknown status code");
    assert_string_equal(zcal_status_str((zcal_status)INT_MIN), "ZCAL_ERR_UNKNOWN"); /* no overflow */
    assert_string_equal(zcal_status_str((zcal_status)INT_MAX), "ZCAL_ERR_UNKNOWN");
}

static void test_other_names(void **state)
{
    (void)state;
    assert_string_equal(zcal_stop_str(ZCAL_STOP_SMALL_COST), "small_cost");
    assert_string_equal(zcal_stop_str(ZCAL_STOP_MAX_ITER), "max_iter");
    assert_string_equal(zcal_stop_str((zcal_stop_reason)99), "unknown");
    assert_string_equal(zcal_init_str(ZCAL_INIT_ZHANG), "zhang");
    assert_string_equal(zcal_init_str(ZCAL_INIT_FALLBACK), "fallback");
    assert_string_equal(zcal_init_str((zcal_init_kind)99), "unknown");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_status_names_unique),
        cmocka_unit_test(test_other_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
