/* The standard mixture and state validation (physics.md §1). */
#include "testlib.h"

#include "softdisk/state.h"

#include <string.h>

static void test_state_mixture_radii_and_phi(void **state)
{
    struct sd_state *s = sd_state_alloc(1000);
    struct sd_error err;
    size_t i, small = 0, large = 0;
    (void)state;
    assert_int_equal(
        sd_state_init_mixture(s, 0.9137, SD_POTENTIAL_HERTZIAN, 0, &err),
        SD_OK);
    for (i = 0; i < s->N; i++) {
        small += s->a[i] == 1.0;
        large += s->a[i] == 1.4;
    }
    assert_int_equal(small, 500);
    assert_int_equal(large, 500);
    /* sum pi a^2 / L^2 recovers phi. */
    sd_assert_close(sd_state_phi(s), 0.9137, 1e-14, 0);
    sd_state_free(s);
}

static void test_state_mixture_rejects_odd_n_and_bad_phi(void **state)
{
    struct sd_state *s = sd_state_alloc(7);
    struct sd_error err;
    (void)state;
    assert_int_equal(
        sd_state_init_mixture(s, 0.9, SD_POTENTIAL_HARMONIC, 0, &err),
        SD_EINVAL);
    assert_non_null(strstr(err.msg, "N = 7 must be even"));
    sd_state_free(s);
    s = sd_state_alloc(8);
    assert_int_equal(
        sd_state_init_mixture(s, 1.0, SD_POTENTIAL_HARMONIC, 0, &err),
        SD_EINVAL);
    assert_non_null(strstr(err.msg, "phi = 1 must lie in (0, 1)"));
    assert_int_equal(
        sd_state_init_mixture(s, 0.0, SD_POTENTIAL_HARMONIC, 0, &err),
        SD_EINVAL);
    sd_state_free(s);
}

static void test_state_validate_names_bad_disk(void **state)
{
    struct sd_state *s =
        sd_test_random_state(16, 0.8, SD_POTENTIAL_HARMONIC, 0, 3);
    struct sd_error err;
    (void)state;
    assert_int_equal(sd_state_validate(s, &err), SD_OK);
    s->a[5] = -1.0;
    assert_int_equal(sd_state_validate(s, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "disk 5: radius -1"));
    s->a[5] = 1.0;
    s->y[9] = s->box.L;
    assert_int_equal(sd_state_validate(s, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "disk 9"));
    sd_state_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_state_mixture_radii_and_phi),
        cmocka_unit_test(test_state_mixture_rejects_odd_n_and_bad_phi),
        cmocka_unit_test(test_state_validate_names_bad_disk),
    };
    return cmocka_run_group_tests_name("state", tests, NULL, NULL);
}
