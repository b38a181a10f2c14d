/* Phase-separation measures: A_eff against a closed form, bimodality. */
#include "testlib.h"

#include "softdisk/mips.h"

#include <gsl/gsl_randist.h>

/* A square lattice (spacing s = 1.9) of unit disks, each touching its 4
 * neighbours, with a band of g rows of small disks (radius 0.2, no
 * contacts): the gas. Every row has the same x positions, so the power
 * cells are rectangles; between a unit-disk row and a gas row the boundary
 * sits s/2 + (1 - 0.2^2)/(2 s) from the unit-disk row. The gas area is
 * exactly L (g s - 2 delta), delta = (1 - 0.04)/(2 s). */
static struct sd_state *band(size_t M, size_t g)
{
    struct sd_state *s = sd_state_alloc(M * M);
    const double sp = 1.9;
    size_t i, j;
    assert_int_equal(sd_box_init(&s->box, (double)M * sp, 0, NULL), SD_OK);
    for (j = 0; j < M; j++)
        for (i = 0; i < M; i++) {
            size_t k = j * M + i;
            s->x[k] = ((double)i + 0.5) * sp;
            s->y[k] = ((double)j + 0.37) * sp;
            s->a[k] = (j >= 8 && j < 8 + g) ? 0.2 : 1.0;
        }
    return s;
}

static void test_mips_liquid_area_of_a_band_matches_closed_form(void **state)
{
    const size_t M = 20, g = 4;
    const double sp = 1.9, L = 20 * 1.9;
    const double delta = (1.0 - 0.04) / (2.0 * sp);
    const double exact = L * L - L * ((double)g * sp - 2.0 * delta);
    const double errs[] = {0.015, 0.005};
    struct sd_state *s = band(M, g);
    size_t k;
    (void)state;
    for (k = 0; k < 2; k++) {
        struct sd_mips_area a;
        struct sd_error err;
        assert_int_equal(sd_mips_area(s, errs[k], &a, &err), SD_OK);
        print_message("rel error %.3g: A_eff %.6g (exact %.6g), bound %.3g, "
                      "h %.4g, %zu gas disks\n",
                      errs[k], a.a_eff, exact, a.bound, a.h, a.gas_disks);
        assert_int_equal(a.gas_disks, M * g);
        assert_true(a.bound <= errs[k] * a.a_eff);
        sd_assert_close(a.a_eff, exact, errs[k], 0);
        /* The bound is honest: the true error is within it. */
        assert_true(fabs(a.a_eff - exact) <= a.bound);
    }
    sd_state_free(s);
}

static void test_mips_no_gas_gives_the_whole_box(void **state)
{
    struct sd_state *s = band(12, 0);
    struct sd_mips_area a;
    struct sd_error err;
    (void)state;
    assert_int_equal(sd_mips_area(s, 0.015, &a, &err), SD_OK);
    sd_assert_bits_equal(a.fraction, 1.0);
    assert_int_equal(a.gas_disks, 0);
    assert_int_equal(sd_mips_area(s, 0.0, &a, &err), SD_EINVAL);
    sd_state_free(s);
}

static void test_mips_bimodality_and_mode_weights(void **state)
{
    /* Normal: BC near 1/3; an even mixture of two well separated
     * log-normal modes (speeds 1e-3 and 3e-2): BC above 5/9, Otsu's
     * threshold between the modes, the fast weight near the mixture's. */
    const size_t n = 20000;
    double *x = malloc(n * sizeof *x), t, w = 0.0;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    size_t i;
    (void)state;
    gsl_rng_set(r, sd_test_seed(555));
    for (i = 0; i < n; i++)
        x[i] = 1.0 + gsl_ran_gaussian(r, 0.1);
    sd_assert_close(sd_mips_bimodality(x, n), 1.0 / 3.0, 0.05, 0);
    for (i = 0; i < n; i++)
        x[i] = (i % 10 < 4 ? 3e-2 : 1e-3) * exp(gsl_ran_gaussian(r, 0.2));
    assert_true(sd_mips_bimodality(x, n) > 5.0 / 9.0);
    t = sd_mips_threshold(x, n);
    assert_true(t > 2e-3 && t < 1.5e-2);
    for (i = 0; i < n; i++)
        w += x[i] > t;
    sd_assert_close(w / (double)n, 0.4, 0, 0.01);
    free(x);
    gsl_rng_free(r);
}

static void test_mips_fstar_interpolates_the_half_weight(void **state)
{
    const double f[] = {0.01, 0.02, 0.03, 0.04};
    const double w[] = {0.0, 0.1, 0.7, 1.0};
    const double never[] = {0.0, 0.1, 0.2, 0.3};
    (void)state;
    /* Between 0.02 (0.1) and 0.03 (0.7): 0.02 + 0.4/0.6 * 0.01. */
    sd_assert_close(sd_mips_fstar(f, w, 4), 0.02 + 0.01 * 0.4 / 0.6, 1e-14,
                    0);
    assert_true(isnan(sd_mips_fstar(f, never, 4)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mips_liquid_area_of_a_band_matches_closed_form),
        cmocka_unit_test(test_mips_no_gas_gives_the_whole_box),
        cmocka_unit_test(test_mips_bimodality_and_mode_weights),
        cmocka_unit_test(test_mips_fstar_interpolates_the_half_weight),
    };
    return cmocka_run_group_tests_name("mips", tests, NULL, NULL);
}
