/* softdisk compare (docs/crossval.md): each kind of result against
 * itself, against a copy differing by a known amount on either side of
 * the tolerance, and the refusals. */
#include "testlib.h"

#include "softdisk/compare.h"
#include "softdisk/io.h"

#include <sys/stat.h>

static void write_text(const char *name, const char *text)
{
    char path[700];
    sd_test_in_base(name, path, sizeof path);
    sd_test_write_file(path, text);
}

/* A summary of the format of docs/run.md with sigma = s +- e and vpar
 * held fixed at v. */
static void summary(const char *name, double s, double e, double v, int plat)
{
    char text[1024];
    snprintf(text, sizeof text,
             "# softdisk run summary\n"
             "# quantity[unit] mean stderr samples tau_int block_len plateau "
             "drift fixed\n"
             "sigma[eps/r0^2] %.17g %.17g 400 2.1 8 %d 0.5 0\n"
             "vpar[r0/t0] %.17g 1e-19 400 1 1 1 nan 1\n"
             "z 4.5 0.01 400 3 16 1 0.2 0\n"
             "steps 4000\nN 1024 disks\nL 57.3 r0\nphi 0.9\n",
             s, e, plat, v);
    write_text(name, text);
}

static struct sd_compare_result *compare(const char *a, const char *b,
                                         enum sd_status want)
{
    static struct sd_compare_result r;
    struct sd_compare_options o;
    struct sd_error err;
    char pa[700], pb[700];
    sd_compare_defaults(&o);
    assert_int_equal(sd_compare_paths(sd_test_in_base(a, pa, sizeof pa),
                                      sd_test_in_base(b, pb, sizeof pb), &o, &r,
                                      &err),
                     want);
    return &r;
}

static const struct sd_compare_row *row(const struct sd_compare_result *r,
                                        const char *name)
{
    size_t i;
    for (i = 0; i < r->n; i++)
        if (strcmp(r->row[i].name, name) == 0)
            return &r->row[i];
    fail_msg("no row %s", name);
    return NULL;
}

static void test_compare_summaries_by_z(void **state)
{
    const double e = 1e-5, joint = sqrt(2.0) * e;
    struct sd_compare_result *r;
    (void)state;
    summary("a-summary.txt", 1e-3, e, 0.01, 1);
    /* Itself: every quantity agrees with z = 0. */
    r = compare("a-summary.txt", "a-summary.txt", SD_OK);
    assert_int_equal(r->disagree, 0);
    assert_int_equal(r->n, 6); /* N, L, phi, sigma, vpar, z */
    assert_true(row(r, "sigma[eps/r0^2]")->z == 0.0);
    /* 10 joint standard errors apart: disagree, z = 10. */
    summary("b-summary.txt", 1e-3 + 10.0 * joint, e, 0.01, 1);
    r = compare("a-summary.txt", "b-summary.txt", SD_OK);
    assert_int_equal(r->disagree, 1);
    sd_assert_close(row(r, "sigma[eps/r0^2]")->z, 10.0, 1e-9, 0.0);
    assert_false(row(r, "sigma[eps/r0^2]")->agree);
    /* 2 apart: agree. */
    summary("c-summary.txt", 1e-3 - 2.0 * joint, e, 0.01, 1);
    r = compare("a-summary.txt", "c-summary.txt", SD_OK);
    assert_int_equal(r->disagree, 0);
    sd_assert_close(row(r, "sigma[eps/r0^2]")->z, -2.0, 1e-9, 0.0);
    /* A lower-bound error is flagged. */
    summary("d-summary.txt", 1e-3, e, 0.01, 0);
    r = compare("a-summary.txt", "d-summary.txt", SD_OK);
    assert_true(row(r, "sigma[eps/r0^2]")->lower);
    assert_false(row(r, "z")->lower);
}

static void test_compare_fixed_quantities_exactly(void **state)
{
    struct sd_compare_result *r;
    (void)state;
    summary("a-summary.txt", 1e-3, 1e-5, 0.01, 1);
    summary("b-summary.txt", 1e-3, 1e-5, 0.01 * (1.0 + 4e-13), 1);
    r = compare("a-summary.txt", "b-summary.txt", SD_OK);
    assert_int_equal(row(r, "vpar[r0/t0]")->kind, SD_COMPARE_EXACT);
    assert_true(row(r, "vpar[r0/t0]")->agree);
    /* 1e-9 relative is far beyond rounding, though its "z" against the
     * 1e-19 spread would be huge either way. */
    summary("c-summary.txt", 1e-3, 1e-5, 0.01 * (1.0 + 1e-9), 1);
    r = compare("a-summary.txt", "c-summary.txt", SD_OK);
    assert_false(row(r, "vpar[r0/t0]")->agree);
    assert_int_equal(r->disagree, 1);
}

static void test_compare_state_files_minimum_image(void **state)
{
    struct sd_state *s =
        sd_test_random_state(64, 0.8, SD_POTENTIAL_HARMONIC, 0, 5);
    struct sd_compare_result *r;
    struct sd_error err;
    char path[700];
    const double L = s->box.L;
    (void)state;
    assert_int_equal(
        sd_io_write_xyz(sd_test_in_base("a.xyz", path, sizeof path), s, &err),
        SD_OK);
    /* Disk 3 across the side of the box by 2e-13 L: the minimum-image
     * distance is tiny, the coordinates differ by L. */
    s->x[3] = 1e-13 * L;
    assert_int_equal(
        sd_io_write_xyz(sd_test_in_base("b.xyz", path, sizeof path), s, &err),
        SD_OK);
    s->x[3] = L - 1e-13 * L;
    assert_int_equal(
        sd_io_write_xyz(sd_test_in_base("c.xyz", path, sizeof path), s, &err),
        SD_OK);
    r = compare("b.xyz", "c.xyz", SD_OK);
    assert_int_equal(r->disagree, 0);
    assert_true(row(r, "max |r_B - r_A| (minimum image)[r0]")->diff <
                3e-13 * L);
    /* Moved by 1e-9 L: disagree, and the row says by how much. */
    s->x[3] = 1e-13 * L + 1e-9 * L;
    assert_int_equal(
        sd_io_write_xyz(sd_test_in_base("d.xyz", path, sizeof path), s, &err),
        SD_OK);
    r = compare("b.xyz", "d.xyz", SD_OK);
    assert_int_equal(r->disagree, 1);
    sd_assert_close(row(r, "max |r_B - r_A| (minimum image)[r0]")->diff,
                    1e-9 * L, 1e-3, 0.0);
    sd_state_free(s);
    /* Another N is another system. */
    s = sd_test_random_state(32, 0.8, SD_POTENTIAL_HARMONIC, 0, 5);
    assert_int_equal(
        sd_io_write_xyz(sd_test_in_base("e.xyz", path, sizeof path), s, &err),
        SD_OK);
    sd_state_free(s);
    (void)compare("a.xyz", "e.xyz", SD_EINVAL);
}

static void test_compare_ensemble_tables_and_series(void **state)
{
    const char *head = "# softdisk ensemble: scene ss\n"
                       "n,gdot[1/t0],packings,sigma[eps/r0^2],"
                       "sigma_se[eps/r0^2],sigma_block[eps/r0^2]\n";
    char text[1024];
    struct sd_compare_result *r;
    char path[700];
    (void)state;
    snprintf(text, sizeof text,
             "%s1024,0.001,8,0.0015,2e-05,1e-05\n"
             "1024,0.0001,1,0.0009,nan,3e-05\n",
             head);
    write_text("a.csv", text);
    /* Rows in another order, the second 4 block errors away. */
    snprintf(text, sizeof text,
             "%s1024,0.0001,1,%.17g,nan,3e-05\n"
             "1024,0.001,8,0.0015,2e-05,1e-05\n",
             head, 0.0009 + 4.0 * sqrt(2.0) * 3e-5);
    write_text("b.csv", text);
    /* A table is compared as ensemble.csv. */
    assert_int_equal(rename(sd_test_in_base("a.csv", path, sizeof path),
                            sd_test_in_base("ensemble.csv", text, sizeof text)),
                     0);
    assert_int_equal(mkdir(sd_test_in_base("B", path, sizeof path), 0777), 0);
    assert_int_equal(
        rename(sd_test_in_base("b.csv", path, sizeof path),
               sd_test_in_base("B/ensemble.csv", text, sizeof text)),
        0);
    r = compare("ensemble.csv", "B", SD_OK);
    assert_int_equal(r->n, 2);
    assert_int_equal(r->disagree, 1);
    assert_true(r->row[0].agree && !r->row[0].lower);
    assert_false(r->row[1].agree);
    assert_true(r->row[1].lower); /* one packing: block errors */
    sd_assert_close(r->row[1].z, 4.0, 1e-9, 0.0);
    /* Series: each column's mean and block error; a series against
     * itself agrees. */
    {
        FILE *fp;
        int k;
        assert_int_equal(mkdir(sd_test_in_base("S", path, sizeof path), 0777),
                         0);
        fp = fopen(sd_test_in_base("S/series.csv", path, sizeof path), "w");
        assert_non_null(fp);
        fprintf(fp, "step,t[t0],sigma[eps/r0^2],z\n");
        for (k = 0; k < 200; k++)
            fprintf(fp, "%d,%d,%.17g,%.17g\n", k, k, 1e-3 + 1e-5 * sin(k),
                    4.5 + 0.01 * cos(3 * k));
        fclose(fp);
    }
    r = compare("S/series.csv", "S/series.csv", SD_OK);
    assert_int_equal(r->n, 2);
    assert_int_equal(r->disagree, 0);
    /* Different kinds are refused. */
    (void)compare("S/series.csv", "B", SD_EINVAL);
}

/* The review's cases: NaN in both agrees as n/a; a fixed target of 0
 * agrees within its spread; tables of other rows or columns are refused,
 * never compared in part. */
static void test_compare_undefined_zero_and_mismatched_tables(void **state)
{
    const char *head = "n,gdot[1/t0],packings,sigma[eps/r0^2],"
                       "sigma_se[eps/r0^2],sigma_block[eps/r0^2]\n";
    char text[4096], path[700], p2[700];
    struct sd_compare_result *r;
    size_t used;
    int k;
    (void)state;
    write_text("a-summary.txt", "p_over_p0 nan nan 400 1 1 1 nan 0\n"
                                "vpar[r0/t0] 1e-18 1e-18 400 1 1 1 nan 1\n");
    write_text("b-summary.txt", "p_over_p0 nan nan 400 1 1 1 nan 0\n"
                                "vpar[r0/t0] -1e-18 1e-18 400 1 1 1 nan 1\n");
    r = compare("a-summary.txt", "b-summary.txt", SD_OK);
    assert_int_equal(r->disagree, 0);
    assert_true(row(r, "p_over_p0")->na);
    assert_true(row(r, "vpar[r0/t0]")->agree);
    write_text("c-summary.txt", "p_over_p0 nan nan 400 1 1 1 nan 0\n"
                                "vpar[r0/t0] 1e-3 1e-18 400 1 1 1 nan 1\n");
    r = compare("a-summary.txt", "c-summary.txt", SD_OK);
    assert_false(row(r, "vpar[r0/t0]")->agree);
    /* B with a row more than A: refused both ways. */
    assert_int_equal(mkdir(sd_test_in_base("A", path, sizeof path), 0777), 0);
    assert_int_equal(mkdir(sd_test_in_base("B", path, sizeof path), 0777), 0);
    snprintf(text, sizeof text, "%s1024,0.001,8,0.0015,2e-05,1e-05\n", head);
    write_text("A/ensemble.csv", text);
    snprintf(text, sizeof text,
             "%s1024,0.001,8,0.0015,2e-05,1e-05\n"
             "1024,0.01,8,0.0025,2e-05,1e-05\n",
             head);
    write_text("B/ensemble.csv", text);
    (void)compare("A", "B", SD_EINVAL);
    (void)compare("B", "A", SD_EINVAL);
    /* Other column names at the same places: refused. */
    snprintf(text, sizeof text,
             "n,gdot[1/t0],packings,pressure[eps/r0^2],"
             "pressure_se[eps/r0^2],pressure_block[eps/r0^2]\n"
             "1024,0.001,8,0.0015,2e-05,1e-05\n");
    write_text("B/ensemble.csv", text);
    (void)compare("A", "B", SD_EINVAL);
    /* More columns than a table holds: an error, not a partial verdict. */
    used = (size_t)snprintf(text, sizeof text, "n,gdot[1/t0]");
    for (k = 0; k < 70; k++)
        used += (size_t)snprintf(text + used, sizeof text - used, ",q%d", k);
    snprintf(text + used, sizeof text - used, "\n");
    write_text("wide-ensemble.csv", text);
    (void)compare("wide-ensemble.csv", "wide-ensemble.csv", SD_EINVAL);
    (void)p2;
}

/* A series column constant to rounding on both sides (v_par of CPV) is
 * compared exactly: 2e-15 apart agrees whatever its z, 1e-9 apart does
 * not; a fluctuating column beside it stays statistical. */
static void test_compare_series_column_fixed_to_rounding(void **state)
{
    char a[700], b[700], row[128];
    char ta[4096] = "step,vpar[r0/t0],x\n", tb[4096] = "step,vpar[r0/t0],x\n";
    struct sd_compare_options o;
    struct sd_compare_result *r = malloc(sizeof *r);
    struct sd_error err;
    int k;
    (void)state;
    assert_non_null(r);
    assert_int_equal(mkdir(sd_test_in_base("a", a, sizeof a), 0777), 0);
    assert_int_equal(mkdir(sd_test_in_base("b", b, sizeof b), 0777), 0);
    for (k = 0; k < 64; k++) {
        snprintf(row, sizeof row, "%d,%.17g,%d\n", 10 * k,
                 k % 2 ? 1e-3 : 1e-3 * (1.0 + 2.2e-16), k % 7);
        strcat(ta, row);
        snprintf(row, sizeof row, "%d,%.17g,%d\n", 10 * k,
                 k % 3 ? 1e-3 * (1.0 + 2e-15) : 1e-3 * (1.0 + 2.2e-15), k % 7);
        strcat(tb, row);
    }
    write_text("a/series.csv", ta);
    write_text("b/series.csv", tb);
    sd_compare_defaults(&o);
    sd_error_clear(&err);
    assert_int_equal(
        sd_compare_paths(sd_test_in_base("a/series.csv", a, sizeof a),
                         sd_test_in_base("b/series.csv", b, sizeof b), &o, r,
                         &err),
        SD_OK);
    assert_int_equal(r->n, 2);
    assert_string_equal(r->row[0].name, "vpar[r0/t0]");
    assert_int_equal(r->row[0].kind, SD_COMPARE_EXACT);
    assert_true(r->row[0].agree);
    assert_int_equal(r->row[1].kind, SD_COMPARE_STATISTICAL);
    assert_int_equal(r->disagree, 0);
    /* 1e-9 apart: a real difference, refused. */
    strcpy(tb, "step,vpar[r0/t0],x\n");
    for (k = 0; k < 64; k++) {
        snprintf(row, sizeof row, "%d,%.17g,%d\n", 10 * k, 1e-3 * (1.0 + 1e-9),
                 k % 7);
        strcat(tb, row);
    }
    write_text("b/series.csv", tb);
    assert_int_equal(sd_compare_paths(a, b, &o, r, &err), SD_OK);
    assert_int_equal(r->row[0].kind, SD_COMPARE_EXACT);
    assert_false(r->row[0].agree);
    assert_int_equal(r->disagree, 1);
    free(r);
}

/* The directions of SRF states: equal agree, 1e-9 apart disagree at
 * tol_rel 1e-12; a state with directions against one without is refused. */
static void test_compare_state_directions(void **state)
{
#define DIR_HDR                                                                \
    "2\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"       \
    "radius:R:1:dir:R:2 potential=harmonic\n"
    char a[700], b[700], c[700];
    struct sd_compare_options o;
    struct sd_compare_result *r = malloc(sizeof *r);
    struct sd_error err;
    (void)state;
    assert_non_null(r);
    write_text("a.xyz", DIR_HDR "Sm 1 1 0 1 0.6 0.8\nSm 5 5 0 1 -0.6 -0.8\n");
    write_text("b.xyz", DIR_HDR "Sm 1 1 0 1 0.6 0.8\nSm 5 5 0 1 -0.600000001 "
                                "-0.8\n");
    write_text("c.xyz", "2\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:"
                        "S:1:pos:R:3:radius:R:1 potential=harmonic\nSm 1 1 0 "
                        "1\nSm 5 5 0 1\n");
    sd_compare_defaults(&o);
    sd_error_clear(&err);
    assert_int_equal(sd_compare_paths(sd_test_in_base("a.xyz", a, sizeof a),
                                      sd_test_in_base("a.xyz", a, sizeof a), &o,
                                      r, &err),
                     SD_OK);
    assert_int_equal(r->disagree, 0);
    assert_int_equal(
        sd_compare_paths(a, sd_test_in_base("b.xyz", b, sizeof b), &o, r, &err),
        SD_OK);
    assert_int_equal(r->disagree, 1);
    assert_string_equal(r->row[r->n - 2].name, "max |n_B - n_A|");
    sd_assert_close(r->row[r->n - 2].diff, 1e-9, 1e-6, 0.0);
    assert_int_equal(
        sd_compare_paths(a, sd_test_in_base("c.xyz", c, sizeof c), &o, r, &err),
        SD_EINVAL);
    assert_non_null(strstr(err.msg, "has directions, "));
    assert_non_null(strstr(err.msg, "has none: not the same scene"));
    free(r);
#undef DIR_HDR
}

/* A state file's potential is compared where both headers name one:
 * harmonic against hertzian disagrees, a file that names none (another
 * program's) is listed as not compared, never read as harmonic. */
static void test_compare_state_potential_only_where_named(void **state)
{
#define POT_HDR                                                                \
    "2\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"       \
    "radius:R:1"
#define POT_DISKS "Sm 1 1 0 1\nSm 5 5 0 1\n"
    char a[700], b[700], c[700];
    struct sd_compare_options o;
    struct sd_compare_result *r = malloc(sizeof *r);
    struct sd_error err;
    (void)state;
    assert_non_null(r);
    write_text("h.xyz", POT_HDR " potential=hertzian\n" POT_DISKS);
    write_text("k.xyz", POT_HDR " potential=harmonic\n" POT_DISKS);
    write_text("n.xyz", POT_HDR "\n" POT_DISKS);
    sd_test_in_base("h.xyz", a, sizeof a);
    sd_test_in_base("k.xyz", b, sizeof b);
    sd_test_in_base("n.xyz", c, sizeof c);
    sd_compare_defaults(&o);
    sd_error_clear(&err);
    assert_int_equal(sd_compare_paths(a, b, &o, r, &err), SD_OK);
    assert_int_equal(r->disagree, 1);
    assert_string_equal(r->row[r->n - 1].name, "potential");
    assert_false(r->row[r->n - 1].agree);
    assert_int_equal(sd_compare_paths(a, c, &o, r, &err), SD_OK);
    assert_int_equal(r->disagree, 0);
    assert_string_not_equal(r->row[r->n - 1].name, "potential");
    assert_string_equal(r->only, "A: potential");
    assert_int_equal(sd_compare_paths(c, a, &o, r, &err), SD_OK);
    assert_int_equal(r->disagree, 0);
    assert_string_equal(r->only, "B: potential");
    assert_int_equal(sd_compare_paths(c, c, &o, r, &err), SD_OK);
    assert_int_equal(r->disagree, 0);
    assert_string_equal(r->only, "");
    free(r);
#undef POT_DISKS
#undef POT_HDR
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_compare_summaries_by_z,
                                        sd_test_base_setup,
                                        sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(test_compare_fixed_quantities_exactly,
                                        sd_test_base_setup,
                                        sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(test_compare_state_files_minimum_image,
                                        sd_test_base_setup,
                                        sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(test_compare_ensemble_tables_and_series,
                                        sd_test_base_setup,
                                        sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(
            test_compare_undefined_zero_and_mismatched_tables,
            sd_test_base_setup, sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(
            test_compare_series_column_fixed_to_rounding, sd_test_base_setup,
            sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(
            test_compare_state_potential_only_where_named, sd_test_base_setup,
            sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(test_compare_state_directions,
                                        sd_test_base_setup,
                                        sd_test_base_teardown),
    };
    return cmocka_run_group_tests_name("compare", tests, NULL, NULL);
}
