/* Golden files (golden/, docs/golden.md):
 * (a) oracle values computed by golden/force/oracle.py, independently of
 *     this code, in exact rational arithmetic with 60-digit square roots;
 *     compared to 1e-14 relative to the scale of each group of values;
 * (b) a regression golden: the FIRE packing of fixed seeds, compared byte
 *     for byte (it was produced by this code: it pins behaviour, it does not
 *     prove correctness). */
#include "testlib.h"

#include "softdisk/integrate.h"
#include "softdisk/io.h"
#include "softdisk/observe.h"
#include "softdisk/packing.h"
#include "softdisk/rng.h"

#define MAXN 64

struct oracle {
    double energy, pxx, pyy, pxy, pressure, shear_stress;
    size_t contacts, n;
    double fx[MAXN], fy[MAXN];
};

static void read_oracle(const char *path, struct oracle *o)
{
    FILE *fp = fopen(path, "r");
    char line[512];
    assert_non_null(fp);
    /* A key missing from the file leaves NaN, which no comparison passes. */
    o->energy = o->pxx = o->pyy = o->pxy = (double)NAN;
    o->pressure = o->shear_stress = (double)NAN;
    o->contacts = (size_t)-1;
    o->n = 0;
    while (fgets(line, sizeof line, fp) != NULL) {
        char key[32];
        double a, b;
        unsigned long k;
        if (line[0] == '#')
            continue;
        if (sscanf(line, "force %lu %lf %lf", &k, &a, &b) == 3) {
            assert_int_equal(k, o->n);
            assert_true(o->n < MAXN);
            o->fx[o->n] = a;
            o->fy[o->n] = b;
            o->n++;
        } else if (sscanf(line, "contacts %lu", &k) == 1) {
            o->contacts = k;
        } else {
            assert_int_equal(sscanf(line, "%31s %lf", key, &a), 2);
            if (strcmp(key, "energy") == 0)
                o->energy = a;
            else if (strcmp(key, "pxx") == 0)
                o->pxx = a;
            else if (strcmp(key, "pyy") == 0)
                o->pyy = a;
            else if (strcmp(key, "pxy") == 0)
                o->pxy = a;
            else if (strcmp(key, "pressure") == 0)
                o->pressure = a;
            else if (strcmp(key, "shear_stress") == 0)
                o->shear_stress = a;
            else
                fail_msg("unknown key %s in %s", key, path);
        }
    }
    fclose(fp);
}

static double maxabs(double a, double b)
{
    return fabs(a) > fabs(b) ? fabs(a) : fabs(b);
}

static void check_oracle_case(const char *name)
{
    char xyz[256], txt[256];
    struct oracle o = {0};
    struct sd_state *s = NULL;
    struct sd_error err;
    struct sd_pairs p;
    struct sd_forces *f;
    double fscale = 0.0, pscale;
    const double rtol = 1e-14;
    size_t i;
    snprintf(xyz, sizeof xyz, "golden/force/%s.xyz", name);
    snprintf(txt, sizeof txt, "golden/force/%s.txt", name);
    read_oracle(txt, &o);
    assert_int_equal(sd_io_read_xyz(xyz, -1, &s, &err), SD_OK);
    assert_int_equal(s->N, o.n);
    sd_cells_pairs_init(&p);
    assert_int_equal(sd_cells_pairs_cell(s, 0.0, &p, &err), SD_OK);
    f = sd_force_alloc(s, &err);
    assert_int_equal(sd_force_compute(s, &p, SD_FORCE_ALL, f, &err), SD_OK);
    assert_int_equal(f->contacts, o.contacts);
    sd_assert_close(f->energy, o.energy, rtol, 0);
    /* The pressure tensor and its two derived values share one scale. */
    pscale = maxabs(maxabs(o.pxx, o.pyy), o.pxy);
    sd_assert_close(f->pxx, o.pxx, 0, rtol * pscale);
    sd_assert_close(f->pyy, o.pyy, 0, rtol * pscale);
    sd_assert_close(f->pxy, o.pxy, 0, rtol * pscale);
    sd_assert_close(sd_observe_pressure(f), o.pressure, 0, rtol * pscale);
    sd_assert_close(sd_observe_shear_stress(f), o.shear_stress, 0,
                    rtol * pscale);
    for (i = 0; i < o.n; i++)
        fscale = maxabs(fscale, maxabs(o.fx[i], o.fy[i]));
    for (i = 0; i < o.n; i++) {
        sd_assert_close(f->fx[i], o.fx[i], 0, rtol * fscale);
        sd_assert_close(f->fy[i], o.fy[i], 0, rtol * fscale);
    }
    sd_force_free(f);
    sd_cells_pairs_free(&p);
    sd_state_free(s);
}

static void test_golden_oracle_harmonic_periodic(void **state)
{
    (void)state;
    check_oracle_case("harmonic_periodic");
}

static void test_golden_oracle_hertzian_lees_edwards(void **state)
{
    (void)state;
    check_oracle_case("hertzian_le");
}

static void test_golden_oracle_harmonic_corner_lees_edwards(void **state)
{
    (void)state;
    check_oracle_case("harmonic_corner_le");
}

static void test_golden_oracle_hertzian_corner(void **state)
{
    (void)state;
    check_oracle_case("hertzian_corner");
}

static void test_golden_oracle_harmonic_any_radii(void **state)
{
    (void)state;
    check_oracle_case("harmonic_anyradii");
}

/* Regression golden: the packing of a fixed seed, byte for byte. The
 * parameters must match golden/make-golden.sh. */
static void check_packing_golden(enum sd_potential pot, const char *name)
{
    struct sd_packing_params par;
    struct sd_packing_report rep;
    struct sd_state *s = NULL;
    struct sd_error err;
    const char *dir = sd_test_tmpdir();
    char path[512], gold[256];
    char *a, *b;
    size_t na, nb;
    sd_packing_defaults(&par);
    par.N = 256;
    par.phi = 0.9137;
    par.potential = pot;
    par.seed = 20261212;
    assert_int_equal(sd_packing_make(&par, &s, &rep, NULL, &err), SD_OK);
    snprintf(path, sizeof path, "%s/p.xyz", dir);
    assert_int_equal(sd_io_write_xyz(path, s, &err), SD_OK);
    snprintf(gold, sizeof gold, "golden/packing/%s.xyz", name);
    a = sd_test_slurp(path, &na);
    b = sd_test_slurp(gold, &nb);
    assert_non_null(a);
    assert_non_null(b);
    if (na != nb || memcmp(a, b, na) != 0)
        fail_msg("%s differs from a fresh packing (make golden shows the "
                 "difference)",
                 gold);
    free(a);
    free(b);
    sd_state_free(s);
    sd_test_rmdir(dir);
}

static void test_golden_regression_packing_harmonic(void **state)
{
    (void)state;
    check_packing_golden(SD_POTENTIAL_HARMONIC,
                         "n256_phi0.9137_harmonic_seed20261212");
}

static void test_golden_regression_packing_hertzian(void **state)
{
    (void)state;
    check_packing_golden(SD_POTENTIAL_HERTZIAN,
                         "n256_phi0.9137_hertzian_seed20261212");
}

/* 200 Heun steps of SS or SRF-CPV with the parameters of
 * tools/golden_ss.c; every bit of every position (and of f or the strain
 * and offset) against the hex floats of the golden file. */
static void check_dynamics_golden(int srf, const char *path)
{
    struct sd_packing_params par;
    struct sd_packing_report rep;
    struct sd_state *s = NULL;
    struct sd_error err;
    struct sd_integrate *in;
    struct sd_drive d = {.scene = &sd_scene_ss, .gdot = 3.7e-3};
    FILE *fp;
    char line[256];
    size_t n = 0;
    unsigned char seen[64] = {0};
    int k;
    sd_packing_defaults(&par);
    par.N = 64;
    par.phi = 0.9137;
    par.seed = 20261212;
    assert_int_equal(sd_packing_make(&par, &s, &rep, NULL, &err), SD_OK);
    if (srf) {
        gsl_rng *r = sd_rng_alloc(20261212, SD_RNG_DIRECTIONS, &err);
        s->nx = malloc(64 * sizeof *s->nx);
        s->ny = malloc(64 * sizeof *s->ny);
        assert_int_equal(sd_rng_directions(r, 64, s->nx, s->ny, &err), SD_OK);
        gsl_rng_free(r);
        d.scene = &sd_scene_cpv;
        d.vpar = 1.3e-3;
        d.nx = s->nx;
        d.ny = s->ny;
    } else {
        s->box.lees_edwards = 1;
    }
    in = sd_integrate_alloc(s, SD_INTEGRATOR_HEUN, 0.1, 0.4, &err);
    for (k = 0; k < 200; k++) {
        assert_int_equal(sd_integrate_forces(in, s, &d, 0, &err), SD_OK);
        assert_int_equal(sd_integrate_advance(in, s, &d, &err), SD_OK);
    }
    fp = fopen(path, "r");
    assert_non_null(fp);
    while (fgets(line, sizeof line, fp) != NULL) {
        char a[64], b[64];
        unsigned long i;
        if (line[0] == '#')
            continue;
        if (sscanf(line, "gamma %63s", a) == 1)
            sd_assert_bits_equal(s->box.gamma, strtod(a, NULL));
        else if (sscanf(line, "offset %63s", a) == 1)
            sd_assert_bits_equal(s->box.offset, strtod(a, NULL));
        else if (sscanf(line, "f %63s", a) == 1)
            sd_assert_bits_equal(in->fself1, strtod(a, NULL));
        else {
            assert_int_equal(sscanf(line, "disk %lu %63s %63s", &i, a, b), 3);
            assert_true(i < s->N);
            /* Each disk once, so 64 lines are all 64 disks. */
            assert_false(seen[i]);
            seen[i] = 1;
            sd_assert_bits_equal(s->x[i], strtod(a, NULL));
            sd_assert_bits_equal(s->y[i], strtod(b, NULL));
            n++;
        }
    }
    fclose(fp);
    assert_int_equal(n, 64);
    sd_integrate_free(in);
    sd_state_free(s);
}

static void test_golden_regression_ss_heun_200_steps(void **state)
{
    (void)state;
    check_dynamics_golden(0, "golden/integrate/ss_heun_n64_200.txt");
}

static void test_golden_regression_cpv_heun_200_steps(void **state)
{
    (void)state;
    check_dynamics_golden(1, "golden/integrate/cpv_heun_n64_200.txt");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden_oracle_harmonic_periodic),
        cmocka_unit_test(test_golden_oracle_hertzian_lees_edwards),
        cmocka_unit_test(test_golden_oracle_harmonic_corner_lees_edwards),
        cmocka_unit_test(test_golden_oracle_hertzian_corner),
        cmocka_unit_test(test_golden_oracle_harmonic_any_radii),
        cmocka_unit_test(test_golden_regression_packing_harmonic),
        cmocka_unit_test(test_golden_regression_packing_hertzian),
        cmocka_unit_test(test_golden_regression_ss_heun_200_steps),
        cmocka_unit_test(test_golden_regression_cpv_heun_200_steps),
    };
    return cmocka_run_group_tests_name("golden", tests, NULL, NULL);
}
