/* Periodic and Lees–Edwards boxes (physics.md §4). */
#include "testlib.h"

#include "softdisk/box.h"

#include <gsl/gsl_rng.h>
#include <math.h>
#include <string.h>

static void test_box_side_from_phi(void **state)
{
    /* L^2 = N pi (1 + 1.4^2) / (2 phi) = 1024 pi 2.96 / 1.8 for phi 0.9. */
    const long double pi = 3.141592653589793238462643383279502884L;
    long double want = sqrtl(1024.0L * pi * 2.96L / 1.8L);
    (void)state;
    sd_assert_close(sd_box_side_mixture(1024, 0.9), (double)want, 1e-15, 0);
}

static void test_box_le_min_image_by_hand(void **state)
{
    struct sd_box box;
    double dx, dy;
    (void)state;
    assert_int_equal(sd_box_init(&box, 10.0, 1, NULL), SD_OK);
    assert_int_equal(sd_box_set_shear(&box, 0.3, 3.0, NULL), SD_OK);
    /* i at (1, 9.5), j at (2, 0.5): dy = 9 > 5, so dy = -1 and
     * dx = -1 - 3 = -4 (the image of j above is at x = 2 + 3 = 5). */
    dx = 1.0 - 2.0;
    dy = 9.5 - 0.5;
    sd_box_min_image(&box, &dx, &dy);
    sd_assert_bits_equal(dx, -4.0);
    sd_assert_bits_equal(dy, -1.0);
    /* The reverse pair: dy = -9 < -5: dy = 1, dx = 1 + 3 = 4. */
    dx = 1.0;
    dy = -9.0;
    sd_box_min_image(&box, &dx, &dy);
    sd_assert_bits_equal(dx, 4.0);
    sd_assert_bits_equal(dy, 1.0);
    /* An x separation beyond L/2 after the shift: 4.5 + 3 -> 7.5 - 10. */
    dx = -4.5;
    dy = -9.0;
    sd_box_min_image(&box, &dx, &dy);
    sd_assert_bits_equal(dx, -1.5);
}

static void test_box_min_image_antisymmetric_bits(void **state)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    struct sd_box box;
    int k;
    (void)state;
    gsl_rng_set(r, 8803);
    assert_int_equal(sd_box_init(&box, 37.137, 1, NULL), SD_OK);
    for (k = 0; k < 200000; k++) {
        double xi = box.L * gsl_rng_uniform(r), yi = box.L * gsl_rng_uniform(r);
        double xj = box.L * gsl_rng_uniform(r), yj = box.L * gsl_rng_uniform(r);
        double dx1 = xi - xj, dy1 = yi - yj, dx2 = xj - xi, dy2 = yj - yi;
        if (k % 1000 == 0)
            box.offset = box.L * gsl_rng_uniform(r);
        sd_box_min_image(&box, &dx1, &dy1);
        sd_box_min_image(&box, &dx2, &dy2);
        sd_assert_bits_equal(dx1, -dx2);
        sd_assert_bits_equal(dy1, -dy2);
        assert_true(fabs(dx1) <= 0.5 * box.L && fabs(dy1) <= 0.5 * box.L);
    }
    gsl_rng_free(r);
}

static void test_box_wrap_through_y_shifts_by_offset(void **state)
{
    struct sd_box box;
    double x, y;
    (void)state;
    assert_int_equal(sd_box_init(&box, 20.0, 1, NULL), SD_OK);
    assert_int_equal(sd_box_set_shear(&box, 0.0, 7.25, NULL), SD_OK);
    /* Leaving through y = L: y -> y - L, x -> x - Delta. */
    x = 3.0;
    y = 20.5;
    sd_box_wrap(&box, &x, &y);
    sd_assert_bits_equal(y, 0.5);
    sd_assert_bits_equal(x, 3.0 - 7.25 + 20.0);
    /* Leaving through y = 0: y -> y + L, x -> x + Delta. */
    x = 15.0;
    y = -0.25;
    sd_box_wrap(&box, &x, &y);
    sd_assert_bits_equal(y, 19.75);
    sd_assert_bits_equal(x, 15.0 + 7.25 - 20.0);
    /* -tiny + L rounds to L: must come back as 0, inside [0, L). */
    x = -1e-300;
    y = 1.0;
    sd_box_wrap(&box, &x, &y);
    assert_true(x >= 0.0 && x < box.L);
}

static void test_box_wrap_keeps_min_image_separation(void **state)
{
    /* A disk moved out through y = L and wrapped has the same minimum-image
     * separation from a neighbour as before wrapping (to rounding). */
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    struct sd_box box;
    int k;
    (void)state;
    gsl_rng_set(r, 5150);
    assert_int_equal(sd_box_init(&box, 29.31, 1, NULL), SD_OK);
    for (k = 0; k < 10000; k++) {
        double xi = box.L * gsl_rng_uniform(r);
        double yi = box.L + 2.0 * gsl_rng_uniform(r) - 1.0;
        double xj = box.L * gsl_rng_uniform(r);
        double yj = box.L * (0.9 + 0.1 * gsl_rng_uniform(r));
        double dx0, dy0, dx1, dy1, xw = xi, yw = yi;
        box.offset = box.L * gsl_rng_uniform(r);
        /* Unwrapped i sits just above or below y = L; j near the top.
         * Separation in the unwrapped frame needs no image in y. */
        dx0 = xi - xj;
        dy0 = yi - yj;
        sd_box_min_image(&box, &dx0, &dy0);
        sd_box_wrap(&box, &xw, &yw);
        dx1 = xw - xj;
        dy1 = yw - yj;
        sd_box_min_image(&box, &dx1, &dy1);
        sd_assert_close(dx1, dx0, 0, 1e-12);
        sd_assert_close(dy1, dy0, 0, 1e-12);
    }
    gsl_rng_free(r);
}

static void test_box_offset_stays_reduced_over_long_shear(void **state)
{
    struct sd_box box;
    long k;
    long double exact = 0.0L;
    const double dg = 3.7e-4 * 0.85;
    (void)state;
    assert_int_equal(sd_box_init(&box, 72.7335, 1, NULL), SD_OK);
    for (k = 0; k < 2000000; k++) {
        sd_box_shear(&box, k < 1500000 ? dg : -dg);
        assert_true(box.offset >= 0.0 && box.offset < box.L);
        exact += (long double)(k < 1500000 ? dg : -dg) * (long double)box.L;
    }
    /* The incremental offset tracks gamma L mod L to rounding. */
    {
        long double want = fmodl(exact, (long double)box.L);
        if (want < 0)
            want += (long double)box.L;
        sd_assert_close(box.offset, (double)want, 0, 1e-7);
        sd_assert_close(box.gamma, 1000000 * dg, 1e-9, 0);
    }
}

static void test_box_set_shear_rejects_bad_values(void **state)
{
    struct sd_box box;
    struct sd_error err;
    (void)state;
    assert_int_equal(sd_box_init(&box, -1.0, 0, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "L = -1"));
    assert_int_equal(sd_box_init(&box, 10.0, 0, NULL), SD_OK);
    assert_int_equal(sd_box_set_shear(&box, 0.0, 1.0, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "periodic"));
    box.lees_edwards = 1;
    assert_int_equal(sd_box_set_shear(&box, 0.0, 10.0, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "outside [0, L)"));
    assert_int_equal(sd_box_set_shear(&box, (double)NAN, 1.0, &err), SD_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_side_from_phi),
        cmocka_unit_test(test_box_le_min_image_by_hand),
        cmocka_unit_test(test_box_min_image_antisymmetric_bits),
        cmocka_unit_test(test_box_wrap_through_y_shifts_by_offset),
        cmocka_unit_test(test_box_wrap_keeps_min_image_separation),
        cmocka_unit_test(test_box_offset_stays_reduced_over_long_shear),
        cmocka_unit_test(test_box_set_shear_rejects_bad_values),
    };
    return cmocka_run_group_tests_name("box", tests, NULL, NULL);
}
