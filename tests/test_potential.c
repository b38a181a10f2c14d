/* Pair potentials (physics.md §2): closed forms on two disks. */
#include "testlib.h"

#include "softdisk/force.h"
#include "softdisk/potential.h"

#include <math.h>
#include <string.h>

/* Two disks of radii a0, a1 separated by (dx, dy) about (10, 10) in a
 * periodic box of side 20; dyadic values keep every position exact. */
static struct sd_forces *two_disks(enum sd_potential pot, double a0, double a1,
                                   double dx, double dy, struct sd_state **out)
{
    struct sd_state *s = sd_state_alloc(2);
    struct sd_error err;
    assert_int_equal(sd_box_init(&s->box, 20.0, 0, &err), SD_OK);
    s->potential = pot;
    s->a[0] = a0;
    s->a[1] = a1;
    s->x[0] = 10.0 + 0.5 * dx;
    s->y[0] = 10.0 + 0.5 * dy;
    s->x[1] = 10.0 - 0.5 * dx;
    s->y[1] = 10.0 - 0.5 * dy;
    *out = s;
    return sd_test_forces_brute(s, SD_FORCE_ALL);
}

static void test_potential_harmonic_two_disks_closed_form(void **state)
{
    /* d = 2, r = 1.75: x = 1/8, |f| = x/d = 1/16, U = x^2/2 = 1/128,
     * P_xx = r_x f_x / L^2 = 1.75/16/400: all exact in binary. */
    struct sd_state *s;
    struct sd_forces *f =
        two_disks(SD_POTENTIAL_HARMONIC, 1.0, 1.0, 1.75, 0.0, &s);
    (void)state;
    sd_assert_bits_equal(f->fx[0], 1.0 / 16.0);
    sd_assert_bits_equal(f->fx[1], -1.0 / 16.0);
    sd_assert_bits_equal(f->fy[0], 0.0);
    sd_assert_bits_equal(f->energy, 1.0 / 128.0);
    sd_assert_close(f->pxx, 1.75 / 16.0 / 400.0, 1e-15, 0);
    sd_assert_bits_equal(f->pyy, 0.0);
    assert_int_equal(f->contacts, 1);
    sd_force_free(f);
    sd_state_free(s);
}

static void test_potential_hertzian_two_disks_closed_form(void **state)
{
    /* d = 2, separation (1.125, 1.5), r = 1.875 (a 3-4-5 triangle):
     * x = 1/16, |f| = x^(3/2)/d = 1/128, U = (2/5) x^(5/2) = 0.4/1024,
     * f = |f| (0.6, 0.8), P_xy = r_x f_y / L^2. */
    struct sd_state *s;
    struct sd_forces *f =
        two_disks(SD_POTENTIAL_HERTZIAN, 1.0, 1.0, 1.125, 1.5, &s);
    (void)state;
    /* Forces carry the fixed-point quantum 2^-53 as an absolute error. */
    sd_assert_close(f->fx[0], 0.6 / 128.0, 1e-15, 0x1p-53);
    sd_assert_close(f->fy[0], 0.8 / 128.0, 1e-15, 0x1p-53);
    sd_assert_close(f->energy, 0.4 / 1024.0, 1e-15, 0);
    sd_assert_close(f->pxy, 1.125 * 0.8 / 128.0 / 400.0, 1e-15, 0);
    sd_assert_close(f->pyx, 1.5 * 0.6 / 128.0 / 400.0, 1e-15, 0);
    sd_force_free(f);
    sd_state_free(s);
}

static void test_potential_no_force_at_contact_distance(void **state)
{
    /* r = d = 2 exactly (disks at x = 11 and 9): x = 0, no contact and
     * no force. */
    struct sd_state *s;
    struct sd_forces *f =
        two_disks(SD_POTENTIAL_HARMONIC, 1.0, 1.0, 2.0, 0.0, &s);
    (void)state;
    assert_int_equal(f->contacts, 0);
    sd_assert_bits_equal(f->fx[0], 0.0);
    sd_assert_bits_equal(f->energy, 0.0);
    sd_force_free(f);
    sd_state_free(s);
}

static void test_potential_hertzian_continuous_as_overlap_vanishes(void **state)
{
    /* U and |f| go to 0 as x -> 0+ like x^(5/2) and x^(3/2): the ratios
     * stay at their constants (2/5 and 1/d) down to x = 1e-12. */
    double x;
    (void)state;
    for (x = 0.5; x > 1e-12; x *= 0.1) {
        double u, f = sd_potential_hertzian(x, 1.0 / 2.4, &u);
        sd_assert_close(f / (x * sqrt(x)), 1.0 / 2.4, 1e-15, 0);
        sd_assert_close(u / (x * x * sqrt(x)), 0.4, 1e-15, 0);
        assert_true(f > 0.0 && u > 0.0);
    }
    {
        double u, f = sd_potential_hertzian(0.0, 0.5, &u);
        sd_assert_bits_equal(f, 0.0);
        sd_assert_bits_equal(u, 0.0);
    }
}

static void test_potential_names_parse_and_reject(void **state)
{
    enum sd_potential p;
    struct sd_error err;
    (void)state;
    assert_int_equal(sd_potential_parse("hertzian", &p, &err), SD_OK);
    assert_int_equal(p, SD_POTENTIAL_HERTZIAN);
    assert_string_equal(sd_potential_name(p), "hertzian");
    assert_int_equal(sd_potential_parse("harmonic", &p, &err), SD_OK);
    assert_string_equal(sd_potential_name(p), "harmonic");
    assert_int_equal(sd_potential_parse("lj", &p, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "'lj'"));
    sd_assert_bits_equal(sd_potential_alpha(SD_POTENTIAL_HERTZIAN), 2.5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_potential_harmonic_two_disks_closed_form),
        cmocka_unit_test(test_potential_hertzian_two_disks_closed_form),
        cmocka_unit_test(test_potential_no_force_at_contact_distance),
        cmocka_unit_test(
            test_potential_hertzian_continuous_as_overlap_vanishes),
        cmocka_unit_test(test_potential_names_parse_and_reject),
    };
    return cmocka_run_group_tests_name("potential", tests, NULL, NULL);
}
