/* fc-sweep: the yield force of SRF-CSF by a quasi-static sweep. */
#include "testlib.h"

#include "softdisk/sweep.h"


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
    assert_int_equal(sd_params_validate(p, SD_PARAMS_SWEEP, "test", &err), SD_OK);
}

static void test_sweep_finds_the_largest_stagnating_force(void **state)
{
    /* Two seeds at N = 64: every f up to f_c stagnated, f_c + df flowed,
     * and sweep.csv has one row per relaxation. */
    const char *w[] = {"scene=srf-csf", "n=64", "phi=0.925", "time=3000",
                       "stop_speed=1e-5", "df=1e-3", "seeds=3,4"};
    struct sd_params p;
    struct sd_run_control ctl;
    struct sd_sweep_result res;
    struct sd_error err;
    char path[600], *csv, *line, *save = NULL;
    size_t rows = 0, k;
    (void)state;
    memset(&ctl, 0, sizeof ctl);
    params(&p, w, 7, "sweep");
    assert_int_equal(sd_sweep_run(&p, &ctl, &res, &err), SD_OK);
    assert_int_equal(res.n, 2);
    for (k = 0; k < res.n; k++) {
        print_message("seed %llu: f_c = %g (f_c/p0 %.3g), flows at %g\n",
                      (unsigned long long)res.seed[k], res.fc[k],
                      res.fc[k] / res.p0[k], res.f_flow[k]);
        assert_true(res.fc[k] > 0.0);
        sd_assert_close(res.f_flow[k], res.fc[k] + 1e-3, 1e-12, 0);
    }
    snprintf(path, sizeof path, "%s/sweep/sweep.csv", sd_test_base);
    csv = sd_test_slurp(path, NULL);
    assert_non_null(csv);
    for (line = strtok_r(csv, "\n", &save); line != NULL;
         line = strtok_r(NULL, "\n", &save)) {
        unsigned long N;
        unsigned long long seed;
        double f, fp, t, v;
        int stag;
        if (line[0] == 'N')
            continue;
        assert_int_equal(sscanf(line, "%lu,%llu,%lf,%lf,%d,%lf,%lf", &N,
                                &seed, &f, &fp, &stag, &t, &v),
                         7);
        k = seed == 3 ? 0 : 1;
        /* Stagnated rows are at or below f_c; flowing ones above it. */
        if (stag)
            assert_true(f <= res.fc[k] * (1 + 1e-12));
        else
            assert_true(f > res.fc[k]);
        rows++;
    }
    assert_int_equal(rows, res.runs);
    free(csv);
    sd_params_free(&p);
}

static void test_sweep_refuses_other_scenes(void **state)
{
    const char *w[] = {"scene=ss", "n=64", "time=10"};
    struct sd_params p;
    struct sd_run_control ctl;
    struct sd_sweep_result res;
    struct sd_error err;
    size_t k;
    (void)state;
    memset(&ctl, 0, sizeof ctl);
    /* Refused by the validation of a sweep's parameters, and by the sweep
     * itself for a caller that skips it. */
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    for (k = 0; k < 3; k++)
        assert_int_equal(sd_params_set_arg(&p, w[k], &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "out=nope", &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, SD_PARAMS_SWEEP, "t.ini", &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "command line: fc-sweep needs scene = "
                                    "srf-csf (scene = ss)"));
    assert_int_equal(sd_sweep_run(&p, &ctl, &res, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "needs scene = srf-csf, stop_speed > 0"));
    sd_params_free(&p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sweep_finds_the_largest_stagnating_force),
        cmocka_unit_test(test_sweep_refuses_other_scenes),
    };
    return cmocka_run_group_tests_name("sweep", tests, sd_test_base_setup, sd_test_base_teardown);
}
