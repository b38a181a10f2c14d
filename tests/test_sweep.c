/* fc-sweep: the yield force of SRF-CSF by a quasi-static sweep. */
#include "testlib.h"

#include "softdisk/io.h"
#include "softdisk/sweep.h"

#include <sys/stat.h>

static void params(struct sd_params *p, const char *const *w, size_t n,
                   const char *out)
{
    struct sd_error err;
    char arg[600];
    size_t k;
    assert_int_equal(sd_params_init(p, &err), SD_OK);
    for (k = 0; k < n; k++)
        assert_int_equal(sd_params_set_arg(p, w[k], &err), SD_OK);
    snprintf(arg, sizeof arg, "out=%s/%s", sd_test_base, out);
    assert_int_equal(sd_params_set_arg(p, arg, &err), SD_OK);
}

/* Run a sweep of words into sd_test_base/out; the status it returned. */
static enum sd_status sweep(const char *const *w, size_t n, const char *out,
                            struct sd_sweep_result *res, struct sd_error *err)
{
    struct sd_params p;
    struct sd_run_control ctl;
    enum sd_status st;
    memset(&ctl, 0, sizeof ctl);
    ctl.force = 1;
    params(&p, w, n, out);
    /* As softdisk fc-sweep: the parameters are validated first. */
    st = sd_params_validate(&p, SD_PARAMS_SWEEP, "test", err);
    if (st == SD_OK)
        st = sd_sweep_run(&p, &ctl, res, err);
    sd_params_free(&p);
    return st;
}

/* One row of sweep.csv. */
struct row {
    unsigned long N;
    unsigned long long seed;
    char stage[16];
    double f, fp, limit, t, v, vmin;
    int stag;
    char state[256];
};

/* The rows of sd_test_base/out/sweep.csv (at most max). */
static size_t read_rows(const char *out, struct row *r, size_t max)
{
    char path[600], *csv, *line, *save = NULL;
    size_t n = 0;
    snprintf(path, sizeof path, "%s/%s/sweep.csv", sd_test_base, out);
    csv = sd_test_slurp(path, NULL);
    assert_non_null(csv);
    for (line = strtok_r(csv, "\n", &save); line != NULL;
         line = strtok_r(NULL, "\n", &save)) {
        if (line[0] == 'N')
            continue;
        assert_true(n < max);
        assert_int_equal(sscanf(line,
                                "%lu,%llu,%15[a-z],%lf,%lf,%lf,%d,%lf,%lf,"
                                "%lf,%255s",
                                &r[n].N, &r[n].seed, r[n].stage, &r[n].f,
                                &r[n].fp, &r[n].limit, &r[n].stag, &r[n].t,
                                &r[n].v, &r[n].vmin, r[n].state),
                         11);
        /* The last sampled speed is never below the smallest one, and a
         * stagnated run ends on it. */
        assert_true(r[n].vmin <= r[n].v);
        if (r[n].stag)
            sd_assert_bits_equal(r[n].vmin, r[n].v);
        n++;
    }
    free(csv);
    return n;
}

/* A physical check: the yield force of the same packings and directions
 * driven at constant parallel velocity. A CPV run at slow vpar needs a
 * mean self-force near the yield force: the stagnation threshold f_c of
 * CSF and the mean f of CPV at vpar = 1e-4 (gdot_R = 9e-5 1/t0) measure
 * the same threshold, the CPV one raised by the rate term of the flow
 * curve. Measured at N = 64, phi = 0.925: seeds 3 and 4 give f_c = 4e-3
 * (both) and <f> = 4.28e-3 and 4.49e-3 eps/r0, ratio 1.10; seeds 1 to 6
 * over twice the travel: <f> - f_c from -0.12e-3 to +2.5e-3 per seed,
 * ratio 1.25 of the seed means. The tolerance 0.75 to 1.5 on the ratio of
 * the seed means leaves room for N = 64's scatter (f_c over seeds 1 to
 * 6: 3e-3 to 5e-3) and fails if either scene's force were off by a
 * factor of 2 or of sqrt(2). */
static void check_against_cpv(const struct sd_sweep_result *res)
{
    double fc = 0.0, fcpv = 0.0, ratio;
    size_t k;
    for (k = 0; k < res->n; k++) {
        char seed[32], out[32];
        const char *w[] = {"scene=srf-cpv",     "n=64",
                           "phi=0.925",         seed,
                           "vpar=1e-4",         "travel=0.5",
                           "transient=0.05",    "sample_every=20",
                           "checkpoint_every=0"};
        struct sd_run_result rr;
        int q, found = 0;
        snprintf(seed, sizeof seed, "seed=%llu",
                 (unsigned long long)res->c[k].seed);
        snprintf(out, sizeof out, "cpv-%llu",
                 (unsigned long long)res->c[k].seed);
        assert_int_equal(sd_test_run_words(w, 9, out, 0, &rr), SD_OK);
        /* The same packing: the same p0. */
        sd_assert_bits_equal(rr.p0, res->c[k].p0);
        for (q = 0; q < rr.navg; q++)
            if (strcmp(rr.avg_name[q], "f[eps/r0]") == 0) {
                print_message("seed %llu: CSF f_c = %g, CPV <f> = %g +- %.2g "
                              "eps/r0 at vpar = 1e-4\n",
                              (unsigned long long)res->c[k].seed, res->c[k].fc,
                              rr.avg_mean[q], rr.avg_err[q]);
                fcpv += rr.avg_mean[q];
                found = 1;
            }
        assert_true(found);
        fc += res->c[k].fc;
    }
    ratio = fcpv / fc;
    print_message("seed means: CPV <f> / CSF f_c = %.3f (allowed 0.75 to "
                  "1.5)\n",
                  ratio);
    assert_true(ratio >= 0.75 && ratio <= 1.5);
}

static void test_sweep_finds_the_largest_stagnating_force(void **state)
{
    /* Two seeds at N = 64, one time limit: every f up to f_c stagnated,
     * f_c + df flowed, and sweep.csv has one row per relaxation; then
     * f_c against slow CPV runs of the same packings. */
    const char *w[] = {"scene=srf-csf", "n=64",          "phi=0.925",
                       "time=3000",     "time_max=3000", "stop_speed=1e-5",
                       "df=1e-3",       "seeds=3,4"};
    struct sd_sweep_result res;
    struct sd_error err;
    struct row r[64];
    size_t rows, k, j;
    (void)state;
    assert_int_equal(sweep(w, 8, "sweep", &res, &err), SD_OK);
    assert_int_equal(res.n, 2);
    for (k = 0; k < res.n; k++) {
        print_message("seed %llu: f_c = %g (f_c/p0 %.3g), flows at %g\n",
                      (unsigned long long)res.c[k].seed, res.c[k].fc,
                      res.c[k].fc / res.c[k].p0, res.c[k].f_flow);
        assert_true(res.c[k].found);
        assert_true(res.c[k].fc > 0.0);
        sd_assert_close(res.c[k].f_flow, res.c[k].fc + 1e-3, 1e-12, 0);
        /* One limit: nothing tested against a longer one. */
        assert_int_equal(res.c[k].levels, 1);
        assert_int_equal(res.c[k].converged, 0);
    }
    rows = read_rows("sweep", r, 64);
    assert_int_equal(rows, res.runs);
    for (j = 0; j < rows; j++) {
        k = r[j].seed == 3 ? 0 : 1;
        /* Stagnated rows are at or below f_c; flowing ones above it. */
        if (r[j].stag)
            assert_true(r[j].f <= res.c[k].fc * (1 + 1e-12));
        else
            assert_true(r[j].f > res.c[k].fc);
        sd_assert_close(r[j].limit, 3000.0, 1e-12, 0);
    }
    check_against_cpv(&res);
}

static void test_sweep_continues_a_slow_relaxation(void **state)
{
    /* N = 64, seed 2: f = 1e-3 stagnates only at t = 302 (measured). With
     * time = 100 the first f is not called flowing: it is continued on
     * the same trajectory to 400, stagnates, and the sweep goes on with
     * that limit. The old sweep stopped at the first flow and reported
     * f_c = 0. */
    const char *w[] = {"scene=srf-csf", "n=64",           "phi=0.925",
                       "seed=2",        "time=100",       "time_max=400",
                       "df=1e-3",       "stop_speed=1e-5"};
    /* The same sweep with the longer limit from the start. */
    const char *w4[] = {"scene=srf-csf", "n=64",           "phi=0.925",
                        "seed=2",        "time=400",       "time_max=400",
                        "df=1e-3",       "stop_speed=1e-5"};
    struct sd_sweep_result res, res4;
    struct sd_error err;
    struct row r[16], r4[16];
    size_t n, n4;
    const struct sd_sweep_case *c = &res.c[0];
    (void)state;
    assert_int_equal(sweep(w, 8, "slow", &res, &err), SD_OK);
    assert_int_equal(sweep(w4, 8, "slow4", &res4, &err), SD_OK);
    assert_int_equal(c->levels, 2);
    sd_assert_close(c->limit[0], 100.0, 1e-12, 0);
    sd_assert_close(c->limit[1], 400.0, 1e-12, 0);
    assert_int_equal(c->found_at[0], 0);
    assert_int_equal(c->found_at[1], 1);
    assert_int_equal(c->found, 1);
    sd_assert_bits_equal(c->fc, 1e-3);
    sd_assert_bits_equal(c->f_flow, 2e-3);
    /* The longer limit raised f_c: not converged. */
    assert_int_equal(c->converged, 0);
    /* The limit 400 of the first sweep is the sweep with time = 400. */
    sd_assert_bits_equal(res4.c[0].fc, c->fc);
    sd_assert_bits_equal(res4.c[0].f_flow, c->f_flow);
    n = read_rows("slow", r, 16);
    n4 = read_rows("slow4", r4, 16);
    assert_int_equal(n, 3);
    assert_int_equal(n4, 2);
    /* f = 1e-3: flows over 100, then continued: stagnates at 302. */
    assert_int_equal(r[0].stag, 0);
    sd_assert_close(r[0].t, 100.0, 1e-12, 0);
    assert_int_equal(r[1].stag, 1);
    sd_assert_bits_equal(r[1].f, 1e-3);
    sd_assert_close(r[1].limit, 400.0, 1e-12, 0);
    /* Continuing gave the same bits as one run to 400. */
    sd_assert_bits_equal(r[1].t, r4[0].t);
    sd_assert_bits_equal(r[1].v, r4[0].v);
    assert_int_equal(r4[0].stag, 1);
    sd_assert_bits_equal(r[2].f, r4[1].f);
    sd_assert_bits_equal(r[2].v, r4[1].v);
    assert_int_equal(r[2].stag, 0);
    assert_int_equal(r4[1].stag, 0);
}

static void test_sweep_calls_a_verdict_converged_when_it_holds(void **state)
{
    /* f = 1e-3 stagnates at t = 302 (N = 64, seed 2) and f = 0.051 is far
     * above any f_c: it flows over 320 and over 1280, so f_c is the same
     * at both limits and converged. */
    const char *w[] = {"scene=srf-csf",  "n=64",         "phi=0.925",
                       "seed=2",         "time=320",     "time_max=1280",
                       "bracket=0",      "f_start=1e-3", "df=0.05",
                       "stop_speed=1e-5"};
    struct sd_sweep_result res;
    struct sd_error err;
    const struct sd_sweep_case *c = &res.c[0];
    (void)state;
    assert_int_equal(sweep(w, 10, "conv", &res, &err), SD_OK);
    assert_int_equal(c->levels, 2);
    assert_int_equal(c->found_at[0], 1);
    assert_int_equal(c->found, 1);
    sd_assert_bits_equal(c->fc_at[0], 1e-3);
    sd_assert_bits_equal(c->fc, 1e-3);
    sd_assert_bits_equal(c->f_flow, 1e-3 + 0.05);
    assert_int_equal(c->converged, 1);
    assert_true(c->flow_min_speed > 1e-5);
    /* Converged: the stated error is the resolution alone. */
    sd_assert_bits_equal(c->rise, 0.0);
    sd_assert_bits_equal(c->fc_upper, 1e-3 + 0.05);
    assert_int_equal(res.runs, 3);
}

/* The example's scene, seed 2: the first f (5e-4) flows over 100, 400 and
 * 1600 t0 but still slows down, as t^-0.6, and stagnates at 13056 t0 (a
 * longer sweep). The same f_c at the last two limits is therefore not
 * called converged: the power law reaches stop_speed within the next
 * limit. The earlier rule (the same f_c at the last two limits) called
 * it converged. */
static void test_sweep_slowing_flow_is_not_converged(void **state)
{
    const char *w[] = {"scene=srf-csf", "n=256",          "phi=0.925",
                       "seed=2",        "time=100",       "stop_speed=1e-5",
                       "df=5e-4",       "sample_every=10"};
    struct sd_sweep_result res;
    struct sd_error err;
    const struct sd_sweep_case *c = &res.c[0];
    (void)state;
    assert_int_equal(sweep(w, 8, "slowing", &res, &err), SD_OK);
    print_message("trend %.3g, stagnation at %.4g t0, mean speed %.3g\n",
                  c->flow_trend, c->flow_stagnation_time, c->flow_mean_speed);
    assert_int_equal(c->levels, 3);
    assert_int_equal(c->found, 0);
    assert_int_equal(c->found_at[1], 0);
    assert_true(c->flow_trend < -0.3);
    assert_true(c->flow_slowing);
    assert_true(c->flow_stagnation_time < 4.0 * 1600.0);
    assert_int_equal(c->converged, 0);
    /* Nothing stagnated: f_c < f_first, and at least one df more. */
    sd_assert_bits_equal(c->rise, 5e-4);
}

static void
test_sweep_reports_an_upper_bound_when_nothing_stagnates(void **state)
{
    /* f_start far above f_c: nothing stagnates at four sizes, so f_c is
     * only known to lie below f_start; no mean and no f_c(N) fit are
     * made of it. */
    const char *w[] = {"scene=srf-csf", "n=16",    "ns=16,20,24,28",
                       "phi=0.925",     "time=50", "time_max=200",
                       "f_start=0.05",  "df=1e-3", "stop_speed=1e-5"};
    struct sd_sweep_result res;
    struct sd_error err;
    char path[600], *sum;
    size_t k;
    (void)state;
    assert_int_equal(sweep(w, 9, "none", &res, &err), SD_OK);
    assert_int_equal(res.n, 4);
    for (k = 0; k < res.n; k++) {
        assert_int_equal(res.c[k].found, 0);
        assert_int_equal(res.c[k].found_at[0], 0);
        assert_int_equal(res.c[k].levels, 2);
        /* Flowing over 50 and over 200: the verdict held. */
        assert_int_equal(res.c[k].converged, 1);
        sd_assert_bits_equal(res.c[k].f_flow, 0.05);
    }
    assert_int_equal(res.fit_ok, 0);
    assert_int_equal(res.fit_sizes, 0);
    snprintf(path, sizeof path, "%s/none/summary.txt", sd_test_base);
    sum = sd_test_slurp(path, NULL);
    assert_non_null(sum);
    assert_non_null(strstr(sum, "\nfc 16 1 <0.05 <"));
    assert_non_null(strstr(sum, "upper-bound(nothing-stagnated)"));
    assert_non_null(strstr(sum, "\nfc_mean 28 none: 1 of 1 seed(s)"));
    assert_non_null(strstr(sum, "no f_c(N) fit: 0 size(s) with f_c"));
    assert_null(strstr(sum, "\nfit "));
    free(sum);
}

static void test_sweep_state_files_continue_with_run(void **state)
{
    /* The state the sweep kept for f = 1e-3 after the limit 100 (N = 64,
     * seed 2) holds the directions of the seed and p0; `softdisk run`
     * from it at the same f continues the same trajectory: it stagnates
     * 302 - 100 t0 later in the very state the sweep with the longer
     * limit kept. */
    const char *w[] = {"scene=srf-csf", "n=64",           "phi=0.925",
                       "seed=2",        "time=100",       "time_max=100",
                       "df=1e-3",       "stop_speed=1e-5"};
    const char *wl[] = {"scene=srf-csf", "n=64",           "phi=0.925",
                        "seed=2",        "time=100",       "time_max=400",
                        "df=1e-3",       "stop_speed=1e-5"};
    struct sd_sweep_result res, resl;
    struct sd_run_result run;
    struct sd_error err;
    struct sd_state *s = NULL, *ref = NULL, *fin = NULL, *l = NULL;
    struct row r[8];
    char file[600], init[700], fw[64], path[600];
    const char *words[7];
    size_t i;
    (void)state;
    assert_int_equal(sweep(w, 8, "short", &res, &err), SD_OK);
    assert_int_equal(read_rows("short", r, 8), 1);
    assert_string_equal(r[0].state, "states/N64-seed2-f0.001.xyz");
    snprintf(file, sizeof file, "%s/short/%s", sd_test_base, r[0].state);
    assert_int_equal(sd_io_read_xyz(file, -1, &s, &err), SD_OK);
    ref = sd_test_packing(64, 0.925, SD_POTENTIAL_HARMONIC, 2, 1);
    assert_int_equal(s->N, 64);
    assert_non_null(s->nx);
    for (i = 0; i < s->N; i++) {
        sd_assert_bits_equal(s->nx[i], ref->nx[i]);
        sd_assert_bits_equal(s->ny[i], ref->ny[i]);
        sd_assert_bits_equal(s->a[i], ref->a[i]);
    }
    sd_assert_bits_equal(s->p0, res.c[0].p0);
    assert_int_equal(s->step, 1000);
    /* Continue it with softdisk run at the f of sweep.csv. */
    snprintf(init, sizeof init, "init=%s", file);
    snprintf(fw, sizeof fw, "f=%.17g", r[0].f);
    words[0] = "scene=srf-csf";
    words[1] = init;
    words[2] = fw;
    words[3] = "stop_speed=1e-5";
    words[4] = "time=300";
    words[5] = "sample_every=10";
    words[6] = "checkpoint_every=0";
    assert_int_equal(sd_test_run_words(words, 7, "cont", 0, &run), SD_OK);
    assert_true(run.stagnated);
    /* The longer sweep: stagnation at step 3020 of the run at 1e-3. */
    assert_int_equal(sweep(wl, 8, "long", &resl, &err), SD_OK);
    assert_int_equal(read_rows("long", r, 8), 3);
    assert_int_equal(r[1].stag, 1);
    assert_int_equal(run.step + 1000, (uint64_t)llround(r[1].t / 0.1));
    snprintf(path, sizeof path, "%s/cont/final.xyz", sd_test_base);
    assert_int_equal(sd_io_read_xyz(path, -1, &fin, &err), SD_OK);
    snprintf(path, sizeof path, "%s/long/%s", sd_test_base, r[1].state);
    assert_int_equal(sd_io_read_xyz(path, -1, &l, &err), SD_OK);
    for (i = 0; i < s->N; i++) {
        sd_assert_bits_equal(fin->x[i], l->x[i]);
        sd_assert_bits_equal(fin->y[i], l->y[i]);
        sd_assert_bits_equal(fin->nx[i], l->nx[i]);
    }
    sd_state_free(s);
    sd_state_free(ref);
    sd_state_free(fin);
    sd_state_free(l);
}

static void test_sweep_starts_from_init(void **state)
{
    /* A packing written to a file (no directions) gives the sweep of the
     * fresh packing of the same seed, byte for byte; its potential comes
     * from the file unless the parameters name another (refused). */
    const char *fresh[] = {"scene=srf-csf", "n=64",           "phi=0.925",
                           "seed=2",        "time=100",       "time_max=100",
                           "df=1e-3",       "stop_speed=1e-5"};
    char init[700], path[600];
    const char *w[] = {
        "scene=srf-csf", init,      "seed=2",          "time=100",
        "time_max=100",  "df=1e-3", "stop_speed=1e-5", "potential=hertzian"};
    struct sd_sweep_result res;
    struct sd_error err;
    struct sd_state *s =
        sd_test_packing(64, 0.925, SD_POTENTIAL_HARMONIC, 2, 0);
    struct sd_state *h = NULL, *back = NULL;
    struct row r[8];
    (void)state;
    snprintf(path, sizeof path, "%s/p64.xyz", sd_test_base);
    assert_int_equal(sd_io_write_xyz(path, s, &err), SD_OK);
    snprintf(init, sizeof init, "init=%s", path);
    assert_int_equal(sweep(fresh, 8, "fresh", &res, &err), SD_OK);
    assert_int_equal(sweep(w, 7, "init", &res, &err), SD_OK);
    sd_test_assert_same_file("fresh", "init", "sweep.csv");
    sd_test_assert_same_file("fresh", "init", "states/N64-seed2-f0.001.xyz");
    /* The scene file names another potential than the state file. */
    assert_int_equal(sweep(w, 8, "clash", &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "has potential=harmonic, the "
                                    "parameters say potential = hertzian"));
    /* A Hertzian state: the sweep keeps its potential. */
    h = sd_test_packing(64, 0.925, SD_POTENTIAL_HERTZIAN, 2, 0);
    assert_int_equal(sd_io_write_xyz(path, h, &err), SD_OK);
    assert_int_equal(sweep(w, 7, "hertz", &res, &err), SD_OK);
    assert_true(read_rows("hertz", r, 8) >= 1);
    snprintf(path, sizeof path, "%s/hertz/%s", sd_test_base, r[0].state);
    assert_int_equal(sd_io_read_xyz(path, -1, &back, &err), SD_OK);
    assert_int_equal(back->potential, SD_POTENTIAL_HERTZIAN);
    sd_assert_bits_equal(res.c[0].p0, h->p0);
    sd_state_free(s);
    sd_state_free(h);
    sd_state_free(back);
}

static void test_sweep_refuses_init_it_cannot_use(void **state)
{
    char init[700], path[600];
    const char *ns[] = {"scene=srf-csf", init, "time=100", "stop_speed=1e-5",
                        "ns=64,128"};
    const char *seeds[] = {"scene=srf-csf", init, "time=100", "stop_speed=1e-5",
                           "seeds=1,2"};
    struct sd_sweep_result res;
    struct sd_error err;
    struct sd_state *s =
        sd_test_packing(64, 0.925, SD_POTENTIAL_HARMONIC, 2, 1);
    struct stat sb;
    (void)state;
    snprintf(path, sizeof path, "%s/d64.xyz", sd_test_base);
    assert_int_equal(sd_io_write_xyz(path, s, &err), SD_OK);
    snprintf(init, sizeof init, "init=%s", path);
    assert_int_equal(sweep(ns, 5, "ri", &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "ns = 64,128 cannot be used with init"));
    assert_int_equal(sweep(seeds, 5, "ri", &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "has directions, so every seed"));
    /* No p0 in the header: f/p0 would have no unit. */
    s->p0 = (double)NAN;
    assert_int_equal(sd_io_write_xyz(path, s, &err), SD_OK);
    assert_int_equal(sweep(seeds, 4, "ri", &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "has no p0 > 0 in its header"));
    snprintf(path, sizeof path, "%s/ri", sd_test_base);
    assert_int_not_equal(stat(path, &sb), 0);
    sd_state_free(s);
}

static void test_sweep_refuses_keys_it_would_ignore(void **state)
{
    /* Keys of softdisk run that the sweep does not use are refused, named,
     * with where they were set, before anything is written. */
    const char *keys[] = {"transient=10",         "f=0.002",
                          "snapshot_every=10",    "snapshot_spacing=5",
                          "checkpoint_every=100", "rates=1e-3,2e-3",
                          "sigma_c=0.01",         "f_c=0.003"};
    const char *names[] = {
        "transient",        "f",     "snapshot_every", "snapshot_spacing",
        "checkpoint_every", "rates", "sigma_c",        "f_c"};
    const char *w[] = {"scene=srf-csf", "n=64", "time=100", "stop_speed=1e-5",
                       NULL};
    struct sd_sweep_result res;
    struct sd_params p;
    struct sd_run_control ctl;
    struct sd_error err;
    char want[128], path[600], ini[600];
    struct stat sb;
    size_t k;
    FILE *fp;
    (void)state;
    for (k = 0; k < sizeof keys / sizeof keys[0]; k++) {
        w[4] = keys[k];
        assert_int_equal(sweep(w, 5, "ignored", &res, &err), SD_EINVAL);
        snprintf(want, sizeof want,
                 names[k][0] == 'f' && names[k][1] == '\0'
                     ? "command line: f is a key of softdisk run, softdisk "
                       "flowcurve or softdisk ensemble; softdisk fc-sweep "
                       "does not use it"
                     : "command line: %s is a key of",
                 names[k]);
        print_message("%s\n", err.msg);
        assert_non_null(strstr(err.msg, want));
    }
    /* From a file: the line that set it. */
    snprintf(ini, sizeof ini, "%s/t.ini", sd_test_base);
    fp = fopen(ini, "w");
    assert_non_null(fp);
    fputs("scene = srf-csf\nn = 64\ntransient = 10\ntime = 100\n"
          "stop_speed = 1e-5\n",
          fp);
    fclose(fp);
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    assert_int_equal(sd_params_read_file(&p, ini, &err), SD_OK);
    snprintf(path, sizeof path, "out=%s/ignored", sd_test_base);
    assert_int_equal(sd_params_set_arg(&p, path, &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, SD_PARAMS_SWEEP, ini, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "t.ini:3: transient is a key of"));
    /* The sweep refuses it too, for a caller that skips the validation. */
    memset(&ctl, 0, sizeof ctl);
    assert_int_equal(sd_sweep_run(&p, &ctl, &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "transient (set on line 3 of the "
                                    "parameter file)"));
    sd_params_free(&p);
    /* A df at or below stop_speed stagnates at once; a time_max below
     * time is no limit. */
    w[4] = "df=1e-5";
    assert_int_equal(sweep(w, 5, "ignored", &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "df = 1e-05 must exceed stop_speed"));
    w[4] = "time_max=50";
    assert_int_equal(sweep(w, 5, "ignored", &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "time_max = 50 is below time = 100"));
    snprintf(path, sizeof path, "%s/ignored", sd_test_base);
    assert_int_not_equal(stat(path, &sb), 0);
}

static void test_sweep_levels_are_whole_multiples(void **state)
{
    /* time * 4^k in whole steps while within time_max (0: 16 time). */
    struct sd_params p;
    struct sd_error err;
    const char *w[] = {"scene=srf-csf", "time=4000", "stop_speed=1e-5"};
    (void)state;
    params(&p, w, 3, "lv");
    assert_int_equal(sd_sweep_levels(&p, &err), 3);
    p.time_max = 63999.0;
    assert_int_equal(sd_sweep_levels(&p, &err), 2);
    p.time_max = 64000.0;
    assert_int_equal(sd_sweep_levels(&p, &err), 3);
    p.time_max = 4000.0;
    assert_int_equal(sd_sweep_levels(&p, &err), 1);
    p.time_max = 4000.0 * 1e9;
    assert_int_equal(sd_sweep_levels(&p, &err), 0);
    assert_non_null(strstr(err.msg, "asks for more than"));
    /* Steps beyond 2^62 would not be exact. */
    p.time_max = 0.0;
    p.dt = 1e-15;
    assert_int_equal(sd_sweep_levels(&p, &err), 0);
    assert_non_null(strstr(err.msg, "more than 2^62"));
    sd_params_free(&p);
}

static void test_sweep_refuses_other_scenes(void **state)
{
    const char *w[] = {"scene=ss", "n=64", "time=10"};
    struct sd_sweep_result res;
    struct sd_error err;
    size_t k;
    (void)state;
    /* Refused by the validation of a sweep's parameters, and by the sweep
     * itself for a caller that skips it. */
    {
        struct sd_params p;
        assert_int_equal(sd_params_init(&p, &err), SD_OK);
        for (k = 0; k < 3; k++)
            assert_int_equal(sd_params_set_arg(&p, w[k], &err), SD_OK);
        assert_int_equal(sd_params_set_arg(&p, "out=nope", &err), SD_OK);
        assert_int_equal(sd_params_validate(&p, SD_PARAMS_SWEEP, "t.ini", &err),
                         SD_EINVAL);
        assert_non_null(strstr(err.msg, "command line: fc-sweep needs a scene "
                                        "at constant force: scene = srf-csf "
                                        "(scene = ss)"));
        {
            struct sd_run_control ctl;
            memset(&ctl, 0, sizeof ctl);
            assert_int_equal(sd_sweep_run(&p, &ctl, &res, &err), SD_EINVAL);
        }
        sd_params_free(&p);
    }
    assert_non_null(strstr(err.msg, "needs scene = srf-csf, stop_speed > 0"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sweep_finds_the_largest_stagnating_force),
        cmocka_unit_test(test_sweep_continues_a_slow_relaxation),
        cmocka_unit_test(test_sweep_calls_a_verdict_converged_when_it_holds),
        cmocka_unit_test(test_sweep_slowing_flow_is_not_converged),
        cmocka_unit_test(
            test_sweep_reports_an_upper_bound_when_nothing_stagnates),
        cmocka_unit_test(test_sweep_state_files_continue_with_run),
        cmocka_unit_test(test_sweep_starts_from_init),
        cmocka_unit_test(test_sweep_refuses_init_it_cannot_use),
        cmocka_unit_test(test_sweep_refuses_keys_it_would_ignore),
        cmocka_unit_test(test_sweep_levels_are_whole_multiples),
        cmocka_unit_test(test_sweep_refuses_other_scenes),
    };
    return cmocka_run_group_tests_name("sweep", tests, sd_test_base_setup,
                                       sd_test_base_teardown);
}
