/* Parameter files: every error names file:line, key and allowed values. */
#include "testlib.h"

#include "softdisk/params.h"
#include "softdisk/run.h"

static const char *tmpfile_with(const char *dir, const char *text)
{
    static char path[512];
    FILE *fp;
    snprintf(path, sizeof path, "%s/p.ini", dir);
    fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
    return path;
}

static void test_params_defaults_file_and_overrides(void **state)
{
    const char *dir = sd_test_tmpdir();
    struct sd_params p;
    struct sd_error err;
    const char *path = tmpfile_with(dir, "# a scene\n"
                                         "scene = ss   # simple shear\n"
                                         "\n"
                                         "gdot = -3.7e-4\n"
                                         "strain=0.25\n"
                                         "integrator = euler\n"
                                         "out = run1\n");
    (void)state;
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    sd_assert_bits_equal(p.dt, 0.1);
    assert_true(p.n == 1024);
    assert_int_equal(sd_params_read_file(&p, path, &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "dt=0.085", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "out=run2", &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, path, &err), SD_OK);
    sd_assert_bits_equal(p.gdot, -3.7e-4);
    sd_assert_bits_equal(p.dt, 0.085);
    assert_string_equal(p.integrator, "euler");
    assert_string_equal(p.out, "run2");
    sd_params_free(&p);
    sd_test_rmdir(dir);
}

static void test_params_print_reads_back_to_the_same_hash(void **state)
{
    const char *dir = sd_test_tmpdir();
    struct sd_params p, q;
    struct sd_error err;
    char path[512];
    FILE *fp;
    (void)state;
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "scene=ss", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "phi=0.91370000000000007", &err),
                     SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "steps=123", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "out=x", &err), SD_OK);
    snprintf(path, sizeof path, "%s/params.ini", dir);
    fp = fopen(path, "w");
    sd_params_print(&p, fp);
    fclose(fp);
    assert_int_equal(sd_params_init(&q, &err), SD_OK);
    assert_int_equal(sd_params_read_file(&q, path, &err), SD_OK);
    assert_int_equal(sd_params_validate(&q, path, &err), SD_OK);
    assert_true(sd_params_hash(&p) == sd_params_hash(&q));
    sd_assert_bits_equal(q.phi, p.phi);
    /* The hash sees every key but out. */
    assert_int_equal(sd_params_set_arg(&q, "out=elsewhere", &err), SD_OK);
    assert_true(sd_params_hash(&p) == sd_params_hash(&q));
    assert_int_equal(sd_params_set_arg(&q, "dt=0.1000000000000001", &err),
                     SD_OK);
    assert_true(sd_params_hash(&p) != sd_params_hash(&q));
    sd_params_free(&p);
    sd_params_free(&q);
    sd_test_rmdir(dir);
}

struct bad {
    const char *text;
    const char *arg;
    const char *message;
};

static const struct bad bad_cases[] = {
    {"scene = ss\ngdott = 1\n", NULL, "p.ini:2: unknown key 'gdott' (known:"},
    {"scene = ss\ndt = 0.1\ndt = 0.2\n", NULL,
     "p.ini:3: duplicate key 'dt' (first set at line 2)"},
    {"dt = 0.1x\n", NULL, "p.ini:1: dt = '0.1x' is not a finite number "
                          "(allowed: (0, 10])"},
    {"dt = nan\n", NULL, "p.ini:1: dt = 'nan' is not a finite number"},
    {"phi = 1.2\n", NULL,
     "p.ini:1: phi = 1.2 is outside the allowed range (0, 1)"},
    {"phi = 0\n", NULL, "outside the allowed range (0, 1)"},
    {"n = -4\n", NULL, "p.ini:1: n = '-4' is not a whole number"},
    {"n = 1\n", NULL, "n = 1 is outside the allowed range [2, 1073741824]"},
    {"scene = shear\n", NULL, "p.ini:1: scene = 'shear' is not one of ss"},
    {"integrator = rk4\n", NULL, "is not one of euler|heun"},
    {"just words\n", NULL, "p.ini:1: 'just words' is not a 'key = value'"},
    {"gdot = 2\n", NULL, "gdot = 2 is outside the allowed range [-1, 1]"},
    {"scene = ss\n", "dt=0", "command line 'dt=0': dt = 0 is outside"},
    {"scene = ss\n", "bogus=1", "command line 'bogus=1': unknown key 'bogus'"},
    {"scene = ss\n", "noequals", "command line: 'noequals' is not key=value"},
};

static void test_params_errors_name_place_key_and_range(void **state)
{
    const char *dir = sd_test_tmpdir();
    size_t k;
    (void)state;
    for (k = 0; k < sizeof bad_cases / sizeof bad_cases[0]; k++) {
        struct sd_params p;
        struct sd_error err;
        const char *path = tmpfile_with(dir, bad_cases[k].text);
        enum sd_status st;
        sd_error_clear(&err);
        assert_int_equal(sd_params_init(&p, &err), SD_OK);
        st = sd_params_read_file(&p, path, &err);
        if (st == SD_OK && bad_cases[k].arg != NULL)
            st = sd_params_set_arg(&p, bad_cases[k].arg, &err);
        if (st != SD_EINVAL || strstr(err.msg, bad_cases[k].message) == NULL)
            fail_msg("case %zu: status %d, message '%s'; expected '%s'", k,
                     (int)st, err.msg, bad_cases[k].message);
        sd_params_free(&p);
    }
    sd_test_rmdir(dir);
}

static void test_params_validate_required_and_run_length(void **state)
{
    struct sd_params p;
    struct sd_error err;
    (void)state;
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, "s.ini", &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "s.ini: missing required key 'scene'"));
    assert_int_equal(sd_params_set_arg(&p, "scene=ss", &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, "s.ini", &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "missing required key 'out'"));
    assert_int_equal(sd_params_set_arg(&p, "out=o", &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, "s.ini", &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "exactly one run length"));
    assert_int_equal(sd_params_set_arg(&p, "steps=10", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "time=5", &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, "s.ini", &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "(2 given)"));
    sd_params_free(&p);
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "scene=ss", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "out=o", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "strain=1", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "gdot=0", &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, "s.ini", &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "needs gdot != 0"));
    assert_int_equal(sd_params_set_arg(&p, "gdot=1e-3", &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "given twice on the command line"));
    sd_params_free(&p);
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "scene=ss", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "out=o", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "steps=5", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "n=1023", &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, "s.ini", &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "n = 1023 must be even"));
    sd_params_free(&p);
}

/* travel = vpar t is the srf-cpv run length: steps = travel / (vpar dt),
 * the transient in the same unit; other scenes are refused. A file
 * without travel or snapshot_spacing hashes as before the keys existed:
 * 0x37ef02b0f146c4e7 is the hash of these five keys computed by the code
 * of commit 5990496 (a regression value from the older code). */
static void test_params_travel_run_length(void **state)
{
    (void)state;
    struct sd_params p;
    struct sd_error err;
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "scene=srf-cpv", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "out=o", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "vpar=1e-3", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "dt=0.5", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "time=10", &err), SD_OK);
    assert_true(sd_params_hash(&p) == 0x37ef02b0f146c4e7u);
    p.snapshot_spacing = 0.5;
    assert_true(sd_params_hash(&p) != 0x37ef02b0f146c4e7u);
    p.snapshot_spacing = 0.0;
    p.time = 0.0;
    assert_int_equal(sd_params_set_arg(&p, "travel=0.5", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "transient=0.1", &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, "s.ini", &err), SD_OK);
    assert_true(sd_run_steps(&p) == 1000u);
    assert_true(sd_run_transient_steps(&p) == 200u);
    /* Spacing 0.013 travel = 26 steps: the nearest multiple of
     * sample_every = 10 is 30; a tiny spacing is one interval. */
    assert_true(sd_run_snapshot_steps(&p) == 0u);
    assert_int_equal(sd_params_set_arg(&p, "snapshot_spacing=0.013", &err),
                     SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "sample_every=10", &err), SD_OK);
    assert_true(sd_run_snapshot_steps(&p) == 30u);
    p.snapshot_spacing = 1e-9;
    assert_true(sd_run_snapshot_steps(&p) == 10u);
    p.snapshot_every = 7;
    assert_int_equal(sd_params_validate(&p, "s.ini", &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "not both"));
    p.snapshot_every = 0;
    p.snapshot_spacing = 0.0;
    p.time = 10.0;
    p.transient = 0.0;
    assert_int_equal(sd_params_validate(&p, "s.ini", &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "(2 given)"));
    p.time = 0.0;
    p.travel = 0.0;
    sd_params_free(&p);
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "scene=ss", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "out=o", &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "travel=1", &err), SD_OK);
    assert_int_equal(sd_params_validate(&p, "s.ini", &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "travel (vpar t) is for scene = srf-cpv, "
                                    "not ss"));
    sd_params_free(&p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_params_defaults_file_and_overrides),
        cmocka_unit_test(test_params_print_reads_back_to_the_same_hash),
        cmocka_unit_test(test_params_errors_name_place_key_and_range),
        cmocka_unit_test(test_params_validate_required_and_run_length),
        cmocka_unit_test(test_params_travel_run_length),
    };
    return cmocka_run_group_tests_name("params", tests, NULL, NULL);
}
