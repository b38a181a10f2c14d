/* Golden files (golden/, docs/golden.md):
 * (a) oracle values computed by golden/force/oracle.py, independently of
 *     this code, in exact rational arithmetic with 60-digit square roots;
 *     compared to 1e-14 relative to the scale of each group of values;
 * (b) a regression golden: the FIRE packing of fixed seeds, compared byte
 *     for byte (it was produced by this code: it pins behaviour, it does not
 *     prove correctness);
 * (c) the dynamics oracle golden/dynamics/oracle.py: a few Euler or Heun
 *     steps of each scene computed independently in 60-digit decimal
 *     arithmetic, compared row by row to 1e-14 of each quantity's scale. */
#include "testlib.h"

#include "softdisk/integrate.h"
#include "softdisk/io.h"
#include "softdisk/observe.h"
#include "softdisk/packing.h"
#include "softdisk/rng.h"
#include "softdisk/scene.h"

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

/* (c) The dynamics oracle (golden/dynamics/README.md, docs/golden.md).
 * softdisk's integrator, scene drive and series row are run on each case
 * through the library, row by row, exactly as a run does (stage 1 with
 * energy, virial and contacts, then sd_observe_step and
 * sd_observe_series; then sd_integrate_advance).
 *
 * Why 1e-14, and of which scale. The oracle's values are good to 1e-32 or
 * better; the differences are softdisk's double rounding. A position is
 * rounded to ulp(L)/2 per step (8.9e-16 r0 for L in [8, 16)) and the
 * offset too; overdamped steps damp such errors in the stiff modes
 * (|1 - dt lambda| < 1 per Euler step), so positions stay within a few
 * ulp(L): measured at most 3.8e-16 of L, far inside 1e-14 L. A pair force
 * changes by at most 1.5/d^2 times a change of its separation (x <= 0.5,
 * both potentials), and is rounded once to the fixed-point quantum
 * 2^-53 eps/r0 (physics.md §6.5, accum.h: k = 53 for d_min = 2); so a
 * force is known only to about 1e-15 eps/r0 in absolute terms, however
 * small it is. Measured: up to 1.3e-15 eps/r0, which is 2.0e-14 of the
 * largest force of the row (0.03 to 0.14 eps/r0 here): 1e-14 of max |F|
 * alone is more than double arithmetic can promise after a few steps. The
 * floor is eps/d_min, the largest pair force (x = 1), from which the
 * fixed-point scale 2^-k is built: 1e-14 of it is 45 quanta, and the
 * measured differences are at most 2.5e-15 of it. The other scales follow
 * from their formulas: P^v is quadratic in dv, so its error is 2 |dv|
 * times a force error; f, v_par and sigma_R are f plus a mean of F.n.
 *
 *   positions x, y (minimum image)   L
 *   offset (modulo L)                L
 *   forces F_i                       F_s = max(max |F| of the row, eps/d_min)
 *   pxx_c, pyy_c, pxy_c              max of their magnitudes
 *   pxx_v, pyy_v, pxy_v              max of their magnitudes
 *                                    + (2/L^2) sum_i max|dv_i| F_s
 *   sigma, pressure                  the sum of the two
 *   f, f of stage 2, v_par, sigma_R  |value| + |f| + F_s
 *   t, strain, energy per disk       their own magnitude
 * and the contact count exactly: the oracle refuses rows with a pair
 * within 1e-9 of contact. Each test prints its largest
 * |difference| / scale per quantity. */
#define DYN_MAXN 64
#define DYN_MAXROWS 32
#define DYN_RTOL 1e-14

enum dyn_q {
    DQ_T,
    DQ_STRAIN,
    DQ_OFFSET,
    DQ_ENERGY,
    DQ_PXX_C,
    DQ_PYY_C,
    DQ_PXY_C,
    DQ_PXX_V,
    DQ_PYY_V,
    DQ_PXY_V,
    DQ_SIGMA,
    DQ_PRESSURE,
    DQ_F,
    DQ_F2,
    DQ_VPAR,
    DQ_SIGMA_R,
    DQ_POS,
    DQ_FORCE,
    DQ_COUNT
};

/* The key of each quantity in the oracle's file, and its series column
 * (NULL: softdisk holds it elsewhere: the box, the integrator, the disks). */
static const char *const dyn_key[DQ_COUNT] = {
    "t",     "strain",   "offset", "energy_per_disk", "pxx_c",    "pyy_c",
    "pxy_c", "pxx_v",    "pyy_v",  "pxy_v",           "sigma",    "pressure",
    "f",     "f_stage2", "vpar",   "sigma_R",         "position", "force"};
static const char *const dyn_column[DQ_COUNT] = {"t[t0]",
                                                 "strain",
                                                 NULL,
                                                 "energy_per_disk[eps]",
                                                 "pxx_c[eps/r0^2]",
                                                 "pyy_c[eps/r0^2]",
                                                 "pxy_c[eps/r0^2]",
                                                 "pxx_v[eps/r0^2]",
                                                 "pyy_v[eps/r0^2]",
                                                 "pxy_v[eps/r0^2]",
                                                 "sigma[eps/r0^2]",
                                                 "pressure[eps/r0^2]",
                                                 "f[eps/r0]",
                                                 NULL,
                                                 "vpar[r0/t0]",
                                                 "sigma_R[eps/r0^2]",
                                                 NULL,
                                                 NULL};

/* One row of the oracle: NaN for a quantity the file does not give. */
struct dyn_row {
    unsigned long step, contacts;
    double q[DQ_COUNT];
    size_t n;
    double x[DYN_MAXN], y[DYN_MAXN], fx[DYN_MAXN], fy[DYN_MAXN];
};

/* A case: its parameters and the oracle's rows. */
struct dyn_case {
    char state[256], scene[256], integrator[256];
    double dt, gdot, f, vpar;
    unsigned long steps;
    size_t nrows;
    struct dyn_row *rows;
    double worst[DQ_COUNT]; /* largest |softdisk - oracle| / scale */
    double force_vs_fmax;   /* largest force difference / max |F| */
};

static void dyn_read_ini(const char *path, struct dyn_case *c)
{
    FILE *fp = fopen(path, "r");
    char line[512];
    assert_non_null(fp);
    c->dt = c->gdot = c->f = c->vpar = (double)NAN;
    c->steps = 0;
    c->state[0] = c->scene[0] = c->integrator[0] = '\0';
    while (fgets(line, sizeof line, fp) != NULL) {
        char key[32], val[200];
        if (line[0] == '#' || line[0] == '\n')
            continue;
        assert_int_equal(sscanf(line, "%31s = %199s", key, val), 2);
        if (strcmp(key, "state") == 0)
            snprintf(c->state, sizeof c->state, "golden/dynamics/%s", val);
        else if (strcmp(key, "scene") == 0)
            snprintf(c->scene, sizeof c->scene, "%s", val);
        else if (strcmp(key, "integrator") == 0)
            snprintf(c->integrator, sizeof c->integrator, "%s", val);
        else if (strcmp(key, "dt") == 0)
            c->dt = strtod(val, NULL);
        else if (strcmp(key, "steps") == 0)
            c->steps = strtoul(val, NULL, 10);
        else if (strcmp(key, "gdot") == 0)
            c->gdot = strtod(val, NULL);
        else if (strcmp(key, "f") == 0)
            c->f = strtod(val, NULL);
        else if (strcmp(key, "vpar") == 0)
            c->vpar = strtod(val, NULL);
        else
            fail_msg("unknown key %s in %s", key, path);
    }
    fclose(fp);
}

/* One line of a row: a disk or a "key value" pair. */
static void dyn_read_line(const char *line, struct dyn_row *r, const char *path)
{
    char key[32];
    double a, b, u, v;
    unsigned long k;
    int q;
    if (sscanf(line, "disk %lu %lf %lf %lf %lf", &k, &a, &b, &u, &v) == 5) {
        assert_int_equal(k, r->n);
        assert_true(r->n < DYN_MAXN);
        r->x[r->n] = a;
        r->y[r->n] = b;
        r->fx[r->n] = u;
        r->fy[r->n] = v;
        r->n++;
        return;
    }
    if (sscanf(line, "contacts %lu", &k) == 1) {
        r->contacts = k;
        return;
    }
    assert_int_equal(sscanf(line, "%31s %lf", key, &a), 2);
    for (q = 0; q < DQ_POS; q++)
        if (strcmp(key, dyn_key[q]) == 0) {
            r->q[q] = a;
            return;
        }
    fail_msg("unknown key %s in %s", key, path);
}

static void dyn_read_rows(const char *path, struct dyn_case *c)
{
    FILE *fp = fopen(path, "r");
    char line[512];
    struct dyn_row *r = NULL;
    int q;
    assert_non_null(fp);
    c->rows = calloc(DYN_MAXROWS, sizeof *c->rows);
    assert_non_null(c->rows);
    c->nrows = 0;
    while (fgets(line, sizeof line, fp) != NULL) {
        unsigned long step;
        if (line[0] == '#')
            continue;
        if (sscanf(line, "step %lu", &step) == 1) {
            assert_int_equal(step, c->nrows);
            assert_true(c->nrows < DYN_MAXROWS);
            r = &c->rows[c->nrows++];
            r->step = step;
            r->contacts = (unsigned long)-1;
            for (q = 0; q < DQ_COUNT; q++)
                r->q[q] = (double)NAN;
            continue;
        }
        assert_non_null(r);
        dyn_read_line(line, r, path);
    }
    fclose(fp);
    assert_int_equal(c->nrows, c->steps + 1);
}

/* |act - exp| <= DYN_RTOL scale, recording the largest ratio. */
static void dyn_check(struct dyn_case *c, int q, double act, double exp,
                      double scale, unsigned long step, long disk)
{
    const double diff = fabs(act - exp);
    const double ratio = diff == 0.0 ? 0.0 : diff / scale;
    char index[24] = "";
    if (disk >= 0)
        snprintf(index, sizeof index, "%ld", disk);
    if (!(ratio <= DYN_RTOL))
        fail_msg("step %lu%s%s: %s = %.17g, oracle %.17g: difference %.3g "
                 "is %.3g of its scale %.3g (tolerance %g)",
                 step, disk >= 0 ? ", disk " : "", index, dyn_key[q], act, exp,
                 diff, ratio, scale, DYN_RTOL);
    if (ratio > c->worst[q])
        c->worst[q] = ratio;
}

/* The value of a series column; fails if the row has none. */
static double dyn_column_value(const struct sd_observe_row *row,
                               const char *name)
{
    int k;
    for (k = 0; k < row->n; k++)
        if (strcmp(row->name[k], name) == 0)
            return row->v[k];
    fail_msg("series row has no column %s", name);
    return (double)NAN;
}

static double dyn_max3(double a, double b, double c)
{
    return maxabs(maxabs(a, b), c);
}

/* The scales of a row (the table at the top of (c)). */
struct dyn_scales {
    double L;     /* box side */
    double fs;    /* forces: max(max |F| of the row, eps/d_min) */
    double fmax;  /* max |F| of the row, for the printed comparison */
    double pc;    /* max |P^c_ab| */
    double pv;    /* max |P^v_ab| + (2/L^2) sum_i max|dv_i| fs */
    double drive; /* |f| + fs */
};

static struct dyn_scales dyn_row_scales(const struct dyn_row *r,
                                        const struct sd_state *s,
                                        const struct sd_drive *d)
{
    struct dyn_scales sc;
    const double *v = r->q;
    double amin, amax, dvsum = 0.0, shift = 0.0;
    size_t i;
    sd_state_radius_range(s, &amin, &amax);
    sc.L = s->box.L;
    sc.fmax = 0.0;
    for (i = 0; i < r->n; i++)
        sc.fmax = dyn_max3(sc.fmax, r->fx[i], r->fy[i]);
    sc.fs = maxabs(sc.fmax, 1.0 / (2.0 * amin));
    /* dv_i = F_i (ss) or F_i + (f - v_par) n_i (srf, physics.md §5.2). */
    if (d->scene->directions)
        shift = v[DQ_F] - v[DQ_VPAR];
    for (i = 0; i < r->n; i++) {
        double dvx = r->fx[i], dvy = r->fy[i];
        if (d->scene->directions) {
            dvx += shift * d->nx[i];
            dvy += shift * d->ny[i];
        }
        dvsum += maxabs(dvx, dvy);
    }
    sc.pc = dyn_max3(v[DQ_PXX_C], v[DQ_PYY_C], v[DQ_PXY_C]);
    sc.pv = dyn_max3(v[DQ_PXX_V], v[DQ_PYY_V], v[DQ_PXY_V]) +
            2.0 * dvsum * sc.fs / (sc.L * sc.L);
    sc.drive = (isnan(v[DQ_F]) ? 0.0 : fabs(v[DQ_F])) + sc.fs;
    return sc;
}

/* The scale of quantity q in row r. */
static double dyn_scale(const struct dyn_row *r, int q,
                        const struct dyn_scales *sc)
{
    switch (q) {
    case DQ_OFFSET:
    case DQ_POS:
        return sc->L;
    case DQ_FORCE:
        return sc->fs;
    case DQ_PXX_C:
    case DQ_PYY_C:
    case DQ_PXY_C:
        return sc->pc;
    case DQ_PXX_V:
    case DQ_PYY_V:
    case DQ_PXY_V:
        return sc->pv;
    case DQ_SIGMA:
    case DQ_PRESSURE:
        return sc->pc + sc->pv;
    case DQ_F:
    case DQ_F2:
    case DQ_VPAR:
    case DQ_SIGMA_R:
        return fabs(r->q[q]) + sc->drive;
    default:
        return fabs(r->q[q]);
    }
}

/* Positions (minimum image), the contact count and the forces of a row,
 * in this order: a wrong step shows first in the positions. */
static void dyn_check_disks(struct dyn_case *c, const struct dyn_row *r,
                            const struct sd_state *s, const struct sd_forces *f,
                            const struct dyn_scales *sc)
{
    size_t i;
    assert_int_equal(r->n, s->N);
    for (i = 0; i < r->n; i++) {
        double dx = s->x[i] - r->x[i], dy = s->y[i] - r->y[i];
        sd_box_min_image(&s->box, &dx, &dy);
        dyn_check(c, DQ_POS, r->x[i] + dx, r->x[i], sc->L, r->step, (long)i);
        dyn_check(c, DQ_POS, r->y[i] + dy, r->y[i], sc->L, r->step, (long)i);
    }
    if (f->contacts != r->contacts)
        fail_msg("step %lu: %zu contacts, oracle %lu", r->step, f->contacts,
                 r->contacts);
    for (i = 0; i < r->n; i++) {
        const double e = maxabs(f->fx[i] - r->fx[i], f->fy[i] - r->fy[i]);
        dyn_check(c, DQ_FORCE, f->fx[i], r->fx[i], sc->fs, r->step, (long)i);
        dyn_check(c, DQ_FORCE, f->fy[i], r->fy[i], sc->fs, r->step, (long)i);
        if (e / sc->fmax > c->force_vs_fmax)
            c->force_vs_fmax = e / sc->fmax;
    }
}

/* Whether the oracle writes quantity q for a scene (with directions or
 * not): the strain and offset for ss, f, v_par and sigma_R for srf. */
static int dyn_expected(int directions, int q)
{
    if (q == DQ_STRAIN || q == DQ_OFFSET)
        return !directions;
    if (q == DQ_F || q == DQ_VPAR || q == DQ_SIGMA_R)
        return directions;
    return q != DQ_F2;
}

/* Every quantity of row r against softdisk's step: the series row, the
 * offset of the box. A quantity the file should give and does not fails,
 * so a truncated file cannot pass by comparing nothing. */
static void dyn_check_row(struct dyn_case *c, const struct dyn_row *r,
                          const struct sd_state *s, const struct sd_drive *d,
                          const struct sd_observe_row *row,
                          const struct dyn_scales *sc)
{
    int q;
    for (q = 0; q < DQ_POS; q++) {
        double act;
        if (!dyn_expected(d->scene->directions, q))
            continue;
        if (isnan(r->q[q]))
            fail_msg("step %lu: the oracle's file has no %s", r->step,
                     dyn_key[q]);
        if (q == DQ_OFFSET) {
            double e = s->box.offset - r->q[q];
            if (e > 0.5 * s->box.L)
                e -= s->box.L;
            if (e < -0.5 * s->box.L)
                e += s->box.L;
            act = r->q[q] + e;
        } else {
            act = dyn_column_value(row, dyn_column[q]);
        }
        dyn_check(c, q, act, r->q[q], dyn_scale(r, q, sc), r->step, -1);
    }
    if (r->contacts == (unsigned long)-1)
        fail_msg("step %lu: the oracle's file has no contacts", r->step);
    assert_true(sd_test_close(dyn_column_value(row, "z"),
                              2.0 * (double)r->contacts / (double)s->N, 0, 0));
}

static struct sd_drive dyn_drive(const struct dyn_case *c,
                                 const struct sd_state *s)
{
    struct sd_error err;
    struct sd_drive d = {0};
    d.scene = sd_scene_find(c->scene, &err);
    assert_non_null(d.scene);
    d.gdot = c->gdot;
    d.f = c->f;
    d.vpar = c->vpar;
    if (d.scene->directions) {
        assert_non_null(s->nx);
        d.nx = s->nx;
        d.ny = s->ny;
    }
    return d;
}

/* Run the case through the library step by step and compare every row. */
static void check_dynamics_oracle(const char *name)
{
    struct dyn_case c = {0};
    struct sd_state *s = NULL;
    struct sd_error err;
    struct sd_integrate *in;
    struct sd_drive d;
    enum sd_integrator method;
    char path[256];
    size_t k;
    int q;
    snprintf(path, sizeof path, "golden/dynamics/%s.ini", name);
    dyn_read_ini(path, &c);
    snprintf(path, sizeof path, "golden/dynamics/%s.txt", name);
    dyn_read_rows(path, &c);
    assert_int_equal(sd_io_read_xyz(c.state, -1, &s, &err), SD_OK);
    assert_int_equal(sd_integrate_parse(c.integrator, &method, &err), SD_OK);
    d = dyn_drive(&c, s);
    s->dt = c.dt;
    in = sd_integrate_alloc(s, method, c.dt, 0.4, &err);
    assert_non_null(in);
    for (k = 0; k < c.nrows; k++) {
        const struct dyn_row *r = &c.rows[k];
        struct sd_observed o;
        struct sd_observe_row row;
        struct dyn_scales sc;
        assert_int_equal(s->step, r->step);
        assert_int_equal(sd_integrate_forces(in, s, &d, SD_FORCE_ALL, &err),
                         SD_OK);
        sd_observe_step(s, in->f1, &d, in->k1x, in->k1y, in->fself1, NULL, 0,
                        &o);
        sd_observe_series(&o, &row);
        sc = dyn_row_scales(r, s, &d);
        dyn_check_disks(&c, r, s, in->f1, &sc);
        dyn_check_row(&c, r, s, &d, &row, &sc);
        if (k + 1 == c.nrows)
            break;
        assert_int_equal(sd_integrate_advance(in, s, &d, &err), SD_OK);
        /* CPV's f of Heun's stage 2, solved again at r*. */
        if (d.scene == &sd_scene_cpv && method == SD_INTEGRATOR_HEUN)
            dyn_check(&c, DQ_F2, in->fself2, r->q[DQ_F2],
                      dyn_scale(r, DQ_F2, &sc), r->step, -1);
    }
    print_message("%s: %zu rows; largest difference / scale:", name, c.nrows);
    for (q = 0; q < DQ_COUNT; q++)
        if (c.worst[q] > 0.0)
            print_message(" %s %.1e", dyn_key[q], c.worst[q]);
    print_message("; forces / max|F| of the row %.1e\n", c.force_vs_fmax);
    sd_integrate_free(in);
    sd_state_free(s);
    free(c.rows);
}

static void test_golden_dynamics_ss_harmonic_euler(void **state)
{
    (void)state;
    check_dynamics_oracle("ss_harmonic_euler");
}

static void test_golden_dynamics_ss_hertzian_heun(void **state)
{
    (void)state;
    check_dynamics_oracle("ss_hertzian_heun");
}

static void test_golden_dynamics_csf_harmonic_heun(void **state)
{
    (void)state;
    check_dynamics_oracle("csf_harmonic_heun");
}

static void test_golden_dynamics_csf_hertzian_euler(void **state)
{
    (void)state;
    check_dynamics_oracle("csf_hertzian_euler");
}

static void test_golden_dynamics_cpv_hertzian_heun(void **state)
{
    (void)state;
    check_dynamics_oracle("cpv_hertzian_heun");
}

static void test_golden_dynamics_cpv_harmonic_euler(void **state)
{
    (void)state;
    check_dynamics_oracle("cpv_harmonic_euler");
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
        cmocka_unit_test(test_golden_dynamics_ss_harmonic_euler),
        cmocka_unit_test(test_golden_dynamics_ss_hertzian_heun),
        cmocka_unit_test(test_golden_dynamics_csf_harmonic_heun),
        cmocka_unit_test(test_golden_dynamics_csf_hertzian_euler),
        cmocka_unit_test(test_golden_dynamics_cpv_hertzian_heun),
        cmocka_unit_test(test_golden_dynamics_cpv_harmonic_euler),
    };
    return cmocka_run_group_tests_name("golden", tests, NULL, NULL);
}
