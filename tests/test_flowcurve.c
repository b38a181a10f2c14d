/* flowcurve: rate lists, one run per rate from one packing, skipping and
 * resuming on a second invocation, and output independent of the number
 * of processes. */
#include "testlib.h"

#include "softdisk/flowcurve.h"
#include "softdisk/run.h"

#include <sys/stat.h>

struct bad_rates {
    const char *text;
    const char *message; /* expected part of the error */
};

static void test_flowcurve_rates_bad_lists_name_the_token(void **state)
{
    static const struct bad_rates bad[] = {
        {"", "rates is empty"},
        {"1e-3,,2e-3", "an empty token at position 2"},
        {"1e-3,", "an empty token at position 2"},
        {"1e-3,abc", "'abc' is not a finite number"},
        {"1e-3,2e-3x", "'2e-3x' is not a finite number"},
        {"1e-3,-2e-3", "'-2e-3' is not > 0"},
        {"0,1e-3", "'0' is not > 0"},
        {"1e-3,inf", "'inf' is not a finite number"},
        {"1e-3,nan", "'nan' is not a finite number"},
        {"1e-3,0.001", "'0.001' is given twice"},
    };
    double r[8];
    size_t n, k;
    struct sd_error err;
    (void)state;
    for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        sd_error_clear(&err);
        assert_int_equal(
            sd_flowcurve_parse_rates(bad[k].text, "x.ini:4", r, 8, &n, &err),
            SD_EINVAL);
        if (strstr(err.msg, bad[k].message) == NULL ||
            strstr(err.msg, "x.ini:4") == NULL) {
            print_error("rates '%s': '%s' lacks '%s' or the source\n",
                        bad[k].text, err.msg, bad[k].message);
            fail();
        }
    }
    assert_int_equal(sd_flowcurve_parse_rates("1,2,3", "cl", r, 2, &n, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "more than 2 rates"));
    assert_int_equal(
        sd_flowcurve_parse_rates("3.7e-4,1e-3,0.0215", "cl", r, 8, &n, &err),
        SD_OK);
    assert_int_equal(n, 3);
    assert_true(r[0] == 3.7e-4 && r[1] == 1e-3 && r[2] == 0.0215);
    assert_string_equal(sd_flowcurve_rate_key("ss"), "gdot");
    assert_string_equal(sd_flowcurve_rate_key("srf-cpv"), "vpar");
    assert_string_equal(sd_flowcurve_rate_key("srf-csf"), "f");
}

/* A small SS flow curve: N = 64, short runs, four rates. */
static const char *const ss_words[] = {
    "scene=ss", "n=64",           "phi=0.9137",
    "seed=5",   "strain=0.4",     "transient=0.1",
    "dt=0.1",   "sample_every=5", "rates=3.7e-3,1e-3,0.0215,6.1e-3"};
#define SS_NWORDS (sizeof ss_words / sizeof ss_words[0])

static void params(struct sd_params *p, const char *out)
{
    struct sd_error err;
    char arg[600];
    size_t k;
    assert_int_equal(sd_params_init(p, &err), SD_OK);
    for (k = 0; k < SS_NWORDS; k++)
        assert_int_equal(sd_params_set_arg(p, ss_words[k], &err), SD_OK);
    snprintf(arg, sizeof arg, "out=%s/%s", sd_test_base, out);
    assert_int_equal(sd_params_set_arg(p, arg, &err), SD_OK);
    assert_int_equal(sd_params_validate(p, SD_PARAMS_FLOWCURVE, "test", &err),
                     SD_OK);
}

static enum sd_status flowcurve(const char *out, size_t jobs,
                                struct sd_flowcurve_result *res,
                                struct sd_error *err)
{
    struct sd_params p;
    struct sd_flowcurve_control ctl;
    enum sd_status st;
    memset(&ctl, 0, sizeof ctl);
    ctl.jobs = jobs;
    params(&p, out);
    st = sd_flowcurve_run(&p, &ctl, res, err);
    sd_params_free(&p);
    return st;
}

static char *slurp_in(const char *out, const char *name)
{
    char path[800];
    snprintf(path, sizeof path, "%s/%s/%s", sd_test_base, out, name);
    return sd_test_slurp(path, NULL);
}

static void mtime_of(const char *out, const char *name, struct timespec *t)
{
    char path[800];
    struct stat sb;
    snprintf(path, sizeof path, "%s/%s/%s", sd_test_base, out, name);
    assert_int_equal(stat(path, &sb), 0);
    *t = sb.st_mtim;
}

static void test_flowcurve_ss_rows_then_skips_finished_rates(void **state)
{
    struct sd_flowcurve_result res;
    struct sd_error err;
    /* The files of each rate's run folder, and their times. */
    static const char *const dirs[4] = {"rate-0.0037", "rate-0.001",
                                        "rate-0.0215", "rate-0.0061"};
    static const char *const files[6] = {"params.ini",  "initial.xyz",
                                         "series.csv",  "final.xyz",
                                         "summary.txt", "checkpoint.bin"};
    struct timespec before[4][6], after[4][6];
    char name[64];
    size_t j;
    static const double rates[4] = {3.7e-3, 1e-3, 0.0215, 6.1e-3};
    char *csv, *line, *save = NULL, *again;
    size_t rows = 0, k;
    (void)state;
    assert_int_equal(flowcurve("fc", 1, &res, &err), SD_OK);
    assert_int_equal(res.n, 4);
    assert_int_equal(res.ran, 4);
    assert_int_equal(res.skipped, 0);
    csv = slurp_in("fc", "flowcurve.csv");
    assert_non_null(csv);
    for (line = strtok_r(csv, "\n", &save); line != NULL;
         line = strtok_r(NULL, "\n", &save)) {
        double rate, s, se, dv, dve, sg, sge, gv;
        unsigned long n;
        if (line[0] == '#')
            continue;
        if (rows == 0 && strncmp(line, "gdot[1/t0],", 11) == 0) {
            assert_string_equal(line, "gdot[1/t0],sigma[eps/r0^2],"
                                      "sigma_err[eps/r0^2],samples,"
                                      "rms_nonaffine_speed[r0/t0],"
                                      "rms_nonaffine_speed_err[r0/t0],"
                                      "sigma_over_G0,sigma_err_over_G0,"
                                      "gdot_r0_over_V_s");
            continue;
        }
        assert_int_equal(sscanf(line, "%lf,%lf,%lf,%lu,%lf,%lf,%lf,%lf,%lf",
                                &rate, &s, &se, &n, &dv, &dve, &sg, &sge, &gv),
                         9);
        /* The scaled columns: sigma/G0 and gdot r0/V_s of the packing. */
        assert_true(res.G0 > 0.0 && isfinite(res.V_s));
        sd_assert_close(sg, s / res.G0, 1e-15, 0);
        sd_assert_close(sge, se / res.G0, 1e-15, 0);
        sd_assert_close(gv, rate / res.V_s, 1e-15, 0);
        {
            /* V_s^2 = G0 / rho, rho = N / L^2 (physics.md §5). */
            const double L = sd_box_side_mixture(64, 0.9137);
            sd_assert_close(res.V_s * res.V_s, res.G0 * L * L / 64.0, 1e-12, 0);
        }
        assert_true(rows < 4);
        /* In the given order, each from its own run. */
        assert_true(rate == rates[rows]);
        assert_true(s > 0.0 && se > 0.0 && dv > 0.0 && dve > 0.0);
        sd_assert_close(s, res.pt[rows].s, 1e-15, 0);
        {
            /* Rows every 5 steps from the first after the transient
             * (strain 0.1) to the last step (strain 0.4). */
            struct sd_params q;
            uint64_t last, first;
            params(&q, "fc");
            q.gdot = rate;
            last = sd_params_steps(&q);
            first = sd_params_transient_steps(&q);
            assert_int_equal(n, last / 5 - (first + 4) / 5 + 1);
            sd_params_free(&q);
        }
        rows++;
    }
    assert_int_equal(rows, 4);
    free(csv);
    /* Every rate started from the one packing. */
    for (k = 1; k < 4; k++) {
        char a[300];
        snprintf(a, sizeof a, "fc/rate-%.10g", rates[k]);
        sd_test_assert_same_file("fc/rate-0.0037", a, "initial.xyz");
    }
    /* The stress grows with the rate. */
    assert_true(res.pt[1].s < res.pt[0].s && res.pt[0].s < res.pt[3].s &&
                res.pt[3].s < res.pt[2].s);
    for (k = 0; k < 4; k++)
        for (j = 0; j < 6; j++) {
            snprintf(name, sizeof name, "%s/%s", dirs[k], files[j]);
            mtime_of("fc", name, &before[k][j]);
        }
    csv = slurp_in("fc", "flowcurve.csv");
    /* A second invocation runs nothing and changes no run file. */
    assert_int_equal(flowcurve("fc", 2, &res, &err), SD_OK);
    assert_int_equal(res.skipped, 4);
    assert_int_equal(res.ran + res.resumed, 0);
    for (k = 0; k < 4; k++) {
        for (j = 0; j < 6; j++) {
            snprintf(name, sizeof name, "%s/%s", dirs[k], files[j]);
            mtime_of("fc", name, &after[k][j]);
            if (before[k][j].tv_sec != after[k][j].tv_sec ||
                before[k][j].tv_nsec != after[k][j].tv_nsec)
                fail_msg("fc/%s changed in the second invocation", name);
        }
        assert_int_equal(res.pt[k].status, 2);
    }
    again = slurp_in("fc", "flowcurve.csv");
    assert_string_equal(csv, again);
    free(csv);
    free(again);
}

static void test_flowcurve_resumes_an_unfinished_rate_bitwise(void **state)
{
    struct sd_flowcurve_result res;
    struct sd_error err;
    struct sd_params q;
    struct sd_run_control ctl;
    struct sd_run_result rr;
    char path[800], *csv, *again, *series, *series2;
    (void)state;
    assert_int_equal(flowcurve("fr", 2, &res, &err), SD_OK);
    csv = slurp_in("fr", "flowcurve.csv");
    series = slurp_in("fr", "rate-0.001/series.csv");
    /* Leave rate 1e-3 stopped at step 333 of its own parameters. */
    snprintf(path, sizeof path, "%s/fr/rate-0.001/params.ini", sd_test_base);
    assert_int_equal(sd_params_init(&q, &err), SD_OK);
    assert_int_equal(sd_params_read_file(&q, path, &err), SD_OK);
    memset(&ctl, 0, sizeof ctl);
    ctl.force = 1;
    ctl.stop_at = 333;
    assert_int_equal(sd_run_start(&q, &ctl, &rr, &err), SD_CONTINUE);
    sd_params_free(&q);
    assert_int_equal(flowcurve("fr", 2, &res, &err), SD_OK);
    assert_int_equal(res.resumed, 1);
    assert_int_equal(res.skipped, 3);
    assert_int_equal(res.pt[1].status, 1);
    again = slurp_in("fr", "flowcurve.csv");
    series2 = slurp_in("fr", "rate-0.001/series.csv");
    assert_string_equal(csv, again);
    assert_string_equal(series, series2);
    free(csv);
    free(again);
    free(series);
    free(series2);
}

static void test_flowcurve_one_or_two_processes_same_bytes(void **state)
{
    struct sd_flowcurve_result res;
    struct sd_error err;
    char *a, *b;
    (void)state;
    assert_int_equal(flowcurve("j1", 1, &res, &err), SD_OK);
    assert_int_equal(flowcurve("j2", 2, &res, &err), SD_OK);
    a = slurp_in("j1", "flowcurve.csv");
    b = slurp_in("j2", "flowcurve.csv");
    assert_non_null(a);
    assert_non_null(b);
    assert_string_equal(a, b);
    free(a);
    free(b);
    sd_test_assert_same_file("j1", "j2", "rate-0.0215/series.csv");
    sd_test_assert_same_file("j1", "j2", "rate-0.001/final.xyz");
    sd_test_assert_same_file("j1", "j2", "packing.xyz");
    a = slurp_in("j1", "fit.txt");
    b = slurp_in("j2", "fit.txt");
    assert_string_equal(a, b);
    free(a);
    free(b);
}

static void test_flowcurve_refuses_other_parameters_and_wrong_keys(void **state)
{
    struct sd_params p;
    struct sd_flowcurve_control ctl;
    struct sd_flowcurve_result res;
    struct sd_error err;
    (void)state;
    memset(&ctl, 0, sizeof ctl);
    ctl.jobs = 2;
    assert_int_equal(flowcurve("fo", 2, &res, &err), SD_OK);
    /* The same folder with another strain: refused, naming params.ini. */
    params(&p, "fo");
    p.strain = 0.5;
    assert_int_equal(sd_flowcurve_run(&p, &ctl, &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "params.ini holds other parameters"));
    /* A key of the other scene family. */
    assert_int_equal(sd_params_set_arg(&p, "f_c=0.01", &err), SD_OK);
    assert_int_equal(sd_flowcurve_run(&p, &ctl, &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "f_c is not for scene ss"));
    sd_params_free(&p);
    /* The rate key itself. */
    params(&p, "fo2");
    assert_int_equal(sd_params_set_arg(&p, "gdot=1e-3", &err), SD_OK);
    assert_int_equal(sd_flowcurve_run(&p, &ctl, &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "gdot = 0.001 is set"));
    sd_params_free(&p);
}

static void test_flowcurve_writes_table_fit_and_plot_script(void **state)
{
    struct sd_params p;
    struct sd_flowcurve_control ctl;
    struct sd_flowcurve_result res;
    struct sd_error err;
    char *csv, *fit;
    char log_path[700];
    FILE *log;
    struct stat sb;
    (void)state;
    snprintf(log_path, sizeof log_path, "%s/log", sd_test_base);
    log = fopen(log_path, "w");
    assert_non_null(log);
    memset(&ctl, 0, sizeof ctl);
    ctl.jobs = 2;
    ctl.plot = 1;
    ctl.log = log;
    params(&p, "ng");
    assert_int_equal(sd_flowcurve_run(&p, &ctl, &res, &err), SD_OK);
    sd_params_free(&p);
    fclose(log);
    /* The library starts no program: the script and its PNGs are in
     * res.plot for the caller's gnuplot, and no PNG is made. */
    assert_int_equal(res.plots, 0);
    assert_int_equal(res.plot.ready, 1);
    assert_int_equal(res.plot.npng, 2);
    assert_int_equal(res.plot.nkeep, 2);
    assert_non_null(strstr(res.plot.script, "ng/flowcurve.gp"));
    assert_non_null(strstr(res.plot.png[1], "ng/hb.png"));
    csv = slurp_in("ng", "flowcurve.csv");
    fit = slurp_in("ng", "fit.txt");
    assert_non_null(csv);
    assert_non_null(fit);
    assert_non_null(strstr(fit, "hb_beta"));
    /* Four rates, three free parameters: no bootstrap error, and why;
     * one degree of freedom, said next to the numbers. */
    assert_non_null(strstr(fit, "(cov) +- "));
    assert_non_null(strstr(fit, " (cov*sqrt(chi2/dof)) +- n/a (bootstrap)"));
    assert_non_null(strstr(fit, "hb_bootstrap_ok "));
    assert_non_null(strstr(fit, " of 200 (n/a: 4 points, 3 free parameters: "
                                "a resample cannot differ from the data)"));
    assert_non_null(strstr(fit, "hb_warning Herschel-Bulkley fit: 1 degree "
                                "of freedom (fewer than 2)"));
    assert_int_equal(res.hb.boot, SD_FIT_BOOT_NO_FREEDOM);
    assert_true(res.hb.flags & SD_FIT_DOUBT_DOF);
    {
        /* The same on stdout, each warning on the line after its number. */
        char out_path[700], *text, *beta, *warn;
        FILE *fp;
        snprintf(out_path, sizeof out_path, "%s/stdout", sd_test_base);
        fp = fopen(out_path, "w");
        assert_non_null(fp);
        params(&p, "ng");
        sd_flowcurve_print(fp, &p, &res);
        sd_params_free(&p);
        fclose(fp);
        text = sd_test_slurp(out_path, NULL);
        beta = strstr(text, "\nbeta = ");
        assert_non_null(beta);
        assert_non_null(strstr(beta, "(cov*sqrt(chi2/dof)) +- n/a "
                                     "(bootstrap)\n"));
        warn = strstr(text, "\nchi2/dof = ");
        assert_non_null(warn);
        assert_true(strncmp(strchr(warn + 1, '\n'),
                            "\nwarning Herschel-Bulkley fit: 1 degree",
                            39) == 0);
        assert_non_null(strstr(text, "\nbootstrap_ok "));
        free(text);
    }
    {
        /* The plot script: error bars on the HB plot, units and plain
         * numbers on the log axes, the doubt in the titles. */
        char *gp = slurp_in("ng", "flowcurve.gp");
        const char *hb;
        assert_non_null(gp);
        hb = strstr(gp, "hb.png");
        assert_non_null(hb);
        assert_non_null(strstr(gp, "set format x '%g'"));
        assert_non_null(strstr(hb, "set format y '%g'"));
        assert_non_null(strstr(hb, "with xerrorbars"));
        assert_non_null(strstr(hb, "set xlabel 'sigma - sigma_c [eps/r0^2]'"));
        assert_non_null(strstr(hb, "DOUBTFUL FIT: "));
        assert_non_null(strstr(gp, "with yerrorbars"));
        assert_true(strstr(gp, "DOUBTFUL FIT: ") < hb);
        free(gp);
    }
    snprintf(log_path, sizeof log_path, "%s/ng/flowcurve.png", sd_test_base);
    assert_int_not_equal(stat(log_path, &sb), 0);
    free(csv);
    free(fit);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_flowcurve_rates_bad_lists_name_the_token),
        cmocka_unit_test_setup_teardown(
            test_flowcurve_ss_rows_then_skips_finished_rates,
            sd_test_base_setup, sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(
            test_flowcurve_resumes_an_unfinished_rate_bitwise,
            sd_test_base_setup, sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(
            test_flowcurve_one_or_two_processes_same_bytes, sd_test_base_setup,
            sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(
            test_flowcurve_refuses_other_parameters_and_wrong_keys,
            sd_test_base_setup, sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(
            test_flowcurve_writes_table_fit_and_plot_script, sd_test_base_setup,
            sd_test_base_teardown),
    };
    return cmocka_run_group_tests_name("flowcurve", tests, NULL, NULL);
}
