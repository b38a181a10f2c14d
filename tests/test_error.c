/* Errors, asserts and the floating-point contraction probe. */
#include "testlib.h"

#include "softdisk/box.h"
#include "softdisk/error.h"

#include <string.h>

static void test_error_fp_contract_probe_is_not_fused(void **state)
{
    /* a b = 1 - 2^-54 exactly; rounded to double that is a tie between
     * 1 - 2^-53 and 1, which rounds to even, 1. So the two-step value is
     * 1 - 1 = 0, while a fused multiply-add gives -2^-54. */
    const double a = 1.0 + 0x1p-27, b = 1.0 - 0x1p-27, c = -1.0;
    (void)state;
    sd_assert_bits_equal(sd_error_fp_contract_probe(a, b, c), 0.0);
}

static void test_error_set_and_prefix_chain(void **state)
{
    struct sd_error err;
    enum sd_status st;
    (void)state;
    sd_error_clear(&err);
    st = sd_error_set(&err, SD_EINVAL, "f.c", 12, "value %d is bad", 7);
    assert_int_equal(st, SD_EINVAL);
    assert_string_equal(err.msg, "value 7 is bad");
    assert_int_equal(err.line, 12);
    assert_int_equal(sd_error_prefix(&err, "file %s", "p.ini"), SD_EINVAL);
    assert_string_equal(err.msg, "file p.ini: value 7 is bad");
}

static void test_error_prefix_truncates_long_messages(void **state)
{
    struct sd_error err;
    char big[2 * SD_ERROR_MSG_LEN];
    (void)state;
    memset(big, 'a', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    sd_error_set(&err, SD_EIO, "f.c", 1, "%s", big);
    sd_error_prefix(&err, "%s", big);
    assert_int_equal(strlen(err.msg), SD_ERROR_MSG_LEN - 1);
}

static void test_error_names_are_distinct(void **state)
{
    int a, b;
    (void)state;
    for (a = SD_OK; a <= SD_EMAXITER; a++)
        for (b = a + 1; b <= SD_EMAXITER; b++)
            assert_string_not_equal(sd_error_name((enum sd_status)a),
                                    sd_error_name((enum sd_status)b));
}

static void test_error_assert_fires_on_broken_invariant(void **state)
{
    struct sd_box box;
    (void)state;
    assert_int_equal(sd_box_init(&box, 10.0, 0, NULL), SD_OK);
    /* Shearing a periodic box is a bug, caught by SD_ASSERT. */
    expect_assert_failure(sd_box_shear(&box, 0.1));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_error_fp_contract_probe_is_not_fused),
        cmocka_unit_test(test_error_set_and_prefix_chain),
        cmocka_unit_test(test_error_prefix_truncates_long_messages),
        cmocka_unit_test(test_error_names_are_distinct),
        cmocka_unit_test(test_error_assert_fires_on_broken_invariant),
    };
    return cmocka_run_group_tests_name("error", tests, NULL, NULL);
}
