/* FIRE 2.0 minimisation (physics.md §7). */
#include "testlib.h"

#include "softdisk/fire.h"

static void minimize(enum sd_potential pot, double phi, size_t N, uint64_t seed)
{
    struct sd_state *s = sd_test_random_state(N, phi, pot, 0, seed);
    struct sd_fire_params par;
    struct sd_fire *fire;
    struct sd_error err;
    double u0, u1;
    sd_fire_defaults(&par);
    fire = sd_fire_alloc(s, &par, &err);
    assert_non_null(fire);
    u0 = 0.0;
    {
        struct sd_forces *f = sd_test_forces_brute(s, SD_FORCE_ENERGY);
        u0 = f->energy;
        sd_force_free(f);
    }
    assert_int_equal(sd_fire_minimize(fire, s, 1e-13, 1000000, NULL, &err),
                     SD_OK);
    /* The forces FIRE saw are those of an independent brute-force pass. */
    {
        struct sd_forces *f = sd_test_forces_brute(s, SD_FORCE_ENERGY);
        assert_true(sd_force_max(f) < 1e-13);
        u1 = f->energy;
        sd_assert_bits_equal(f->fx[N / 2], fire->forces->fx[N / 2]);
        sd_force_free(f);
    }
    print_message("energy %.6g -> %.6g\n", u0, u1);
    assert_true(u1 < 0.2 * u0);
    assert_true(u1 > 0.0);
    assert_int_equal(sd_fire_test(fire, 1e-13), SD_OK);
    assert_int_equal(sd_fire_test(fire, 1e-300), SD_CONTINUE);
    sd_fire_free(fire);
    sd_state_free(s);
}

static void test_fire_reaches_tolerance_harmonic(void **state)
{
    (void)state;
    minimize(SD_POTENTIAL_HARMONIC, 0.9137, 128, 51);
}

static void test_fire_reaches_tolerance_hertzian(void **state)
{
    (void)state;
    minimize(SD_POTENTIAL_HERTZIAN, 0.8803, 128, 52);
}

static void test_fire_reaches_tolerance_from_huge_overlaps(void **state)
{
    /* A random start at phi = 0.95: overlaps up to full coincidence. */
    (void)state;
    minimize(SD_POTENTIAL_HARMONIC, 0.95, 256, 53);
}

static void test_fire_iteration_limit_is_reported(void **state)
{
    struct sd_state *s =
        sd_test_random_state(64, 0.9, SD_POTENTIAL_HARMONIC, 0, 54);
    struct sd_fire_params par;
    struct sd_fire *fire;
    struct sd_error err;
    (void)state;
    sd_fire_defaults(&par);
    fire = sd_fire_alloc(s, &par, &err);
    assert_int_equal(sd_fire_minimize(fire, s, 1e-13, 5, NULL, &err),
                     SD_EMAXITER);
    assert_non_null(strstr(err.msg, "in 5 iterations"));
    assert_int_equal(fire->iter, 5);
    sd_fire_free(fire);
    sd_state_free(s);
}

static void test_fire_box_too_small_for_skin(void **state)
{
    struct sd_state *s =
        sd_test_random_state(8, 0.9, SD_POTENTIAL_HARMONIC, 0, 55);
    struct sd_fire_params par;
    struct sd_error err;
    (void)state;
    sd_fire_defaults(&par);
    par.skin = 3.0;
    assert_null(sd_fire_alloc(s, &par, &err));
    assert_int_equal(err.code, SD_EBOX);
    sd_state_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fire_reaches_tolerance_harmonic),
        cmocka_unit_test(test_fire_reaches_tolerance_hertzian),
        cmocka_unit_test(test_fire_reaches_tolerance_from_huge_overlaps),
        cmocka_unit_test(test_fire_iteration_limit_is_reported),
        cmocka_unit_test(test_fire_box_too_small_for_skin),
    };
    return cmocka_run_group_tests_name("fire", tests, NULL, NULL);
}
