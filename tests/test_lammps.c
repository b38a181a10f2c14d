/* The LAMMPS bridge (lammps.h, docs/crossval.md) without LAMMPS: what
 * export-lammps writes, read back against the state it came from and the
 * pair forces of physics.md; import-lammps of hand-written dumps and
 * series; what cannot be exported refused. make crossval-lammps runs the
 * files in LAMMPS itself. */
#include "testlib.h"

#include "softdisk/compare.h"
#include "softdisk/io.h"
#include "softdisk/lammps.h"
#include "softdisk/run.h"

#include <math.h>
#include <string.h>
#include <sys/stat.h>

/* Export the scene of parameter words into sd_test_base/out; the status, with
 * err set. */
static enum sd_status export_words(const char *const *w, size_t n,
                                   struct sd_error *err)
{
    struct sd_params p;
    char out[600], word[700];
    enum sd_status st;
    size_t k;
    sd_error_clear(err);
    assert_int_equal(sd_params_init(&p, err), SD_OK);
    for (k = 0; k < n; k++)
        assert_int_equal(sd_params_set_arg(&p, w[k], err), SD_OK);
    snprintf(word, sizeof word, "out=%s",
             sd_test_in_base("out", out, sizeof out));
    assert_int_equal(sd_params_set_arg(&p, word, err), SD_OK);
    st = sd_run_resolve_init(&p, "test", err);
    if (st == SD_OK)
        st = sd_params_validate(&p, SD_PARAMS_RUN, "test", err);
    if (st == SD_OK)
        st = sd_lammps_export(&p, out, NULL, err);
    sd_params_free(&p);
    return st;
}

/* The number after "pair_coeff I J STYLE" in in.lmp. */
static double coeff(const char *in, int i, int j, const char *style)
{
    char key[64];
    const char *at;
    snprintf(key, sizeof key, "pair_coeff      %d %d %s ", i, j, style);
    at = strstr(in, key);
    assert_non_null(at);
    return strtod(at + strlen(key), NULL);
}

/* data.lmp holds the disks of initial.xyz bit for bit (types by radius,
 * diameters, positions, directions), and in.lmp the CPV formula with
 * (1/N) sum |n|^2 and the harmonic stiffness eps/d^2 of each type pair. */
static void test_lammps_export_holds_the_initial_state(void **state)
{
    static const char *const w[] = {
        "scene=srf-cpv",    "n=16",    "phi=0.9",       "vpar=1e-3",
        "integrator=euler", "steps=3", "sample_every=1"};
    char path[700], *data, *in, *line;
    struct sd_state *s = NULL;
    struct sd_error err;
    size_t i;
    (void)state;
    assert_int_equal(export_words(w, sizeof w / sizeof w[0], &err), SD_OK);
    assert_int_equal(
        sd_io_read_xyz(sd_test_in_base("out/initial.xyz", path, sizeof path), 0,
                       &s, &err),
        SD_OK);
    assert_non_null(s->nx);
    data =
        sd_test_slurp(sd_test_in_base("out/data.lmp", path, sizeof path), NULL);
    in = sd_test_slurp(sd_test_in_base("out/in.lmp", path, sizeof path), NULL);
    assert_non_null(data);
    assert_non_null(in);
    assert_non_null(strstr(data, "\n16 atoms\n2 atom types\n"));
    assert_null(strstr(data, "xy xz yz")); /* SRF: a periodic box */
    line = strstr(data, "Atoms # sphere\n\n");
    assert_non_null(line);
    line += strlen("Atoms # sphere\n\n");
    for (i = 0; i < s->N; i++) {
        unsigned long id;
        int type;
        double diam, dens, x, y, z;
        assert_int_equal(sscanf(line, "%lu %d %lf %lf %lf %lf %lf", &id, &type,
                                &diam, &dens, &x, &y, &z),
                         7);
        assert_int_equal(id, i + 1);
        assert_int_equal(type, s->a[i] == SD_RADIUS_SMALL ? 1 : 2);
        sd_assert_bits_equal(diam, 2.0 * s->a[i]);
        sd_assert_bits_equal(x, s->x[i]);
        sd_assert_bits_equal(y, s->y[i]);
        line = strchr(line, '\n') + 1;
    }
    line = strstr(data, "Directions\n\n");
    assert_non_null(line);
    line += strlen("Directions\n\n");
    {
        long double nn = 0.0L;
        char want[128];
        for (i = 0; i < s->N; i++) {
            unsigned long id;
            double nx, ny;
            assert_int_equal(sscanf(line, "%lu %lf %lf", &id, &nx, &ny), 3);
            assert_int_equal(id, i + 1);
            sd_assert_bits_equal(nx, s->nx[i]);
            sd_assert_bits_equal(ny, s->ny[i]);
            nn += (long double)nx * (long double)nx +
                  (long double)ny * (long double)ny;
            line = strchr(line, '\n') + 1;
        }
        snprintf(want, sizeof want, "(0.001-f_probe/16)/%.17g",
                 (double)(nn / 16.0L));
        assert_non_null(strstr(in, want));
    }
    /* Harmonic: granular's hooke k (d - r) = (eps/d)(1 - r/d). */
    sd_assert_close(coeff(in, 1, 1, "hooke"), 1.0 / 4.0, 1e-16, 0.0);
    sd_assert_close(coeff(in, 1, 2, "hooke"), 1.0 / (2.4 * 2.4), 1e-16, 0.0);
    sd_assert_close(coeff(in, 2, 2, "hooke"), 1.0 / (2.8 * 2.8), 1e-16, 0.0);
    assert_non_null(strstr(in, "run             3\n"));
    free(data);
    free(in);
    sd_state_free(s);
}

/* Hertzian: granular's hertz force k sqrt(R delta) delta, R = a_i a_j /
 * (a_i + a_j), is physics.md's eps x sqrt(x) / d, x = delta / d, at
 * several overlaps of each type pair, to a few roundings (2e-15); and a
 * sheared box is triclinic with
 * the offset as tilt in [-L/2, L/2]. */
static void test_lammps_export_hertzian_stiffness_and_tilt(void **state)
{
    static const char *const w[] = {"scene=ss",  "n=16",
                                    "phi=0.9",   "potential=hertzian",
                                    "gdot=1e-3", "integrator=euler",
                                    "steps=2"};
    static const double a[2] = {SD_RADIUS_SMALL, SD_RADIUS_LARGE};
    char path[700], *in, *data;
    struct sd_error err;
    int i, j, k;
    (void)state;
    assert_int_equal(export_words(w, sizeof w / sizeof w[0], &err), SD_OK);
    in = sd_test_slurp(sd_test_in_base("out/in.lmp", path, sizeof path), NULL);
    data =
        sd_test_slurp(sd_test_in_base("out/data.lmp", path, sizeof path), NULL);
    assert_non_null(in);
    assert_non_null(data);
    for (i = 1; i <= 2; i++)
        for (j = i; j <= 2; j++) {
            const double d = a[i - 1] + a[j - 1];
            const double R = a[i - 1] * a[j - 1] / d;
            const double kn = coeff(in, i, j, "hertz");
            for (k = 1; k <= 3; k++) {
                const double delta = 1e-3 * k * k * d, x = delta / d;
                sd_assert_close(kn * sqrt(R * delta) * delta, x * sqrt(x) / d,
                                2e-15, 0.0);
            }
        }
    /* A fresh packing: offset 0, tilt 0. */
    assert_non_null(strstr(data, "\n0 0 0 xy xz yz\n"));
    assert_non_null(strstr(in, "fix             shear all deform 1 xy "
                               "variable v_tilt v_trate remap none flip yes"));
    free(in);
    free(data);
}

/* What LAMMPS cannot run as softdisk does is refused by name, and nothing
 * is written. */
static void test_lammps_export_refusals(void **state)
{
    static const char *const heun[] = {"scene=ss", "n=16", "steps=2"};
    static const char *const aqs[] = {"scene=aqs", "n=16", "steps=2"};
    static const char *const rev[] = {"scene=ss", "n=16", "integrator=euler",
                                      "steps=20", "reverse_every=0.001"};
    char path[700], xyz[700], word[800];
    struct sd_error err;
    (void)state;
    assert_int_equal(export_words(heun, 3, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "integrator = heun"));
    assert_int_equal(export_words(aqs, 3, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "scene = aqs"));
    assert_int_equal(export_words(rev, 5, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "reverse_every"));
    /* A radius the two LAMMPS types do not have. */
    sd_test_write_file(sd_test_in_base("odd.xyz", xyz, sizeof xyz),
                       "2\nLattice=\"10 0 0 0 10 0 0 0 1\" "
                       "Properties=species:S:1:pos:R:3:radius:R:1 "
                       "potential=harmonic\nX 1 1 0 1.2\nSm 5 5 0 1\n");
    snprintf(word, sizeof word, "init=%s", xyz);
    {
        const char *const odd[] = {"scene=ss", word, "integrator=euler",
                                   "steps=2"};
        assert_int_equal(export_words(odd, 4, &err), SD_EINVAL);
        assert_non_null(strstr(err.msg, "radius 1.2"));
    }
    assert_null(fopen(sd_test_in_base("out/in.lmp", path, sizeof path), "r"));
}

/* A hand-written dump: the triclinic bounds undone (xlo_bound = xlo +
 * min(0, xy)), the tilt taken as the offset in [0, L), positions outside
 * the box brought in by the Lees–Edwards wrap, disks in id order, forces
 * and directions kept; malformed dumps refused naming the line. */
static void test_lammps_import_dump(void **state)
{
    char dump[700], xyz[700], forces[700], *text;
    struct sd_state *s = NULL;
    struct sd_error err;
    (void)state;
    sd_test_write_file(sd_test_in_base("a.dump", dump, sizeof dump),
                       "ITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n3\n"
                       "ITEM: BOX BOUNDS xy xz yz pp pp pp\n"
                       "-2 10 -2\n0 10 0\n-0.5 0.5 0\n"
                       "ITEM: ATOMS id type radius x y fx fy\n"
                       "3 2 1.4 9.5 12 0.5 -0.25\n"
                       "1 1 1 1 1 1e-3 2e-3\n"
                       "2 1 1 -1 5 -1e-3 -2e-3\n");
    sd_error_clear(&err);
    assert_int_equal(sd_lammps_dump_to_xyz(
                         dump, SD_POTENTIAL_HERTZIAN,
                         sd_test_in_base("a.xyz", xyz, sizeof xyz),
                         sd_test_in_base("a.csv", forces, sizeof forces), &err),
                     SD_OK);
    assert_int_equal(sd_io_read_xyz(xyz, 0, &s, &err), SD_OK);
    assert_int_equal(s->N, 3);
    assert_int_equal(s->potential, SD_POTENTIAL_HERTZIAN);
    assert_true(s->box.lees_edwards);
    sd_assert_close(s->box.L, 10.0, 0.0, 0.0);
    sd_assert_close(s->box.offset, 8.0, 0.0, 0.0); /* tilt -2 */
    sd_assert_close(s->x[0], 1.0, 0.0, 0.0);
    sd_assert_close(s->x[1], 9.0, 0.0, 0.0); /* -1 + L */
    /* y = 12 is one box up: y - L, x + offset... wrapped: 9.5 - 8 = 1.5. */
    sd_assert_close(s->y[2], 2.0, 0.0, 1e-15);
    sd_assert_close(s->x[2], 1.5, 0.0, 1e-15);
    sd_assert_close(s->a[2], 1.4, 0.0, 0.0);
    text = sd_test_slurp(forces, NULL);
    assert_non_null(text);
    assert_non_null(strstr(text, "i,fx,fy\n0,0.001,0.002\n1,-0.001,-0.002\n"
                                 "2,0.5,-0.25\n"));
    free(text);
    sd_state_free(s);
    /* An id twice. */
    sd_test_write_file(dump, "ITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp "
                             "pp pp\n0 10\n0 10\n-0.5 0.5\nITEM: ATOMS id "
                             "radius x y\n1 1 1 1\n1 1 2 2\n");
    assert_int_equal(
        sd_lammps_dump_to_xyz(dump, SD_POTENTIAL_HARMONIC, xyz, NULL, &err),
        SD_EFORMAT);
    assert_non_null(strstr(err.msg, "atom line 2"));
    /* No radius column. */
    sd_test_write_file(dump, "ITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp "
                             "pp pp\n0 10\n0 10\n-0.5 0.5\nITEM: ATOMS id x "
                             "y\n1 1 1\n");
    assert_int_equal(
        sd_lammps_dump_to_xyz(dump, SD_POTENTIAL_HARMONIC, xyz, NULL, &err),
        SD_EFORMAT);
    assert_non_null(strstr(err.msg, "no radius"));
    /* Not a square. */
    sd_test_write_file(dump, "ITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp "
                             "pp pp\n0 10\n0 11\n-0.5 0.5\nITEM: ATOMS id "
                             "radius x y\n1 1 1 1\n");
    assert_int_equal(
        sd_lammps_dump_to_xyz(dump, SD_POTENTIAL_HARMONIC, xyz, NULL, &err),
        SD_EFORMAT);
    assert_non_null(strstr(err.msg, "not a square"));
}

/* An exported folder after a (hand-written) LAMMPS run: series.txt in
 * softdisk's column names, its step-0 row replaced by series0.txt's, and
 * the result compared with a softdisk series by the columns both hold. */
static void test_lammps_import_folder_series(void **state)
{
    static const char *const w[] = {
        "scene=ss",         "n=16",    "phi=0.9",       "gdot=1e-3",
        "integrator=euler", "steps=2", "sample_every=1"};
    static const char *const head =
        "# Time-averaged data for fix out\n"
        "# TimeStep v_t v_strain v_pxx v_pyy v_pxy\n";
    char path[700], buf[2048], *text;
    struct sd_compare_options o;
    struct sd_compare_result *r = malloc(sizeof *r);
    struct sd_error err;
    (void)state;
    assert_non_null(r);
    assert_int_equal(export_words(w, sizeof w / sizeof w[0], &err), SD_OK);
    snprintf(buf, sizeof buf, "%s0 0 0 1 2 -3\n", head);
    sd_test_write_file(sd_test_in_base("out/series0.txt", path, sizeof path),
                       buf);
    snprintf(buf, sizeof buf,
             "%s0 0 0 9 9 9\n1 0.1 0.0001 1.5 2.5 -3.5\n2 0.2 0.0002 1 2 "
             "-3\n",
             head);
    sd_test_write_file(sd_test_in_base("out/series.txt", path, sizeof path),
                       buf);
    sd_test_write_file(sd_test_in_base("out/final.dump", path, sizeof path),
                       "ITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS xy xz yz "
                       "pp pp pp\n0 10 0\n0 10 0\n-0.5 0.5 0\nITEM: ATOMS id "
                       "radius x y fx fy\n1 1 1 1 0 0\n");
    assert_int_equal(
        sd_lammps_import_dir(sd_test_in_base("out", path, sizeof path), &err),
        SD_OK);
    text = sd_test_slurp(
        sd_test_in_base("out/lammps/series.csv", path, sizeof path), NULL);
    assert_non_null(text);
    assert_string_equal(text, "step,t[t0],strain,pxx_c[eps/r0^2],"
                              "pyy_c[eps/r0^2],pxy_c[eps/r0^2]\n"
                              "0,0,0,1,2,-3\n1,0.1,0.0001,1.5,2.5,-3.5\n"
                              "2,0.2,0.0002,1,2,-3\n");
    free(text);
    /* Against a softdisk series with more columns: the common ones. */
    assert_int_equal(mkdir(sd_test_in_base("sd", path, sizeof path), 0777), 0);
    sd_test_write_file(sd_test_in_base("sd/series.csv", path, sizeof path),
                       "step,t[t0],strain,sigma[eps/r0^2],pxx_c[eps/r0^2],"
                       "pyy_c[eps/r0^2],pxy_c[eps/r0^2]\n"
                       "0,0,0,3,1,2,-3\n1,0.1,0.0001,3.5,1.5,2.5,-3.5\n"
                       "2,0.2,0.0002,3,1,2,-3\n");
    sd_compare_defaults(&o);
    assert_int_equal(sd_compare_paths(sd_test_in_base("out/lammps/series.csv",
                                                      buf, sizeof buf),
                                      path, &o, r, &err),
                     SD_OK);
    assert_int_equal(r->n, 4); /* strain, pxx_c, pyy_c, pxy_c */
    assert_int_equal(r->disagree, 0);
    assert_string_equal(r->only, "B: sigma[eps/r0^2]");
    /* An unknown column is refused, naming it. */
    snprintf(buf, sizeof buf, "# x\n# TimeStep v_t v_energy\n0 0 1\n");
    sd_test_write_file(sd_test_in_base("out/series.txt", path, sizeof path),
                       buf);
    remove(sd_test_in_base("out/series0.txt", path, sizeof path));
    assert_int_equal(
        sd_lammps_import_dir(sd_test_in_base("out", path, sizeof path), &err),
        SD_EFORMAT);
    assert_non_null(strstr(err.msg, "v_energy"));
    free(r);
}

/* Forces files (eval --forces): the same file agrees; one force off by
 * 3e-12 of the largest disagrees at tol_rel 1e-12 and agrees at 1e-11. */
static void test_compare_forces_files(void **state)
{
    char a[700], b[700];
    struct sd_compare_options o;
    struct sd_compare_result *r = malloc(sizeof *r);
    struct sd_error err;
    (void)state;
    assert_non_null(r);
    sd_test_write_file(sd_test_in_base("fa.csv", a, sizeof a),
                       "# i: disk\ni,fx,fy\n0,1,0\n1,-0.5,0.25\n");
    sd_test_write_file(sd_test_in_base("fb.csv", b, sizeof b),
                       "i,fx,fy\n0,1,0\n1,-0.5,0.250000000003\n");
    sd_compare_defaults(&o);
    sd_error_clear(&err);
    assert_int_equal(sd_compare_paths(a, a, &o, r, &err), SD_OK);
    assert_int_equal(r->disagree, 0);
    assert_int_equal(sd_compare_paths(a, b, &o, r, &err), SD_OK);
    assert_int_equal(r->disagree, 1);
    sd_assert_close(r->row[0].diff, 3e-12, 1e-4, 0.0);
    assert_int_equal((int)r->row[0].a, 1); /* the disk */
    o.tol_rel = 1e-11;
    assert_int_equal(sd_compare_paths(a, b, &o, r, &err), SD_OK);
    assert_int_equal(r->disagree, 0);
    /* Other N, and a row out of order, are errors. */
    sd_test_write_file(b, "i,fx,fy\n0,1,0\n");
    assert_int_equal(sd_compare_paths(a, b, &o, r, &err), SD_EINVAL);
    sd_test_write_file(b, "i,fx,fy\n1,1,0\n0,1,0\n");
    assert_int_equal(sd_compare_paths(a, b, &o, r, &err), SD_EFORMAT);
    free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(
            test_lammps_export_holds_the_initial_state, sd_test_base_setup,
            sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(
            test_lammps_export_hertzian_stiffness_and_tilt, sd_test_base_setup,
            sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(test_lammps_export_refusals,
                                        sd_test_base_setup,
                                        sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(
            test_lammps_import_dump, sd_test_base_setup, sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(test_lammps_import_folder_series,
                                        sd_test_base_setup,
                                        sd_test_base_teardown),
        cmocka_unit_test_setup_teardown(test_compare_forces_files,
                                        sd_test_base_setup,
                                        sd_test_base_teardown),
    };
    return cmocka_run_group_tests_name("lammps", tests, NULL, NULL);
}
