/* Jammed packings (physics.md §7). */
#include "testlib.h"

#include "softdisk/packing.h"

static void check_packing(enum sd_potential pot, double phi, uint64_t seed)
{
    struct sd_packing_params par;
    struct sd_packing_report rep, again;
    struct sd_state *s = NULL, *t = NULL;
    struct sd_error err;
    size_t i;
    sd_packing_defaults(&par);
    par.N = 256;
    par.phi = phi;
    par.potential = pot;
    par.seed = seed;
    assert_int_equal(sd_packing_make(&par, &s, &rep, NULL, &err), SD_OK);
    assert_true(rep.max_force < 1e-13);
    assert_true(rep.p0 > 0.0);
    assert_true(rep.iterations > 100);
    /* Well above jamming the rattler-free network is hyperstatic, z > 4. */
    assert_true(rep.z_no_rattlers > 4.0);
    assert_true(rep.z <= rep.z_no_rattlers);
    sd_assert_bits_equal(s->p0, rep.p0);
    /* An independent measurement of the final state agrees bit for bit. */
    assert_int_equal(sd_packing_measure(s, &again, &err), SD_OK);
    sd_assert_bits_equal(again.p0, rep.p0);
    sd_assert_bits_equal(again.energy_per_disk, rep.energy_per_disk);
    /* Same parameters, same bits. */
    assert_int_equal(sd_packing_make(&par, &t, &again, NULL, &err), SD_OK);
    for (i = 0; i < s->N; i++) {
        sd_assert_bits_equal(s->x[i], t->x[i]);
        sd_assert_bits_equal(s->y[i], t->y[i]);
    }
    assert_int_equal(again.iterations, rep.iterations);
    sd_state_free(s);
    sd_state_free(t);
}

static void test_packing_harmonic_jammed_and_repeatable(void **state)
{
    (void)state;
    check_packing(SD_POTENTIAL_HARMONIC, 0.9137, 61);
}

static void test_packing_hertzian_jammed_and_repeatable(void **state)
{
    (void)state;
    check_packing(SD_POTENTIAL_HERTZIAN, 0.9, 62);
}

static void test_packing_pressure_grows_with_phi(void **state)
{
    struct sd_packing_params par;
    struct sd_packing_report lo, hi;
    struct sd_state *s = NULL;
    struct sd_error err;
    (void)state;
    sd_packing_defaults(&par);
    par.N = 256;
    par.seed = 63;
    par.phi = 0.87;
    assert_int_equal(sd_packing_make(&par, &s, &lo, NULL, &err), SD_OK);
    sd_state_free(s);
    par.phi = 0.93;
    assert_int_equal(sd_packing_make(&par, &s, &hi, NULL, &err), SD_OK);
    sd_state_free(s);
    assert_true(hi.p0 > 2.0 * lo.p0);
    assert_true(hi.z_no_rattlers > lo.z_no_rattlers);
}

static void test_packing_rejects_bad_parameters(void **state)
{
    struct sd_packing_params par;
    struct sd_packing_report rep;
    struct sd_state *s = NULL;
    struct sd_error err;
    (void)state;
    sd_packing_defaults(&par);
    par.N = 255;
    assert_int_equal(sd_packing_make(&par, &s, &rep, NULL, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "N = 255"));
    assert_null(s);
    par.N = 256;
    par.ftol = 0.0;
    assert_int_equal(sd_packing_make(&par, &s, &rep, NULL, &err), SD_EINVAL);
    par.ftol = 1e-13;
    par.phi = 1.2;
    assert_int_equal(sd_packing_make(&par, &s, &rep, NULL, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "phi = 1.2"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_packing_harmonic_jammed_and_repeatable),
        cmocka_unit_test(test_packing_hertzian_jammed_and_repeatable),
        cmocka_unit_test(test_packing_pressure_grows_with_phi),
        cmocka_unit_test(test_packing_rejects_bad_parameters),
    };
    return cmocka_run_group_tests_name("packing", tests, NULL, NULL);
}
