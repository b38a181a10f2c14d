/* Jammed packings (physics.md §7). */
#include "testlib.h"

#include "softdisk/packing.h"

/* The report recomputed by brute force, independently of the cell list,
 * the fixed-point sums and the queue of sd_observe_contacts: every pair
 * (i < j) once, in long double, with the minimum image written out for the
 * periodic square box (no Lees-Edwards offset: packings are made without
 * one), and rattlers removed in repeated sweeps by hand. */
struct brute {
    long double energy_per_disk, pxx, pyy, pxy, max_force;
    size_t contacts, rattlers, contacts_left;
    size_t cascaded; /* rattlers that had 3 or more contacts at first */
    double z, z_no_rattlers;
};

static double image(double d, double L)
{
    /* Positions lie in [0, L), so |d| < L and one shift is enough. */
    if (d > 0.5 * L)
        return d - L;
    if (d < -0.5 * L)
        return d + L;
    return d;
}

static void brute_measure(const struct sd_state *s, struct brute *b)
{
    const size_t N = s->N;
    const double L = s->box.L;
    const long double alpha =
        s->potential == SD_POTENTIAL_HARMONIC ? 2.0L : 2.5L;
    long double *fx = calloc(N, sizeof *fx), *fy = calloc(N, sizeof *fy);
    unsigned char *touch = calloc(N * N, 1), *gone = calloc(N, 1);
    long double u = 0.0L;
    size_t i, j, removed_now;
    assert_non_null(fx);
    assert_non_null(fy);
    assert_non_null(touch);
    assert_non_null(gone);
    memset(b, 0, sizeof *b);
    assert_int_equal(s->box.offset, 0.0);
    for (i = 0; i < N; i++)
        for (j = i + 1; j < N; j++) {
            const long double dx = (long double)image(s->x[i] - s->x[j], L);
            const long double dy = (long double)image(s->y[i] - s->y[j], L);
            const long double d = (long double)s->a[i] + (long double)s->a[j];
            const long double r = sqrtl(dx * dx + dy * dy);
            long double x, fmag;
            if (!(r < d))
                continue;
            assert_true(r > 0.0L);
            /* U = x^alpha / alpha, |f| = x^(alpha-1) / d (physics.md §2). */
            x = 1.0L - r / d;
            u += powl(x, alpha) / alpha;
            fmag = powl(x, alpha - 1.0L) / d;
            fx[i] += fmag * dx / r;
            fy[i] += fmag * dy / r;
            fx[j] -= fmag * dx / r;
            fy[j] -= fmag * dy / r;
            /* Contact virial P_ab = sum r_ij,a f_ij,b / L^2 (physics.md §5). */
            b->pxx += dx * fmag * dx / r;
            b->pyy += dy * fmag * dy / r;
            b->pxy += dx * fmag * dy / r;
            touch[i * N + j] = touch[j * N + i] = 1;
            b->contacts++;
        }
    b->pxx /= (long double)L * (long double)L;
    b->pyy /= (long double)L * (long double)L;
    b->pxy /= (long double)L * (long double)L;
    b->energy_per_disk = u / (long double)N;
    for (i = 0; i < N; i++) {
        const long double f = sqrtl(fx[i] * fx[i] + fy[i] * fy[i]);
        if (f > b->max_force)
            b->max_force = f;
    }
    for (i = 0; i < N; i++) {
        size_t deg = 0;
        for (j = 0; j < N; j++)
            deg += touch[i * N + j];
        b->cascaded += deg < 3;
    }
    /* Rattlers (physics.md §5): sweep until a sweep removes nobody, each time
     * dropping every disk with fewer than 3 contacts among those left. */
    do {
        removed_now = 0;
        for (i = 0; i < N; i++) {
            size_t deg = 0;
            if (gone[i])
                continue;
            for (j = 0; j < N; j++)
                deg += !gone[j] && touch[i * N + j];
            if (deg < 3) {
                gone[i] = 1;
                removed_now++;
            }
        }
        b->rattlers += removed_now;
    } while (removed_now > 0);
    b->cascaded = b->rattlers - b->cascaded;
    for (i = 0; i < N; i++)
        for (j = i + 1; j < N; j++)
            b->contacts_left += !gone[i] && !gone[j] && touch[i * N + j];
    b->z = 2.0 * (double)b->contacts / (double)N;
    b->z_no_rattlers = b->rattlers < N ? 2.0 * (double)b->contacts_left /
                                             (double)(N - b->rattlers)
                                       : 0.0;
    free(fx);
    free(fy);
    free(touch);
    free(gone);
}

/* The report against the brute-force values. Contacts and rattlers are
 * counts and must agree exactly. The fixed-point sums round each pair term
 * to 2^-53 (forces) or 2^-62 (energy, virial), so the sums carry a relative
 * error near 1e-15 and the maximum force an absolute one below 1e-15
 * eps/r0 (a handful of contacts per disk). */
static size_t assert_report_is_brute(const struct sd_state *s,
                                     const struct sd_packing_report *rep)
{
    struct brute b;
    brute_measure(s, &b);
    print_message("packing: N = %zu, %zu contacts, %zu rattlers (%zu of "
                  "them with 3 or more contacts at first), z = %.6f, "
                  "z_no_rattlers = %.6f, max |F| = %.3e eps/r0\n",
                  s->N, b.contacts, b.rattlers, b.cascaded, b.z,
                  b.z_no_rattlers, (double)b.max_force);
    assert_int_equal(rep->contacts, b.contacts);
    assert_int_equal(rep->rattlers, b.rattlers);
    sd_assert_close(rep->z, b.z, 1e-15, 0.0);
    sd_assert_close(rep->z_no_rattlers, b.z_no_rattlers, 1e-15, 0.0);
    sd_assert_close(rep->energy_per_disk, (double)b.energy_per_disk, 1e-12,
                    0.0);
    sd_assert_close(rep->p0, (double)(0.5L * (b.pxx + b.pyy)), 1e-12, 0.0);
    sd_assert_close(rep->sigma, (double)-b.pxy, 1e-10, 1e-15);
    sd_assert_close(rep->max_force, (double)b.max_force, 1e-12, 1e-15);
    return b.cascaded;
}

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
    /* Every number of the report against the brute-force recomputation. */
    assert_report_is_brute(s, &rep);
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

/* sd_packing_measure on states far from mechanical equilibrium, where the
 * forces are large and the contact network is sparse: random positions at
 * phi = 0.9137 (many overlaps) and at phi = 0.6173 (many rattlers), with
 * both potentials. In every case some rattlers had 3 or more contacts
 * before their neighbours were removed, so the removal has to iterate. */
static void test_packing_measure_matches_brute_force(void **state)
{
    static const struct {
        double phi;
        enum sd_potential pot;
        uint64_t seed;
    } cases[] = {
        {0.9137, SD_POTENTIAL_HARMONIC, 71},
        {0.9137, SD_POTENTIAL_HERTZIAN, 72},
        {0.6173, SD_POTENTIAL_HARMONIC, 73},
        {0.6173, SD_POTENTIAL_HERTZIAN, 74},
    };
    size_t k;
    (void)state;
    for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        struct sd_state *s = sd_test_random_state(
            256, cases[k].phi, cases[k].pot, 0, cases[k].seed);
        struct sd_packing_report rep;
        struct sd_error err;
        assert_int_equal(sd_packing_measure(s, &rep, &err), SD_OK);
        assert_true(assert_report_is_brute(s, &rep) > 0);
        /* The cases are chosen so the comparison has something to check:
         * contacts, rattlers, and disks that are not rattlers. */
        assert_true(rep.contacts > 0);
        assert_true(rep.rattlers > 0);
        assert_true(rep.rattlers < s->N);
        sd_state_free(s);
    }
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
        cmocka_unit_test(test_packing_measure_matches_brute_force),
        cmocka_unit_test(test_packing_pressure_grows_with_phi),
        cmocka_unit_test(test_packing_rejects_bad_parameters),
    };
    return cmocka_run_group_tests_name("packing", tests, NULL, NULL);
}
