/* The test helpers themselves: must-fail cases prove they can fail. */
#include "testlib.h"

#include <math.h>

static void test_testlib_close_accepts_within_tolerance(void **state)
{
    (void)state;
    assert_true(sd_test_close(1.0 + 1e-15, 1.0, 1e-14, 0.0));
    assert_true(sd_test_close(1e-20, 0.0, 0.0, 1e-19));
}

static void test_testlib_close_rejects_far_and_nonfinite(void **state)
{
    (void)state;
    /* Must-fail cases: each of these is what a broken result looks like. */
    assert_false(sd_test_close(1.0 + 1e-13, 1.0, 1e-14, 0.0));
    assert_false(sd_test_close(-1.0, 1.0, 0.5, 0.5));
    assert_false(sd_test_close((double)NAN, (double)NAN, 1.0, 1.0));
    assert_false(sd_test_close((double)INFINITY, (double)INFINITY, 1, 1));
}

static void test_testlib_bits_equal_sees_one_ulp_and_sign(void **state)
{
    (void)state;
    assert_true(sd_test_bits_equal(0.1, 0.1));
    assert_false(sd_test_bits_equal(0.1, nextafter(0.1, 1.0)));
    assert_false(sd_test_bits_equal(0.0, -0.0));
}

static void test_testlib_tmpdir_is_fresh_and_removed(void **state)
{
    const char *d = sd_test_tmpdir();
    char path[512];
    FILE *fp;
    (void)state;
    snprintf(path, sizeof path, "%s/x.txt", d);
    fp = fopen(path, "w");
    assert_non_null(fp);
    fputs("x\n", fp);
    fclose(fp);
    sd_test_rmdir(d);
    assert_null(fopen(path, "r"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_testlib_close_accepts_within_tolerance),
        cmocka_unit_test(test_testlib_close_rejects_far_and_nonfinite),
        cmocka_unit_test(test_testlib_bits_equal_sees_one_ulp_and_sign),
        cmocka_unit_test(test_testlib_tmpdir_is_fresh_and_removed),
    };
    return cmocka_run_group_tests_name("testlib", tests, NULL, NULL);
}
