/* softdisk run: folders, restart bit for bit, refusals. */
#include "testlib.h"

#include "softdisk/checkpoint.h"
#include "softdisk/integrate.h"
#include "softdisk/io.h"
#include "softdisk/packing.h"
#include "softdisk/run.h"

#include <sys/stat.h>

static char init_path[512];

/* A packing on disk, shared by the tests of this file. */
static int setup(void **state)
{
    struct sd_packing_params par;
    struct sd_packing_report rep;
    struct sd_state *s = NULL;
    struct sd_error err;
    if (sd_test_base_setup(state) != 0)
        return -1;
    snprintf(init_path, sizeof init_path, "%s/init.xyz", sd_test_base);
    sd_packing_defaults(&par);
    par.N = 128;
    par.phi = 0.9137;
    par.seed = 99;
    if (sd_packing_make(&par, &s, &rep, NULL, &err) != SD_OK ||
        sd_io_write_xyz(init_path, s, &err) != SD_OK)
        return -1;
    sd_state_free(s);
    return 0;
}

static void params_for(struct sd_params *p, const char *out)
{
    struct sd_error err;
    char arg[700];
    assert_int_equal(sd_params_init(p, &err), SD_OK);
    assert_int_equal(sd_params_set_arg(p, "scene=ss", &err), SD_OK);
    snprintf(arg, sizeof arg, "init=%s", init_path);
    assert_int_equal(sd_params_set_arg(p, arg, &err), SD_OK);
    assert_int_equal(sd_params_set_arg(p, "gdot=3.7e-3", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(p, "steps=600", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(p, "transient=100", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(p, "sample_every=7", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(p, "checkpoint_every=100", &err), SD_OK);
    snprintf(arg, sizeof arg, "out=%s/%s", sd_test_base, out);
    assert_int_equal(sd_params_set_arg(p, arg, &err), SD_OK);
    assert_int_equal(sd_params_validate(p, SD_PARAMS_RUN, "test", &err), SD_OK);
}

static void run_full(const char *out)
{
    struct sd_params p;
    struct sd_run_control ctl;
    struct sd_run_result res;
    struct sd_error err;
    memset(&ctl, 0, sizeof ctl);
    params_for(&p, out);
    assert_int_equal(sd_run_start(&p, &ctl, &res, &err), SD_OK);
    assert_true(res.step == 600);
    assert_true(res.samples > 50);
    sd_params_free(&p);
}

static int have_baseline;

/* The uninterrupted run "a" that the other runs are compared with. */
static void ensure_baseline(void)
{
    if (!have_baseline)
        run_full("a");
    have_baseline = 1;
}

static void test_run_two_runs_give_identical_bytes(void **state)
{
    (void)state;
    ensure_baseline();
    run_full("b");
    sd_test_assert_same_file("a", "b", "series.csv");
    sd_test_assert_same_file("a", "b", "final.xyz");
    sd_test_assert_same_file("a", "b", "summary.txt");
    sd_test_assert_same_file("a", "b", "checkpoint.bin");
}

static void stop_and_resume(uint64_t k, const char *out)
{
    struct sd_params p;
    struct sd_run_control ctl;
    struct sd_run_result res;
    struct sd_error err;
    char dir[600];
    memset(&ctl, 0, sizeof ctl);
    ctl.stop_at = k;
    params_for(&p, out);
    assert_int_equal(sd_run_start(&p, &ctl, &res, &err), SD_CONTINUE);
    assert_true(res.step == k);
    sd_params_free(&p);
    ctl.stop_at = 0;
    snprintf(dir, sizeof dir, "%s/%s", sd_test_base, out);
    assert_int_equal(sd_run_resume(dir, &ctl, &res, &err), SD_OK);
    assert_true(res.step == 600);
    sd_test_assert_same_file("a", out, "series.csv");
    sd_test_assert_same_file("a", out, "final.xyz");
    sd_test_assert_same_file("a", out, "summary.txt");
    sd_test_assert_same_file("a", out, "checkpoint.bin");
}

static void test_run_restart_at_any_step_is_bitwise(void **state)
{
    /* Steps 1, 99 (just before a checkpoint), 333 (between samples of
     * sample_every 7), 599 and 600 (a stop during the last step); and the
     * step right after the Verlet list was first rebuilt. */
    const uint64_t ks[] = {1, 99, 333, 599, 600};
    char name[32];
    size_t k;
    uint64_t rebuild_step = 0;
    (void)state;
    ensure_baseline();
    for (k = 0; k < sizeof ks / sizeof ks[0]; k++) {
        snprintf(name, sizeof name, "stop%llu", (unsigned long long)ks[k]);
        stop_and_resume(ks[k], name);
    }
    {
        /* Find the first rebuild with the same integrator settings. */
        struct sd_state *s = NULL;
        struct sd_error err;
        struct sd_integrate *in;
        struct sd_drive d = {.scene = &sd_scene_ss, .gdot = 3.7e-3};
        assert_int_equal(sd_io_read_xyz(init_path, 0, &s, &err), SD_OK);
        s->box.lees_edwards = 1;
        in = sd_integrate_alloc(s, SD_INTEGRATOR_HEUN, 0.1, 0.4, &err);
        while (in->cells->rebuilds == 1 && s->step < 600) {
            assert_int_equal(sd_integrate_forces(in, s, &d, 0, &err), SD_OK);
            assert_int_equal(sd_integrate_advance(in, s, &d, &err), SD_OK);
        }
        rebuild_step = s->step;
        sd_integrate_free(in);
        sd_state_free(s);
    }
    print_message("first list rebuild before step %llu\n",
                  (unsigned long long)rebuild_step);
    assert_true(rebuild_step > 1 && rebuild_step < 600);
    stop_and_resume(rebuild_step, "stop_rebuild");
}

/* Rewrite the checkpoint of folder OUT as format 1 would have written it:
 * version 1, the parameter hash and the checksum from the old basis. */
static void make_format_1(const char *out, const struct sd_params *p,
                          int old_hash)
{
    char path[600];
    size_t len, pos = 20;
    unsigned char *b;
    uint32_t version = 1, nf, k;
    uint64_t h = old_hash ? sd_params_hash_v1(p) : sd_params_hash(p);
    FILE *fp;
    snprintf(path, sizeof path, "%s/%s/checkpoint.bin", sd_test_base, out);
    b = (unsigned char *)sd_test_slurp(path, &len);
    assert_non_null(b);
    memcpy(b + 8, &version, 4);
    memcpy(&nf, b + 16, 4);
    for (k = 0; k < nf; k++) {
        uint64_t count;
        memcpy(&count, b + pos + 28, 8);
        if (strcmp((const char *)b + pos, "params_hash") == 0)
            memcpy(b + pos + 36, &h, 8);
        pos += 36 + 8 * (size_t)count;
    }
    assert_true(pos == len - 8);
    h = sd_checkpoint_fnv1a_v1(b, len - 8);
    memcpy(b + len - 8, &h, 8);
    fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_true(fwrite(b, 1, len, fp) == len);
    fclose(fp);
    free(b);
}

/* A run stopped while checkpoints were format 1 resumes to the same bytes
 * of series.csv, final.xyz and summary.txt (its later checkpoints are
 * format 2); a format 1 checkpoint with the new parameter hash is
 * refused as belonging to other parameters. */
static void test_run_resumes_a_format_1_checkpoint(void **state)
{
    struct sd_params p;
    struct sd_run_control ctl;
    struct sd_run_result res;
    struct sd_error err;
    char dir[600];
    (void)state;
    ensure_baseline();
    memset(&ctl, 0, sizeof ctl);
    ctl.stop_at = 333;
    params_for(&p, "v1");
    assert_int_equal(sd_run_start(&p, &ctl, &res, &err), SD_CONTINUE);
    make_format_1("v1", &p, 1);
    sd_params_free(&p);
    ctl.stop_at = 0;
    snprintf(dir, sizeof dir, "%s/v1", sd_test_base);
    assert_int_equal(sd_run_resume(dir, &ctl, &res, &err), SD_OK);
    sd_test_assert_same_file("a", "v1", "series.csv");
    sd_test_assert_same_file("a", "v1", "final.xyz");
    sd_test_assert_same_file("a", "v1", "summary.txt");
    sd_test_assert_same_file("a", "v1", "checkpoint.bin");
    ctl.stop_at = 333;
    params_for(&p, "v1bad");
    assert_int_equal(sd_run_start(&p, &ctl, &res, &err), SD_CONTINUE);
    make_format_1("v1bad", &p, 0);
    sd_params_free(&p);
    ctl.stop_at = 0;
    snprintf(dir, sizeof dir, "%s/v1bad", sd_test_base);
    assert_int_equal(sd_run_resume(dir, &ctl, &res, &err), SD_EFORMAT);
    assert_non_null(strstr(err.msg, "does not belong to"));
}

static void test_run_resolved_params_reproduce_the_run(void **state)
{
    struct sd_params p;
    struct sd_run_control ctl;
    struct sd_run_result res;
    struct sd_error err;
    char path[600], arg[700];
    (void)state;
    ensure_baseline();
    memset(&ctl, 0, sizeof ctl);
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    snprintf(path, sizeof path, "%s/a/params.ini", sd_test_base);
    assert_int_equal(sd_params_read_file(&p, path, &err), SD_OK);
    snprintf(arg, sizeof arg, "out=%s/again", sd_test_base);
    assert_int_equal(sd_params_set_arg(&p, arg, &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, SD_PARAMS_RUN, path, &err), SD_OK);
    assert_int_equal(sd_run_start(&p, &ctl, &res, &err), SD_OK);
    sd_test_assert_same_file("a", "again", "series.csv");
    sd_test_assert_same_file("a", "again", "final.xyz");
    sd_params_free(&p);
}

static void test_run_refuses_existing_folder_and_unstable_dt(void **state)
{
    struct sd_params p;
    struct sd_run_control ctl;
    struct sd_run_result res;
    struct sd_error err;
    char path[600];
    char *series;
    (void)state;
    memset(&ctl, 0, sizeof ctl);
    params_for(&p, "exists");
    snprintf(path, sizeof path, "%s/exists", sd_test_base);
    mkdir(path, 0777);
    assert_int_equal(sd_run_start(&p, &ctl, &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "exists: use --force"));
    sd_params_free(&p);
    /* dt above 2/lambda_max: refused before the first row. */
    params_for(&p, "unstable");
    assert_int_equal(sd_params_set_arg(&p, "dt=2.5", &err), SD_OK);
    assert_int_equal(sd_run_start(&p, &ctl, &res, &err), SD_EBOUND);
    assert_non_null(strstr(err.msg, "above the stability limit"));
    assert_non_null(strstr(err.msg, "use a smaller dt"));
    snprintf(path, sizeof path, "%s/unstable/series.csv", sd_test_base);
    series = sd_test_slurp(path, NULL);
    assert_non_null(series);
    /* No data row: the file is empty or holds the header alone. */
    {
        size_t lines = 0;
        const char *c;
        for (c = series; *c; c++)
            lines += *c == '\n';
        assert_true(lines <= 1);
    }
    free(series);
    sd_params_free(&p);
    /* More steps than a run can make: refused, not wrapped around. */
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "scene=ss", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "time=1e15", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "dt=1e-10", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "out=long", &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, SD_PARAMS_RUN, "test", &err),
                     SD_OK);
    assert_int_equal(sd_run_start(&p, &ctl, &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "needs more than 1e+15 steps"));
    sd_params_free(&p);
}

/* The largest drift score of a run's averages, and whether the run
 * reported a drift. */
static double max_drift(const struct sd_run_result *res, const char **name)
{
    double z = 0.0;
    int k;
    for (k = 0; k < res->navg; k++)
        if (res->avg_drift[k] > z) {
            z = res->avg_drift[k];
            *name = res->avg_name[k];
        }
    return z;
}

/* A transient that ends inside the stress overshoot (SS from a fresh
 * packing, averaging from strain 0.01) and a relaxing solid (SRF-CSF at
 * f = 2e-4, far below f_c) are reported as drifting; the scene's own
 * control variable (f in CSF, vpar in CPV) is held, with no drift score
 * and no error of its own. Measured: the SS run scores 40 (energy per
 * disk), the CSF run 19 (sigma); the stationary demo scene stays below 4
 * (docs/run.md). */
static void test_run_drift_warns_of_overshoot_and_relaxation(void **state)
{
    static const char *const ss[] = {
        "scene=ss",   "n=128",          "phi=0.9137",
        "seed=3",     "gdot=3.7e-3",    "dt=0.1",
        "strain=0.3", "transient=0.01", "sample_every=5"};
    static const char *const csf[] = {
        "scene=srf-csf", "n=128",    "phi=0.925",    "seed=3",        "f=2e-4",
        "dt=0.1",        "time=400", "transient=10", "sample_every=5"};
    static const char *const cpv[] = {
        "scene=srf-cpv", "n=128",  "phi=0.925", "seed=3",
        "vpar=1e-3",     "dt=0.1", "time=100",  "sample_every=5"};
    struct sd_run_result res;
    const char *name = "";
    double z;
    int k, seen = 0;
    (void)state;
    assert_int_equal(sd_test_run_words(ss, 9, "overshoot", 0, &res), SD_OK);
    z = max_drift(&res, &name);
    print_message("ss, transient 0.01: drift %.3g (%s)\n", z, name);
    assert_true(z > SD_RUN_DRIFT_Z && res.avg_drifts);
    assert_int_equal(sd_test_run_words(csf, 9, "relaxing", 0, &res), SD_OK);
    z = max_drift(&res, &name);
    print_message("csf, f = 2e-4: drift %.3g (%s)\n", z, name);
    assert_true(z > SD_RUN_DRIFT_Z && res.avg_drifts);
    for (k = 0; k < res.navg; k++)
        if (strcmp(res.avg_name[k], "f[eps/r0]") == 0) {
            assert_true(res.avg_fixed[k] && isnan(res.avg_drift[k]));
            seen++;
        }
    assert_int_equal(sd_test_run_words(cpv, 8, "held", 0, &res), SD_OK);
    for (k = 0; k < res.navg; k++)
        if (strcmp(res.avg_name[k], "vpar[r0/t0]") == 0) {
            assert_true(res.avg_fixed[k]);
            seen++;
        } else if (strcmp(res.avg_name[k], "f[eps/r0]") == 0) {
            assert_false(res.avg_fixed[k]);
        }
    assert_int_equal(seen, 2);
    /* N, L, phi and p0 of the state, for the summary. */
    assert_true(res.N == 128 && res.L > 0.0 && res.p0 > 0.0);
    sd_assert_close(res.phi, 0.925, 1e-12, 0);
}

/* The sign convention of the stress: sigma = -P_xy is positive for
 * gdot > 0 and negative for gdot < 0 (docs/integrate.md), by many
 * standard errors, from the same packing. */
static void test_run_shear_stress_has_the_sign_of_gdot(void **state)
{
    const char *w[] = {"scene=ss",   "n=128",         "phi=0.9137",
                       "seed=8",     "gdot=3.7e-3",   "dt=0.1",
                       "strain=0.4", "transient=0.1", "sample_every=5"};
    struct sd_run_result res;
    int sign, k;
    (void)state;
    for (sign = 1; sign >= -1; sign -= 2) {
        double sigma = (double)NAN, e = 0.0;
        w[4] = sign > 0 ? "gdot=3.7e-3" : "gdot=-3.7e-3";
        assert_int_equal(
            sd_test_run_words(w, 9, sign > 0 ? "pos" : "neg", 0, &res), SD_OK);
        for (k = 0; k < res.navg; k++)
            if (strcmp(res.avg_name[k], "sigma[eps/r0^2]") == 0) {
                sigma = res.avg_mean[k];
                e = res.avg_err[k];
            }
        print_message("gdot %+g: sigma %.4g +- %.2g\n", sign * 3.7e-3, sigma,
                      e);
        assert_true(sign * sigma > 10.0 * e);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_run_two_runs_give_identical_bytes),
        cmocka_unit_test(test_run_restart_at_any_step_is_bitwise),
        cmocka_unit_test(test_run_resolved_params_reproduce_the_run),
        cmocka_unit_test(test_run_resumes_a_format_1_checkpoint),
        cmocka_unit_test(test_run_refuses_existing_folder_and_unstable_dt),
        cmocka_unit_test(test_run_drift_warns_of_overshoot_and_relaxation),
        cmocka_unit_test(test_run_shear_stress_has_the_sign_of_gdot),
    };
    return cmocka_run_group_tests_name("run", tests, setup,
                                       sd_test_base_teardown);
}
