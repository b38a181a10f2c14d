/* Extended XYZ state files and atomic writes. */
#include "testlib.h"

#include "softdisk/io.h"

#include <dirent.h>

static void write_text(const char *path, const char *text)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    fclose(fp);
}

static size_t count_files(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    size_t n = 0;
    assert_non_null(d);
    while ((e = readdir(d)) != NULL)
        n += e->d_name[0] != '.';
    closedir(d);
    return n;
}

static void test_io_xyz_round_trip_is_bit_exact(void **state)
{
    const char *dir = sd_test_tmpdir();
    char path[512];
    struct sd_state *s =
        sd_test_random_state(300, 0.9137, SD_POTENTIAL_HERTZIAN, 1, 71);
    struct sd_state *t = NULL;
    struct sd_error err;
    size_t i;
    (void)state;
    s->box.gamma = 12.345678901234567;
    s->box.offset = 0.7071067811865476 * s->box.L;
    s->step = 123456789012ULL;
    s->dt = 0.085;
    s->p0 = 4.8579743891499529e-3;
    s->nx = malloc(s->N * sizeof *s->nx);
    s->ny = malloc(s->N * sizeof *s->ny);
    for (i = 0; i < s->N; i++) {
        s->nx[i] = sqrt(1.0 - 1.0 / (double)(i + 2));
        s->ny[i] = -1.0 / sqrt((double)(i + 2));
        s->x[i] = nextafter(s->x[i], 0.0); /* odd last bits */
    }
    snprintf(path, sizeof path, "%s/state.xyz", dir);
    assert_int_equal(sd_io_write_xyz(path, s, &err), SD_OK);
    assert_int_equal(count_files(dir), 1); /* no temporary left */
    assert_int_equal(sd_io_read_xyz(path, -1, &t, &err), SD_OK);
    assert_int_equal(t->N, s->N);
    for (i = 0; i < s->N; i++) {
        sd_assert_bits_equal(t->x[i], s->x[i]);
        sd_assert_bits_equal(t->y[i], s->y[i]);
        sd_assert_bits_equal(t->a[i], s->a[i]);
        sd_assert_bits_equal(t->nx[i], s->nx[i]);
        sd_assert_bits_equal(t->ny[i], s->ny[i]);
    }
    sd_assert_bits_equal(t->box.L, s->box.L);
    sd_assert_bits_equal(t->box.offset, s->box.offset);
    sd_assert_bits_equal(t->box.gamma, s->box.gamma);
    sd_assert_bits_equal(t->dt, s->dt);
    sd_assert_bits_equal(t->p0, s->p0);
    assert_true(t->step == s->step);
    assert_int_equal(t->box.lees_edwards, 1);
    assert_int_equal(t->potential, SD_POTENTIAL_HERTZIAN);
    sd_state_free(s);
    sd_state_free(t);
    sd_test_rmdir(dir);
}

static void test_io_write_refuses_nonfinite_and_bad_folder(void **state)
{
    const char *dir = sd_test_tmpdir();
    char path[512];
    struct sd_state *s =
        sd_test_random_state(10, 0.5, SD_POTENTIAL_HARMONIC, 0, 72);
    struct sd_error err;
    FILE *fp;
    (void)state;
    snprintf(path, sizeof path, "%s/bad.xyz", dir);
    s->y[3] = (double)NAN;
    assert_int_equal(sd_io_write_xyz(path, s, &err), SD_ENONFINITE);
    assert_non_null(strstr(err.msg, "disk 3"));
    assert_int_equal(count_files(dir), 0);
    s->y[3] = 1.0;
    snprintf(path, sizeof path, "%s/missing/dir/x.xyz", dir);
    assert_int_equal(sd_io_write_xyz(path, s, &err), SD_EIO);
    assert_non_null(strstr(err.msg, "missing/dir"));
    /* An existing file is replaced by the whole new one, and no temporary
     * file is left (a crash mid-write: tests/kill_resume.sh). */
    snprintf(path, sizeof path, "%s/keep.xyz", dir);
    write_text(path, "old contents\n");
    assert_int_equal(sd_io_write_xyz(path, s, &err), SD_OK);
    fp = fopen(path, "r");
    assert_non_null(fp);
    {
        char line[64];
        assert_non_null(fgets(line, sizeof line, fp));
        assert_string_equal(line, "10\n");
    }
    fclose(fp);
    assert_int_equal(count_files(dir), 1);
    sd_state_free(s);
    sd_test_rmdir(dir);
}

static void test_io_reads_the_shortest_lines(void **state)
{
    /* pos:R:2 and radius only: 6-byte lines are valid. */
    const char *dir = sd_test_tmpdir();
    char path[512], text[4096];
    struct sd_state *t = NULL;
    struct sd_error err;
    int k, n = 0;
    (void)state;
    n += sprintf(text, "40\nLattice=\"9 0 0 0 9 0 0 0 1\" "
                       "Properties=pos:R:2:radius:R:1 potential=harmonic\n");
    for (k = 0; k < 40; k++)
        n += sprintf(text + n, "%d %d 1\n", k % 9, (k / 9) % 9);
    snprintf(path, sizeof path, "%s/short.xyz", dir);
    write_text(path, text);
    assert_int_equal(sd_io_read_xyz(path, -1, &t, &err), SD_OK);
    assert_int_equal(t->N, 40);
    sd_state_free(t);
    sd_test_rmdir(dir);
}

static void test_io_reads_minimal_files_of_other_codes(void **state)
{
    const char *dir = sd_test_tmpdir();
    char path[512];
    struct sd_state *t = NULL;
    struct sd_error err;
    (void)state;
    snprintf(path, sizeof path, "%s/other.xyz", dir);
    /* No softdisk keys, 2D positions, radii outside the mixture. */
    write_text(path, "3\n"
                     "Lattice=\"12 0 0 0 12 0 0 0 1\" "
                     "Properties=species:S:1:pos:R:2:radius:R:1\n"
                     "A 1.5 2.5 0.7\nB 3 4 1.9\nA 11.9 0 0.85\n");
    assert_int_equal(sd_io_read_xyz(path, -1, &t, &err), SD_EFORMAT);
    assert_non_null(strstr(err.msg, ":2: no potential="));
    assert_int_equal(sd_io_read_xyz(path, (int)SD_POTENTIAL_HARMONIC, &t, &err),
                     SD_OK);
    assert_int_equal(t->N, 3);
    sd_assert_bits_equal(t->a[1], 1.9);
    sd_assert_bits_equal(t->x[2], 11.9);
    assert_int_equal(t->box.lees_edwards, 0);
    assert_true(isnan(t->p0));
    sd_state_free(t);
    sd_test_rmdir(dir);
}

struct bad_case {
    const char *text;    /* file contents */
    enum sd_status code; /* expected status */
    const char *message; /* expected part of the message */
};

#define HDR                                                                    \
    "Lattice=\"10 0 0 0 10 0 0 0 1\" "                                         \
    "Properties=species:S:1:pos:R:3:radius:R:1 potential=harmonic\n"

static const struct bad_case bad_cases[] = {
    {"", SD_EFORMAT, ":1: empty file"},
    {"two\n" HDR, SD_EFORMAT, ":1: 'two' is not a positive number"},
    {"0\n" HDR, SD_EFORMAT, ":1: '0' is not a positive number"},
    {"-3\n" HDR, SD_EFORMAT, ":1: '-3' is not a positive number"},
    {"1000000000000\n" HDR "S 1 1 0 1\n", SD_EFORMAT,
     "N = 1000000000000 disks of 5 columns cannot fit"},
    {"1\n", SD_EFORMAT, ":2: file ended before the header line"},
    {"2\n" HDR "S 1 1 0 1\n", SD_EFORMAT, ":4: file ended after 1 of 2"},
    {"1\nProperties=species:S:1:pos:R:3:radius:R:1\nS 1 1 0 1\n", SD_EFORMAT,
     ":2: no Lattice"},
    {"1\nLattice=\"10 0 0 0 11 0 0 0 1\" "
     "Properties=species:S:1:pos:R:3:radius:R:1\nS 1 1 0 1\n",
     SD_EFORMAT, ":2: Lattice must be a square box"},
    {"1\nLattice=\"10 0 0 0 10 0\" "
     "Properties=species:S:1:pos:R:3:radius:R:1\nS 1 1 0 1\n",
     SD_EFORMAT, "is not 9 finite numbers"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1\n"
     "S 1 1 0 1\n",
     SD_EFORMAT, ":2: Properties must list"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1 potential=lj\nS 1 1 0 1\n",
     SD_EINVAL, ":2: potential 'lj'"},
    {"1\n" HDR "S nan 1 0 1\n", SD_EFORMAT, ":3: disk 0: position or radius"},
    {"1\n" HDR "S 1 inf 0 1\n", SD_EFORMAT, ":3: disk 0: position or radius"},
    {"1\n" HDR "S 1.5abc 1 0 1\n", SD_EFORMAT, ":3: disk 0"},
    {"1\n" HDR "S 1 1 0 -1\n", SD_EINVAL, ":3: disk 0: radius -1 must be"},
    {"1\n" HDR "S 1 1 0 0\n", SD_EINVAL, ":3: disk 0: radius 0 must be"},
    {"2\n" HDR "S 1 1 0 1\nS 10 1 0 1\n", SD_EINVAL,
     ":4: disk 1: position (10, 1) outside the box"},
    {"1\n" HDR "S -0.5 1 0 1\n", SD_EINVAL, "outside the box"},
    {"1\n" HDR "S 1 1 0\n", SD_EFORMAT, ":3: disk 0 has 4 columns"},
    {"1\n" HDR "S 1 1 0 1 7\n", SD_EFORMAT, "has 6 columns, Properties says 5"},
    {"1\n" HDR "S 1 1 0 1\nS 2 2 0 1\n", SD_EFORMAT, ":4: more lines than"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1 potential=harmonic strain=abc\nS 1 1 0 1\n",
     SD_EFORMAT, ":2: strain=abc is not a finite number"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1 potential=harmonic boundary=periodic offset=2\nS 1 1 0 1\n",
     SD_EINVAL, "periodic box"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1 potential=harmonic boundary=lees-edwards offset=12\n"
     "S 1 1 0 1\n",
     SD_EINVAL, "outside [0, L)"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1 potential=harmonic boundary=twisted\nS 1 1 0 1\n",
     SD_EFORMAT, "boundary=twisted"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1 Properties=x\n", SD_EFORMAT,
     ":2: header is not a list of key=value pairs"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1 potential=harmonic step=-4\nS 1 1 0 1\n",
     SD_EFORMAT, "step=-4 is not a whole number"},
    /* More hostile inputs: odd numbers, odd lattices, odd columns. */
    {"1\nLattice=\"nan 0 0 0 nan 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1\nS 1 1 0 1\n",
     SD_EFORMAT, "is not 9 finite numbers"},
    {"1\nLattice=\"-10 0 0 0 -10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1\nS 1 1 0 1\n",
     SD_EFORMAT, "Lattice must be a square box"},
    {"1\nLattice=\"10 1 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1\nS 1 1 0 1\n",
     SD_EFORMAT, "Lattice must be a square box"},
    {"1\nLattice=\"1e400 0 0 0 1e400 0 0 0 1\" Properties=species:S:1:"
     "pos:R:3:radius:R:1\nS 1 1 0 1\n",
     SD_EFORMAT, "is not 9 finite numbers"},
    {"1\n" HDR "S 1e400 1 0 1\n", SD_EFORMAT, ":3: disk 0: position or"},
    {"1\n" HDR "S 1 1 0 -inf\n", SD_EFORMAT, ":3: disk 0: position or"},
    {"1\n" HDR "S 0x1p2 1 0 1e\n", SD_EFORMAT, ":3: disk 0: position or"},
    {"1\n" HDR "S 1 1 0 1,5\n", SD_EFORMAT, ":3: disk 0: position or"},
    {"1\n" HDR "S 1 1\n", SD_EFORMAT, ":3: disk 0 has 3 columns"},
    {"1\n" HDR "\n", SD_EFORMAT, ":3: disk 0 has 0 columns"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:1:"
     "radius:R:1\nS 1 1\n",
     SD_EFORMAT, ":2: Properties must list"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius\nS 1 1 0 1\n",
     SD_EFORMAT, ":2: Properties must list"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1:dir:R:2 potential=harmonic\nS 1 1 0 1 nan 0\n",
     SD_EFORMAT, ":3: disk 0: direction is not two finite numbers"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1 potential=harmonic p0=inf\nS 1 1 0 1\n",
     SD_EFORMAT, ":2: p0=inf is not a finite number"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1 potential=harmonic dt=-0.1\nS 1 1 0 1\n",
     SD_EINVAL, ":2: dt=-0.10000000000000001 must be >= 0"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1 potential=harmonic step=99999999999999999999999\n"
     "S 1 1 0 1\n",
     SD_EFORMAT, "is not a whole number"},
    {"3 disks\n" HDR "S 1 1 0 1\n", SD_EFORMAT, ":1: '3 disks' is not"},
    /* Files of other kinds say what a state file is. */
    {"softdisk\x02\x00\x00\x00\x04\x03\x02\x01", SD_EFORMAT,
     "is a softdisk checkpoint, not a state file: continue its run with "
     "softdisk run --resume RUNDIR"},
    {"step,t[t0],strain\n0,0,0\n", SD_EFORMAT,
     ":1: 'step,t[t0],strain' is not a positive number of disks (an "
     "extended XYZ state file has the number of disks on line 1"},
    {"4\nsome comment line\nH 0 0 0\n", SD_EFORMAT,
     ":2: header is not a list of key=value pairs (an extended XYZ state "
     "file"},
    {"1\nProperties=species:S:1:pos:R:3:radius:R:1\nS 1 1 0 1\n", SD_EFORMAT,
     "see docs/io.md"},
    {"1\nLattice=\"10 0 0 0 10 0 0 0 1\" Properties=species:S:1:pos:R:3:"
     "radius:R:1 potential=harmonic offset=nan boundary=lees-edwards\n"
     "S 1 1 0 1\n",
     SD_EFORMAT, "offset=nan is not a finite number"},
};

/* docs/io.md states how many malformed files the table provokes. */
static void test_io_doc_counts_the_provoked_errors(void **state)
{
    char *doc = sd_test_slurp("docs/io.md", NULL), *at;
    unsigned long n = 0;
    (void)state;
    assert_non_null(doc);
    at = strstr(doc, "`tests/test_io.c` provokes ");
    assert_non_null(at);
    assert_int_equal(sscanf(at, "`tests/test_io.c` provokes %lu", &n), 1);
    assert_int_equal(n, sizeof bad_cases / sizeof bad_cases[0]);
    free(doc);
}

static void test_io_malformed_files_name_file_and_line(void **state)
{
    const char *dir = sd_test_tmpdir();
    char path[512];
    size_t k;
    (void)state;
    snprintf(path, sizeof path, "%s/bad.xyz", dir);
    for (k = 0; k < sizeof bad_cases / sizeof bad_cases[0]; k++) {
        struct sd_state *t = NULL;
        struct sd_error err;
        enum sd_status st;
        write_text(path, bad_cases[k].text);
        sd_error_clear(&err);
        st = sd_io_read_xyz(path, -1, &t, &err);
        if (st != bad_cases[k].code ||
            strstr(err.msg, bad_cases[k].message) == NULL ||
            strstr(err.msg, "bad.xyz") == NULL) {
            print_error("case %zu: status %d, message '%s'; expected %d "
                        "with '%s'\n",
                        k, (int)st, err.msg, (int)bad_cases[k].code,
                        bad_cases[k].message);
            fail();
        }
        assert_null(t);
    }
    assert_int_equal(sd_io_read_xyz("/nonexistent/x.xyz", -1,
                                    &(struct sd_state *){NULL}, NULL),
                     SD_EIO);
    sd_test_rmdir(dir);
}

/* A series.csv that names no column, or names the one asked for past the
 * SD_IO_MAX_COLUMNS parsed: refused, never read from values that were not
 * parsed (they were uninitialised stack memory). */
static void test_io_read_columns_refuses_what_it_cannot_parse(void **state)
{
    const char *dir = sd_test_tmpdir();
    const char *names[1] = {"late"};
    char path[512], text[1024];
    double *cols[1] = {NULL};
    struct sd_error err;
    size_t n = 99;
    int k, len;
    (void)state;
    snprintf(path, sizeof path, "%s/series.csv", dir);
    write_text(path, "\n5,1\n");
    sd_error_clear(&err);
    assert_int_equal(sd_io_read_columns(dir, names, 1, 0, cols, &n, &err),
                     SD_EFORMAT);
    assert_non_null(strstr(err.msg, "series.csv: a data row and no header"));
    assert_null(cols[0]);
    /* 30 columns c0, c1, ..., "late" the 27th. */
    len = 0;
    for (k = 0; k < 30; k++)
        len += k == 26 ? sprintf(text + len, ",late")
                       : sprintf(text + len, "%sc%d", k ? "," : "", k);
    len += sprintf(text + len, "\n");
    for (k = 0; k < 30; k++)
        len += sprintf(text + len, "%s%d", k ? "," : "", k);
    sprintf(text + len, "\n");
    write_text(path, text);
    sd_error_clear(&err);
    assert_int_equal(sd_io_read_columns(dir, names, 1, 0, cols, &n, &err),
                     SD_EFORMAT);
    assert_non_null(strstr(err.msg, "late is column 27; only the first 24"));
    assert_null(cols[0]);
    /* A column within the first 24 of the same file is read. */
    names[0] = "c23";
    assert_int_equal(sd_io_read_columns(dir, names, 1, 0, cols, &n, &err),
                     SD_OK);
    assert_int_equal(n, 1);
    assert_non_null(cols[0]);
    sd_assert_bits_equal(cols[0][0], 23.0);
    free(cols[0]);
    sd_test_rmdir(dir);
}

/* summary.txt read back: the averaged lines with all nine fields (nan
 * drift included), a line of four (the rest NaN, plateau 1), the system
 * lines and line 1's step; the run's other lines skipped; a missing file
 * said to be missing; more quantities than it holds refused. */
static void test_io_read_summary_fields_and_limits(void **state)
{
    const char *dir = sd_test_tmpdir();
    char path[512], *text;
    struct sd_io_summary *sum = malloc(sizeof *sum);
    const struct sd_io_summary_line *l;
    struct sd_error err;
    size_t len = 0;
    int k;
    (void)state;
    assert_non_null(sum);
    snprintf(path, sizeof path, "%s/summary.txt", dir);
    write_text(path,
               "# softdisk run summary: time averages of series.csv rows "
               "with step >= 400 (after the transient), 2 samples;\n"
               "# quantity[unit] mean stderr samples tau_int block_len "
               "plateau drift fixed\n"
               "sigma[eps/r0^2] -0.000222369737 2.51e-05 2 0.5 1 0 nan 0\n"
               "vpar[r0/t0] 0.001 1e-19 40 1.5 4 1 0.25 1\n"
               "z 4.890625 0.0156 2\n"
               "steps 10\nlambda_max 1.09576 eps/r0^2\n"
               "stability_margin 0.0548 (dt lambda_max / 2; stable below 1)\n"
               "N 64 disks\nL 18.183376295336512 r0\nphi 0.9\n"
               "force_kernel avx2 (the pair loop that ran)\n"
               "p0 0.005465956481 eps/r0^2 (pressure of the jammed "
               "packing)\n");
    sd_error_clear(&err);
    assert_int_equal(sd_io_read_summary(path, sum, &err), SD_OK);
    assert_int_equal(sum->missing, 0);
    assert_int_equal(sum->has_first, 1);
    assert_int_equal(sum->first, 400);
    assert_int_equal(sum->n, 3);
    assert_true(sum->N == 64.0 && sum->L == 18.183376295336512 &&
                sum->phi == 0.9);
    l = sd_io_summary_find(sum, "sigma[eps/r0^2]");
    assert_non_null(l);
    assert_true(l->mean == -0.000222369737 && l->err == 2.51e-05);
    assert_true(l->samples == 2 && l->tau_int == 0.5 && l->block == 1);
    assert_true(l->plateau == 0 && isnan(l->drift) && l->fixed == 0);
    l = sd_io_summary_find(sum, "vpar[r0/t0]");
    assert_non_null(l);
    assert_true(l->plateau == 1 && l->drift == 0.25 && l->fixed == 1);
    l = sd_io_summary_find(sum, "z");
    assert_non_null(l);
    assert_true(l->mean == 4.890625 && l->samples == 2);
    assert_true(isnan(l->tau_int) && l->plateau == 1 && l->fixed == 0);
    assert_null(sd_io_summary_find(sum, "steps"));
    assert_null(sd_io_summary_find(sum, "lambda_max"));
    /* No first line, no system lines: NaN, has_first 0. */
    write_text(path, "z 4.89 0.01 2 0.5 1 1 0.1 0\n");
    assert_int_equal(sd_io_read_summary(path, sum, &err), SD_OK);
    assert_int_equal(sum->has_first, 0);
    assert_true(isnan(sum->N) && isnan(sum->L) && isnan(sum->phi));
    /* One quantity more than it holds. */
    text = malloc(64 * (SD_IO_SUMMARY_MAX_Q + 1));
    assert_non_null(text);
    for (k = 0; k <= SD_IO_SUMMARY_MAX_Q; k++)
        len += (size_t)sprintf(text + len, "q%d 1 0.1 2 0.5 1 1 0 0\n", k);
    write_text(path, text);
    free(text);
    assert_int_equal(sd_io_read_summary(path, sum, &err), SD_EFORMAT);
    assert_non_null(strstr(err.msg, "more than 64 averaged quantities"));
    snprintf(path, sizeof path, "%s/none/summary.txt", dir);
    assert_int_equal(sd_io_read_summary(path, sum, &err), SD_EIO);
    assert_int_equal(sum->missing, 1);
    assert_non_null(strstr(err.msg, "cannot open "));
    free(sum);
    sd_test_rmdir(dir);
}

/* sd_io_shortest: the text reads back to the same double, and one digit
 * fewer would not (or it is a single digit); 3e-3 is "0.003". */
static void test_io_shortest_round_trips(void **state)
{
    const double v[] = {3e-3,
                        0.1,
                        1.0 / 3.0,
                        2.154e-5,
                        1e300,
                        -7.5,
                        0.0,
                        4.9406564584124654e-324,
                        0.30000000000000004};
    char buf[40], fewer[400];
    size_t k;
    (void)state;
    assert_string_equal(sd_io_shortest(3e-3, buf, sizeof buf), "0.003");
    for (k = 0; k < sizeof v / sizeof v[0]; k++) {
        int digits = 0, seen = 0;
        const char *c;
        sd_io_shortest(v[k], buf, sizeof buf);
        assert_true(strtod(buf, NULL) == v[k]);
        /* Significant digits: from the first nonzero one. */
        for (c = buf; *c && *c != 'e'; c++) {
            seen = seen || (*c >= '1' && *c <= '9');
            digits += seen && *c >= '0' && *c <= '9';
        }
        if (digits > 1) {
            assert_true(snprintf(fewer, sizeof fewer, "%.*g", digits - 1,
                                 v[k]) < (int)sizeof fewer);
            assert_false(strtod(fewer, NULL) == v[k]);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_io_xyz_round_trip_is_bit_exact),
        cmocka_unit_test(test_io_write_refuses_nonfinite_and_bad_folder),
        cmocka_unit_test(test_io_reads_minimal_files_of_other_codes),
        cmocka_unit_test(test_io_reads_the_shortest_lines),
        cmocka_unit_test(test_io_malformed_files_name_file_and_line),
        cmocka_unit_test(test_io_doc_counts_the_provoked_errors),
        cmocka_unit_test(test_io_read_columns_refuses_what_it_cannot_parse),
        cmocka_unit_test(test_io_read_summary_fields_and_limits),
        cmocka_unit_test(test_io_shortest_round_trips),
    };
    return cmocka_run_group_tests_name("io", tests, NULL, NULL);
}
