/* The quasi-static protocols (physics.md §7.3): an AQS crystal against its
 * closed form at finite strain, elastic reversibility, the small-strain
 * slope against G0, the AQRD constraint and force balance at every
 * minimum, and the avalanche detector on planted drops. */
#include "testlib.h"

#include "softdisk/avalanche.h"
#include "softdisk/modulus.h"
#include "softdisk/quasistatic.h"

/*
 * The triangular crystal of test_modulus.c (26 x 30 equal harmonic disks,
 * a_x = 1.9, rows b = L/30 apart), here in a Lees–Edwards box. Every disk
 * is a centre of inversion, so every force is zero at any homogeneous
 * strain and AQS is the affine map; with the bond (a_x, 0) adding nothing
 * to σ (r_y = 0) and the bonds (±a_x/2, b) becoming (±a_x/2 + γ b, b),
 *   σ(γ) = (1/L²) dU/dγ = (N/L²) Σ_± φ'(r_±) r_±,x r_±,y / r_±,
 * r_± = |(±a_x/2 + γ b, b)|, φ' = -(1 - r/d)/d (harmonic, d = 2), as long
 * as no bond breaks or forms: second neighbours sit at 3.29 > d, and at
 * γ = 0.05 the stretched bond is 1.928 < d.
 */
static double crystal_sigma(size_t N, double L, double ax, double b,
                            double gamma)
{
    const double d = 2.0;
    double sum = 0.0;
    int sgn;
    for (sgn = -1; sgn <= 1; sgn += 2) {
        const double rx = sgn * 0.5 * ax + gamma * b, ry = b;
        const double r = sqrt(rx * rx + ry * ry);
        const double dphi = -(1.0 - r / d) / d;
        sum += dphi * rx * ry / r;
    }
    return (double)N / (L * L) * sum;
}

static void test_quasistatic_aqs_crystal_follows_closed_form(void **state)
{
    const size_t nx = 26, ny = 30, N = nx * ny;
    const double ax = 1.9, L = (double)nx * ax, b = L / (double)ny;
    const double dg = 2.5e-3;
    struct sd_state *s = sd_test_crystal(nx, ny, ax, 1);
    struct sd_quasistatic_params par;
    struct sd_quasistatic_point pt;
    struct sd_quasistatic *q;
    struct sd_error err;
    double worst = 0.0;
    int k;
    (void)state;
    sd_quasistatic_defaults(&par);
    q = sd_quasistatic_alloc(s, &par, &err);
    assert_non_null(q);
    for (k = 1; k <= 20; k++) {
        const double want = crystal_sigma(N, L, ax, b, k * dg);
        assert_int_equal(sd_quasistatic_aqs_step(q, s, dg, &pt, &err), SD_OK);
        /* σ grows with γ and is of order 1e-2 here: 1e-12 relative is far
         * above the rounding of the pair sums (1e-16 per bond) and far
         * below any error of the step (a wrong offset shifts the bonds
         * across the boundary by O(dg b)). */
        sd_assert_close(pt.sigma, want, 1e-12, 0.0);
        worst = fmax(worst, fabs(pt.sigma - want) / fabs(want));
        assert_true(pt.fmax < par.ftol);
        assert_true(pt.max_move < 1e-9); /* nothing to relax */
        assert_int_equal(pt.contacts, 3 * N);
        sd_assert_close(s->box.gamma, k * dg, 1e-14, 0.0);
    }
    print_message("crystal AQS: 20 steps to gamma = 0.05, sigma %.12g, worst "
                  "relative error %.2e\n",
                  pt.sigma, worst);
    sd_quasistatic_free(q);
    sd_state_free(s);
}

/* A jammed packing in a Lees–Edwards box at offset 0, relaxed there. */
static struct sd_state *le_packing(size_t N, double phi, uint64_t seed,
                                   int directions)
{
    struct sd_state *s =
        sd_test_packing(N, phi, SD_POTENTIAL_HARMONIC, seed, directions);
    if (!directions)
        s->box.lees_edwards = 1;
    return s;
}

static double max_displacement(const struct sd_state *a,
                               const struct sd_state *b)
{
    double m = 0.0;
    size_t i;
    for (i = 0; i < a->N; i++) {
        double dx = a->x[i] - b->x[i], dy = a->y[i] - b->y[i];
        sd_box_min_image(&a->box, &dx, &dy);
        m = fmax(m, sqrt(dx * dx + dy * dy));
    }
    return m;
}

static void test_quasistatic_aqs_elastic_step_is_reversible(void **state)
{
    struct sd_state *s = le_packing(128, 0.9, 3, 0), *ref;
    struct sd_quasistatic_params par;
    struct sd_quasistatic_point p0, p1, p2;
    struct sd_quasistatic *q;
    struct sd_error err;
    double back;
    (void)state;
    sd_quasistatic_defaults(&par);
    ref = sd_state_alloc(s->N);
    q = sd_quasistatic_alloc(s, &par, &err);
    assert_non_null(q);
    assert_int_equal(sd_quasistatic_relax(q, s, 0, &p0, &err), SD_OK);
    assert_int_equal(sd_state_copy(ref, s, &err), SD_OK);
    assert_int_equal(sd_quasistatic_aqs_step(q, s, 1e-5, &p1, &err), SD_OK);
    assert_true(p1.max_move > 1e-7); /* the step relaxed non-affinely */
    assert_int_equal(sd_quasistatic_aqs_step(q, s, -1e-5, &p2, &err), SD_OK);
    back = max_displacement(s, ref);
    print_message("reversibility: sigma %.9g -> %.9g -> %.9g, non-affine "
                  "move %.3g, back within %.3g r0\n",
                  p0.sigma, p1.sigma, p2.sigma, p1.max_move, back);
    /* The minimum is found to |F| < 1e-12; with the softest mode's
     * stiffness of a packing at this phi (>= 1e-4) the position is known
     * to about 1e-8 r0, and σ to ~1e-12. A plastic event would move
     * disks by O(0.1). */
    assert_true(back < 1e-7);
    sd_assert_close(p2.sigma, p0.sigma, 0.0, 1e-10);
    assert_true(p1.sigma > p0.sigma); /* positive modulus */
    sd_quasistatic_free(q);
    sd_state_free(ref);
    sd_state_free(s);
}

static void test_quasistatic_aqs_small_strain_slope_is_G0(void **state)
{
    struct sd_state *s = le_packing(128, 0.9, 6, 0);
    struct sd_modulus_params mp;
    struct sd_modulus m;
    struct sd_quasistatic_params par;
    struct sd_quasistatic_point p0, p1, p2;
    struct sd_quasistatic *q;
    struct sd_error err;
    const double h = 1e-6;
    double G;
    (void)state;
    sd_modulus_defaults(&mp);
    assert_int_equal(sd_modulus_measure(s, &mp, &m, &err), SD_OK);
    assert_false(m.nonlinear);
    sd_quasistatic_defaults(&par);
    par.ftol = 1e-13; /* the modulus's tolerance */
    q = sd_quasistatic_alloc(s, &par, &err);
    assert_non_null(q);
    assert_int_equal(sd_quasistatic_relax(q, s, 0, &p0, &err), SD_OK);
    assert_int_equal(sd_quasistatic_aqs_step(q, s, h, &p1, &err), SD_OK);
    assert_int_equal(sd_quasistatic_aqs_step(q, s, h, &p2, &err), SD_OK);
    /* One-sided difference over the first step and over two: the two
     * agree when the response is linear, and their Richardson combination
     * is the central difference about gamma = 0 to O(h^2). */
    G = (p1.sigma - p0.sigma) / h;
    print_message("AQS slope %.9g (2 steps %.9g), G0 of softdisk modulus "
                  "%.9g (dgamma %.1e, linearity %.2e, affine %.2e)\n",
                  G, (p2.sigma - p0.sigma) / (2.0 * h), m.G0, m.dgamma,
                  m.linearity, m.affine_linearity);
    /* The error of G0 is its linearity, the disagreement of the +-h and
     * +-h/2 moduli (1.4e-7 here; other seeds at this N reach 7e-3 close
     * to a contact change, and one has G0 < 0, an unstable packing).
     * The AQS slope agrees to 1e-6 relative. */
    assert_true(m.linearity < 1e-5);
    sd_assert_close(G, m.G0, 1e-5, 0.0);
    sd_assert_close((p2.sigma - p0.sigma) / (2.0 * h), m.G0, 1e-5, 0.0);
    sd_quasistatic_free(q);
    sd_state_free(s);
}

static void
test_quasistatic_aqrd_constraint_and_balance_at_every_minimum(void **state)
{
    struct sd_state *s = le_packing(128, 0.9, 2, 1);
    struct sd_quasistatic_params par;
    struct sd_quasistatic_point pt;
    struct sd_quasistatic *q;
    struct sd_error err;
    struct sd_forces *bf;
    double worst_c = 0.0, f_prev = 0.0;
    int k;
    size_t i;
    (void)state;
    assert_false(s->box.lees_edwards);
    sd_quasistatic_defaults(&par);
    q = sd_quasistatic_alloc(s, &par, &err);
    assert_non_null(q);
    for (k = 0; k < 12; k++) {
        double resid = 0.0, fn = 0.0, sx = 0.0, sy = 0.0;
        assert_int_equal(sd_quasistatic_aqrd_step(q, s, 2e-3, &pt, &err),
                         SD_OK);
        /* The constraint Σ n·(r - r_step) = 0: its terms are up to
         * |Δr| ~ 1e-3 r0 each; the sum is rounding of them. */
        assert_true(pt.constraint_scale > 0.0);
        assert_true(fabs(pt.constraint) <= 1e-12 * pt.constraint_scale);
        worst_c = fmax(worst_c, fabs(pt.constraint) / pt.constraint_scale);
        /* F_i + f n_i = 0 to the tolerance, with the forces computed
         * again by brute force (every pair, not the minimiser's list). */
        bf = sd_test_forces_brute(s, 0u);
        for (i = 0; i < s->N; i++) {
            const double rx = bf->fx[i] + pt.f * s->nx[i];
            const double ry = bf->fy[i] + pt.f * s->ny[i];
            resid = fmax(resid, sqrt(rx * rx + ry * ry));
            fn += bf->fx[i] * s->nx[i] + bf->fy[i] * s->ny[i];
            sx += bf->fx[i];
            sy += bf->fy[i];
        }
        assert_true(resid < par.ftol);
        /* Σ F_i = 0 exactly (fixed-point sums), so Σ f n_i = 0 too. */
        assert_true(sx == 0.0 && sy == 0.0);
        sd_assert_close(pt.f, -fn / (double)s->N, 1e-12, 0.0);
        sd_assert_close(pt.sigma_R,
                        sqrt((double)s->N) / (2.0 * s->box.L) * pt.f, 1e-12,
                        0.0);
        sd_force_free(bf);
        if (k == 0)
            assert_true(pt.f > 0.0); /* the contacts push back */
        f_prev = pt.f;
    }
    print_message("AQRD: 12 steps, f = %.9g eps/r0, worst constraint %.2e "
                  "of its terms\n",
                  f_prev, worst_c);
    sd_quasistatic_free(q);
    sd_state_free(s);
}

/* f is the energy's derivative along the constrained path: dU/d(eps) =
 * N f, so over a step in which no contact opens or closes (measured:
 * 5e-4 relative or better on such steps; a contact change gives 2e-2) the
 * energy rises by
 * N deps (f_k + f_{k+1})/2 up to O(deps^3) (the trapezoid rule). Steps of
 * 2e-4 from a jammed packing; this checks f's sign and size together,
 * whatever sign f has. */
static void test_quasistatic_aqrd_f_is_the_energy_derivative(void **state)
{
    struct sd_state *s = le_packing(128, 0.9, 2, 1);
    struct sd_quasistatic_params par;
    struct sd_quasistatic_point p0, p1;
    struct sd_quasistatic *q;
    struct sd_error err;
    const double h = 2e-4;
    double worst = 0.0;
    int k, checked = 0;
    (void)state;
    sd_quasistatic_defaults(&par);
    q = sd_quasistatic_alloc(s, &par, &err);
    assert_non_null(q);
    assert_int_equal(sd_quasistatic_relax(q, s, 1, &p0, &err), SD_OK);
    for (k = 0; k < 10; k++) {
        assert_int_equal(sd_quasistatic_aqrd_step(q, s, h, &p1, &err), SD_OK);
        /* A contact that opens or closes puts a kink in U(eps). */
        if (p1.contacts == p0.contacts) {
            const double du =
                (p1.energy_per_disk - p0.energy_per_disk) * (double)s->N;
            const double trap = (double)s->N * h * 0.5 * (p0.f + p1.f);
            worst = fmax(worst, fabs(du - trap) / fabs(trap));
            sd_assert_close(du, trap, 1e-3, 0.0);
            checked++;
        }
        p0 = p1;
    }
    print_message("AQRD: dU = N deps <f> on %d of 10 steps, worst %.2e "
                  "relative; f = %.6g at the end\n",
                  checked, worst, p1.f);
    assert_true(checked >= 5);
    sd_quasistatic_free(q);
    sd_state_free(s);
}

static void test_quasistatic_refuses_what_does_not_apply(void **state)
{
    struct sd_state *s = le_packing(64, 0.9, 1, 0);
    struct sd_quasistatic_params par;
    struct sd_quasistatic_point pt;
    struct sd_quasistatic *q;
    struct sd_error err;
    (void)state;
    sd_quasistatic_defaults(&par);
    par.ftol = 0.0;
    assert_null(sd_quasistatic_alloc(s, &par, &err));
    assert_int_equal(err.code, SD_EINVAL);
    assert_non_null(strstr(err.msg, "tolerance"));
    sd_quasistatic_defaults(&par);
    q = sd_quasistatic_alloc(s, &par, &err);
    assert_non_null(q);
    assert_int_equal(sd_quasistatic_aqrd_step(q, s, 1e-3, &pt, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "directions"));
    s->box.lees_edwards = 0;
    assert_int_equal(sd_quasistatic_aqs_step(q, s, 1e-3, &pt, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "Lees-Edwards"));
    sd_quasistatic_free(q);
    sd_state_free(s);
}

/* A loading curve rising by 1e-3 a step with drops planted at known
 * steps: one-step drops, a drop spread over three steps (one avalanche),
 * drops just above and just below the threshold, and one at the end. */
static void
test_quasistatic_detector_finds_exactly_the_planted_drops(void **state)
{
    enum { n = 200 };
    double y[n];
    struct sd_drop d[16];
    const double thr = 5e-3;
    size_t k, found;
    (void)state;
    y[0] = 0.0;
    for (k = 1; k < n; k++) {
        double dy = 1e-3;
        if (k == 20)
            dy = -0.05;
        if (k >= 60 && k <= 62)
            dy = -0.02; /* one avalanche over 3 steps */
        if (k == 100)
            dy = -(thr + 1e-4); /* just above */
        if (k == 120)
            dy = -(thr - 1e-4); /* just below: not a drop */
        if (k == 199)
            dy = -0.03; /* the last step */
        y[k] = y[k - 1] + dy;
    }
    found = sd_avalanche_find(y, n, thr, d, 16);
    assert_int_equal(found, 4);
    assert_int_equal(d[0].first, 19);
    assert_int_equal(d[0].last, 19);
    sd_assert_close(d[0].size, 0.05, 1e-12, 0.0);
    assert_int_equal(d[1].first, 59);
    assert_int_equal(d[1].last, 61);
    sd_assert_close(d[1].size, 0.06, 1e-12, 0.0);
    assert_int_equal(d[2].first, 99);
    sd_assert_close(d[2].size, thr + 1e-4, 1e-9, 0.0);
    assert_int_equal(d[3].first, 198);
    assert_int_equal(d[3].last, 198);
    sd_assert_close(d[3].size, 0.03, 1e-12, 0.0);
    sd_assert_close(d[3].before, y[198], 0.0, 0.0);
    /* Counted beyond the room given. */
    assert_int_equal(sd_avalanche_find(y, n, thr, d, 1), 4);
    assert_int_equal(sd_avalanche_find(y, n, thr, NULL, 0), 4);
    assert_int_equal(sd_avalanche_find(y, 1, thr, NULL, 0), 0);
}

/* The maximum-likelihood exponent of sizes drawn from a known power law
 * by inversion, S = s_min u^(-1/(tau-1)): within 3 standard errors. */
static void test_quasistatic_powerlaw_recovers_a_known_exponent(void **state)
{
    enum { n = 4000 };
    static double S[n];
    const double tau = 1.3, smin = 1e-4;
    struct sd_powerlaw pl;
    struct sd_error err;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    size_t i;
    (void)state;
    gsl_rng_set(r, 11);
    for (i = 0; i < n; i++)
        S[i] = smin * pow(gsl_rng_uniform_pos(r), -1.0 / (tau - 1.0));
    gsl_rng_free(r);
    assert_int_equal(sd_avalanche_powerlaw(S, n, smin, &pl, &err), SD_OK);
    print_message("power law: tau %.4f +- %.4f (true %.2f), n %zu\n", pl.tau,
                  pl.tau_err, tau, pl.n);
    assert_int_equal(pl.n, n);
    assert_true(fabs(pl.tau - tau) < 3.0 * pl.tau_err);
    assert_true(pl.tau_err > 0.0 && pl.tau_err < 0.01);
    assert_int_equal(sd_avalanche_powerlaw(S, 1, smin, &pl, &err), SD_EINVAL);
    assert_int_equal(sd_avalanche_powerlaw(S, n, 0.0, &pl, &err), SD_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quasistatic_aqs_crystal_follows_closed_form),
        cmocka_unit_test(test_quasistatic_aqs_elastic_step_is_reversible),
        cmocka_unit_test(test_quasistatic_aqs_small_strain_slope_is_G0),
        cmocka_unit_test(
            test_quasistatic_aqrd_constraint_and_balance_at_every_minimum),
        cmocka_unit_test(test_quasistatic_aqrd_f_is_the_energy_derivative),
        cmocka_unit_test(test_quasistatic_refuses_what_does_not_apply),
        cmocka_unit_test(
            test_quasistatic_detector_finds_exactly_the_planted_drops),
        cmocka_unit_test(test_quasistatic_powerlaw_recovers_a_known_exponent),
    };
    return cmocka_run_group_tests_name("quasistatic", tests, NULL, NULL);
}
