/* The LAMMPS bridge: a scene as a LAMMPS data file and input script, and
 * LAMMPS's dump and series back in softdisk's formats (lammps.h,
 * docs/crossval.md). */
#include "softdisk/lammps.h"

#include "softdisk/io.h"
#include "softdisk/run.h"
#include "softdisk/state.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

enum drive { DRIVE_SS, DRIVE_CSF, DRIVE_CPV };

static void path_in(char *buf, size_t len, const char *dir, const char *name)
{
    snprintf(buf, len, "%s/%s", dir, name);
}

/* A Lees–Edwards offset in [0, L) as a LAMMPS tilt in [-L/2, L/2]. */
static double tilt_of(double D, double L)
{
    return D > 0.5 * L ? D - L : D;
}

/* The offset D + k dD reduced into [0, L). */
static double shifted(double D, double dD, uint64_t k, double L)
{
    double v = fmod(D + dD * (double)k, L);
    if (v < 0.0)
        v += L;
    return v >= L ? 0.0 : v;
}

/* What LAMMPS cannot run is refused by name, before any work. */
static enum sd_status exportable(const struct sd_params *p, enum drive *d,
                                 struct sd_error *err)
{
    char where[SD_PATH_MAX];
    if (strcmp(p->scene, "ss") == 0)
        *d = DRIVE_SS;
    else if (strcmp(p->scene, "srf-csf") == 0)
        *d = DRIVE_CSF;
    else if (strcmp(p->scene, "srf-cpv") == 0)
        *d = DRIVE_CPV;
    else
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "scene = %s: only ss, srf-csf and srf-cpv can be "
                        "exported to LAMMPS (a quasi-static scene is a "
                        "sequence of minimisations)",
                        p->scene);
    if (strcmp(p->integrator, "euler") != 0) {
        sd_params_origin(p, SD_PARAM_integrator, "the parameters", where,
                         sizeof where);
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "integrator = %s (%s): LAMMPS runs the Euler step "
                        "only (velocity Verlet with mass = dt and fix "
                        "viscous); set integrator = euler",
                        p->integrator, where);
    }
    if (p->reverse_every != 0.0 || p->stop_speed != 0.0)
        SD_RETURN_ERROR(
            err, SD_EINVAL,
            "%s = %g: the exported LAMMPS scene has no shear "
            "reversals and no stagnation stop",
            p->reverse_every != 0.0 ? "reverse_every" : "stop_speed",
            p->reverse_every != 0.0 ? p->reverse_every : p->stop_speed);
    if (p->snapshot_every != 0 || p->snapshot_spacing != 0.0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "snapshot_every/snapshot_spacing: the exported "
                        "LAMMPS scene writes no velocity snapshots");
    return SD_OK;
}

/* The LAMMPS type of a radius: 1 for the small disks, 2 for the large. */
static int type_of(double a)
{
    return a == SD_RADIUS_SMALL ? 1 : a == SD_RADIUS_LARGE ? 2 : 0;
}

static enum sd_status write_data(const char *path, const struct sd_state *s,
                                 const char *scene, struct sd_error *err)
{
    struct sd_io_atomic a;
    const double L = s->box.L;
    size_t i;
    enum sd_status st = sd_io_atomic_open(&a, path, err);
    if (st != SD_OK)
        return st;
    fprintf(a.fp,
            "LAMMPS data file: softdisk scene %s, N = %zu (softdisk "
            "export-lammps)\n\n%zu atoms\n2 atom types\n\n",
            scene, s->N, s->N);
    fprintf(a.fp, "0 %.17g xlo xhi\n0 %.17g ylo yhi\n-0.5 0.5 zlo zhi\n", L, L);
    if (s->box.lees_edwards)
        fprintf(a.fp, "%.17g 0 0 xy xz yz\n", tilt_of(s->box.offset, L));
    /* id type diameter density x y z; the input sets every mass to dt. */
    fprintf(a.fp, "\nAtoms # sphere\n\n");
    for (i = 0; i < s->N; i++)
        fprintf(a.fp, "%zu %d %.17g 1 %.17g %.17g 0\n", i + 1, type_of(s->a[i]),
                2.0 * s->a[i], s->x[i], s->y[i]);
    if (s->nx != NULL) {
        fprintf(a.fp, "\nDirections\n\n");
        for (i = 0; i < s->N; i++)
            fprintf(a.fp, "%zu %.17g %.17g\n", i + 1, s->nx[i], s->ny[i]);
    }
    if (ferror(a.fp)) {
        sd_io_atomic_abort(&a);
        SD_RETURN_ERROR(err, SD_EIO, "cannot write %s", path);
    }
    return sd_io_atomic_commit(&a, err);
}

/* pair_coeff of types i, j: the stiffness that makes granular's normal
 * force ours (lammps.h). */
static void pair_coeff(FILE *fp, int ti, int tj, enum sd_potential pot)
{
    const double ai = ti == 1 ? SD_RADIUS_SMALL : SD_RADIUS_LARGE;
    const double aj = tj == 1 ? SD_RADIUS_SMALL : SD_RADIUS_LARGE;
    const double d = ai + aj, R = ai * aj / (ai + aj);
    if (pot == SD_POTENTIAL_HARMONIC)
        fprintf(fp,
                "pair_coeff      %d %d hooke %.17g 0.0 tangential "
                "linear_nohistory 0.0 0.0\n",
                ti, tj, 1.0 / (d * d));
    else
        fprintf(fp,
                "pair_coeff      %d %d hertz %.17g 0.0 tangential "
                "linear_nohistory 0.0 0.0\n",
                ti, tj, 1.0 / (d * d * sqrt(d) * sqrt(R)));
}

/* The contact part of the pressure tensor: LAMMPS's virial has no
 * velocity part, so softdisk's sigma and pressure (which include it) are
 * compared through pxx_c, pyy_c, pxy_c. */
static const char *const pressure_vars =
    "variable        pxx equal c_p[1]\nvariable        pyy equal "
    "c_p[2]\nvariable        pxy equal c_p[4]\n";

/* in.lmp, first part: the system (box, disks, contacts, the Euler step's
 * integrator). */
static void input_system(FILE *fp, const struct sd_params *p,
                         const struct sd_state *s, uint64_t K)
{
    fprintf(fp,
            "# softdisk scene %s (%s, N = %zu, dt = %.17g, %llu Euler steps), "
            "written by softdisk export-lammps.\n"
            "# Run in this folder: lmp -in in.lmp. It writes series.txt "
            "(every %llu steps) and\n# final.dump (the last positions and "
            "contact forces); softdisk import-lammps turns them\n# into "
            "lammps/series.csv, lammps/final.xyz and lammps/forces.csv "
            "(docs/crossval.md).\n",
            p->scene, sd_potential_name(s->potential), s->N, p->dt,
            (unsigned long long)K, (unsigned long long)p->sample_every);
    fprintf(fp, "units           lj\ndimension       2\nboundary        p p "
                "p\natom_style      sphere\ncomm_modify     vel yes\n");
    if (s->nx != NULL)
        fprintf(fp, "fix             dirs all property/atom d_nx d_ny\n"
                    "read_data       data.lmp fix dirs NULL Directions\n");
    else
        fprintf(fp, "read_data       data.lmp\n");
    fprintf(fp,
            "# mass = dt: with fix viscous 1.0, velocity Verlet moves x += "
            "dt F\nset             type * mass %.17g\n"
            "# contacts: granular's normal force is ours, no damping, no "
            "tangential force\npair_style      granular\n",
            p->dt);
    pair_coeff(fp, 1, 1, s->potential);
    pair_coeff(fp, 1, 2, s->potential);
    pair_coeff(fp, 2, 2, s->potential);
    fprintf(fp,
            "neighbor        %.17g bin\nneigh_modify    every 1 delay 0 "
            "check yes\ntimestep        %.17g\nfix             nve all "
            "nve\nfix             2d all enforce2d\ncompute         p all "
            "pressure NULL virial\n",
            p->skin, p->dt);
}

/* in.lmp: the drive, a fix addforce evaluated at post_force on the
 * positions of the step (lammps.h). */
static void input_drive(FILE *fp, const struct sd_params *p, enum drive d,
                        size_t n, long double nn)
{
    const double N = (double)n;
    if (d == DRIVE_SS) {
        fprintf(fp,
                "# simple shear: the affine flow gdot y in the velocity\n"
                "variable        dx atom %.17g*y\nfix             drive all "
                "addforce v_dx 0.0 0.0\n",
                p->gdot);
    } else {
        fprintf(fp, "# SRF: n.F at post_force, before the drive, by a probe of "
                    "zero force\ncompute         pn all property/atom d_nx "
                    "d_ny\nvariable        zero atom 0.0\nvariable        nF "
                    "atom c_pn[1]*fx+c_pn[2]*fy\nfix             probe all "
                    "addforce v_zero v_zero 0.0 energy v_nF\n");
        if (d == DRIVE_CSF)
            fprintf(fp, "variable        fs equal %.17g\n", p->f);
        else
            fprintf(fp,
                    "# CPV: f = (vpar - (1/N) sum n.F) / ((1/N) sum |n|^2)\n"
                    "variable        fs equal (%.17g-f_probe/%.17g)/%.17g\n",
                    p->vpar, N, (double)(nn / (long double)N));
        fprintf(fp, "variable        dx atom v_fs*c_pn[1]\nvariable        dy "
                    "atom v_fs*c_pn[2]\nfix             drive all addforce "
                    "v_dx v_dy 0.0\n");
    }
}

static enum sd_status write_input(const char *path, const struct sd_params *p,
                                  const struct sd_state *s, enum drive d,
                                  uint64_t K, struct sd_error *err)
{
    struct sd_io_atomic a;
    const double L = s->box.L, N = (double)s->N;
    const double dgamma = p->gdot * p->dt;
    long double nn = 0.0L;
    size_t i;
    enum sd_status st = sd_io_atomic_open(&a, path, err);
    FILE *fp = a.fp;
    if (st != SD_OK)
        return st;
    if (s->nx != NULL)
        for (i = 0; i < s->N; i++)
            nn += (long double)s->nx[i] * (long double)s->nx[i] +
                  (long double)s->ny[i] * (long double)s->ny[i];
    input_system(fp, p, s, K);
    input_drive(fp, p, d, s->N, nn);
    fprintf(fp,
            "thermo_style    custom step c_p[1] c_p[2] c_p[4]\n"
            "thermo_modify   format float %%.17g\nthermo          %llu\n",
            (unsigned long long)(K > 0 ? K : 1));
    if (d == DRIVE_SS)
        /* The row of step 0 is that of this setup, at tilt D0 (the run's
         * own setup is at D1): series0.txt, which import-lammps puts in
         * place of the run's row of step 0. */
        fprintf(fp,
                "variable        t equal step*%.17g\nvariable        strain "
                "equal %.17g\n%sfix             out0 all ave/time 1 1 1 v_t "
                "v_strain v_pxx v_pyy v_pxy file "
                "series0.txt format \" %%.17g\"\nrun             0\nunfix  "
                "         out0\n",
                p->dt, s->box.gamma, pressure_vars);
    else
        fprintf(fp, "run             0\n");
    if (d == DRIVE_SS)
        /* The forces of step 0 are those of tilt D0, but the run's setup
         * evaluates them at D1 (the tilt of step 1): v = 2 F(D0) - F(D1)
         * makes the first half-kick give v = F(D0) all the same. */
        fprintf(fp,
                "# the first step's velocities F(D0), the setup's forces at "
                "D1: v = 2 F(D0) - F(D1)\nfix             f0 all store/state "
                "0 fx fy\nchange_box      all xy final %.17g\nrun             "
                "0\nvariable        vx0 atom 2*f_f0[1]-fx\nvariable        "
                "vy0 atom 2*f_f0[2]-fy\n",
                tilt_of(shifted(s->box.offset, dgamma * L, 1, L), L));
    else
        fprintf(fp, "# velocities = the forces with the drive: the first "
                    "half-kick keeps v = F\nvariable        vx0 atom fx\n"
                    "variable        vy0 atom fy\n");
    fprintf(fp, "velocity        all set v_vx0 v_vy0 0.0\nfix             "
                "visc all viscous 1.0\n");
    if (d != DRIVE_SS)
        fprintf(fp, "variable        t equal step*%.17g\n%s", p->dt,
                pressure_vars);
    if (d == DRIVE_SS) {
        fprintf(fp,
                "# the tilt of step n + 1 set at the end of step n: fix "
                "deform's variable\n# is the change since the run's start "
                "(the tilt of step 1), n dD; after the\n# last step K it "
                "stays at the tilt of step K, which the closing change_box\n"
                "# wraps the positions with\n"
                "variable        tilt equal %.17g*(step-(step>=%llu))\n"
                "variable        trate equal %.17g\n"
                "fix             shear all deform 1 xy variable v_tilt "
                "v_trate remap none flip yes\n"
                "variable        strain delete\nvariable        strain "
                "equal %.17g+%.17g*step\n",
                dgamma * L, (unsigned long long)K, p->gdot * L, s->box.gamma,
                dgamma);
    } else {
        fprintf(fp,
                "variable        f equal v_fs\nvariable        vpar equal "
                "(f_probe+v_fs*%.17g)/%.17g\n",
                (double)nn, N);
    }
    fprintf(fp,
            "fix             out all ave/time %llu 1 %llu v_t %s v_pxx "
            "v_pyy v_pxy file series.txt format "
            "\" %%.17g\"\nrun             %llu\n",
            (unsigned long long)p->sample_every,
            (unsigned long long)p->sample_every,
            d == DRIVE_SS ? "v_strain" : "v_f v_vpar", (unsigned long long)K);
    /* The contact forces of the last positions in their own box. */
    fprintf(fp, "unfix           out\nunfix           visc\nunfix           "
                "drive\n");
    if (d != DRIVE_SS)
        fprintf(fp, "unfix           probe\n");
    else {
        const double D = shifted(s->box.offset, dgamma * L, K, L);
        fprintf(fp,
                "unfix           shear\nchange_box      all xy final %.17g\n",
                tilt_of(D, L));
    }
    fprintf(fp,
            "run             0\nwrite_dump      all custom final.dump id "
            "type radius x y fx fy%s modify format float %%.17g\n",
            s->nx != NULL ? " d_nx d_ny" : "");
    if (ferror(fp)) {
        sd_io_atomic_abort(&a);
        SD_RETURN_ERROR(err, SD_EIO, "cannot write %s", path);
    }
    return sd_io_atomic_commit(&a, err);
}

/* The same scene for softdisk, to be run in the folder. */
static enum sd_status write_ini(const char *path, const struct sd_params *p,
                                enum drive d, uint64_t K, struct sd_error *err)
{
    struct sd_io_atomic a;
    enum sd_status st = sd_io_atomic_open(&a, path, err);
    if (st != SD_OK)
        return st;
    fprintf(a.fp,
            "# softdisk side of the exported scene (run in this folder: "
            "softdisk run softdisk.ini)\nscene = %s\npotential = %s\ninit = "
            "initial.xyz\nintegrator = euler\ndt = %.17g\n",
            p->scene, p->potential, p->dt);
    if (d == DRIVE_SS)
        fprintf(a.fp, "gdot = %.17g\n", p->gdot);
    else if (d == DRIVE_CSF)
        fprintf(a.fp, "f = %.17g\n", p->f);
    else
        fprintf(a.fp, "vpar = %.17g\n", p->vpar);
    fprintf(a.fp,
            "relax = %llu\nsteps = %llu\nsample_every = %llu\nskin = "
            "%.17g\ncheckpoint_every = 0\nout = softdisk\n",
            (unsigned long long)p->relax, (unsigned long long)K,
            (unsigned long long)p->sample_every, p->skin);
    return sd_io_atomic_commit(&a, err);
}

enum sd_status sd_lammps_export(const struct sd_params *p, const char *dir,
                                FILE *log, struct sd_error *err)
{
    char path[SD_PATH_MAX];
    struct sd_state *s = NULL;
    enum drive d = DRIVE_SS;
    uint64_t K = sd_params_steps(p);
    size_t i;
    enum sd_status st = exportable(p, &d, err);
    if (st != SD_OK)
        return st;
    if (dir[0] == '\0')
        SD_RETURN_ERROR(err, SD_EINVAL, "no folder given (out=DIR)");
    st = sd_run_initial_state(p, &s, log, err);
    if (st != SD_OK)
        return st;
    for (i = 0; i < s->N && st == SD_OK; i++)
        if (type_of(s->a[i]) == 0)
            st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                              "disk %zu has radius %.17g: the LAMMPS scene "
                              "has the two types of radius %g and %g only",
                              i, s->a[i], SD_RADIUS_SMALL, SD_RADIUS_LARGE);
    if (st == SD_OK && mkdir(dir, 0777) != 0 && errno != EEXIST)
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__,
                          "cannot create %s: %s", dir, strerror(errno));
    if (st == SD_OK) {
        path_in(path, sizeof path, dir, "initial.xyz");
        st = sd_io_write_xyz(path, s, err);
    }
    if (st == SD_OK) {
        /* Memory order is label order here: the state was just made. */
        SD_ASSERT(s->id == NULL);
        path_in(path, sizeof path, dir, "data.lmp");
        st = write_data(path, s, p->scene, err);
    }
    if (st == SD_OK) {
        path_in(path, sizeof path, dir, "in.lmp");
        st = write_input(path, p, s, d, K, err);
    }
    if (st == SD_OK) {
        path_in(path, sizeof path, dir, "softdisk.ini");
        st = write_ini(path, p, d, K, err);
    }
    sd_state_free(s);
    return st;
}

/* ---- import ----------------------------------------------------------- */

struct dump {
    size_t N;
    double xlo, ylo, L, tilt;
    int triclinic;
    double *x, *y, *a, *fx, *fy, *nx, *ny; /* by id - 1 */
};

static void dump_free(struct dump *d)
{
    free(d->x);
    free(d->y);
    free(d->a);
    free(d->fx);
    free(d->fy);
    free(d->nx);
    free(d->ny);
}

#define DUMP_COLS 8
static const char *const dump_names[DUMP_COLS] = {
    "id", "radius", "x", "y", "fx", "fy", "d_nx", "d_ny"};

static enum sd_status read_box(FILE *fp, const char *path, const char *item,
                               struct dump *d, struct sd_error *err)
{
    double lo[2], hi[2], t[2] = {0.0, 0.0};
    char line[512];
    int k;
    d->triclinic = strstr(item, "xy xz yz") != NULL;
    for (k = 0; k < 3; k++) {
        double u, v, w = 0.0;
        int n;
        if (fgets(line, sizeof line, fp) == NULL)
            SD_RETURN_ERROR(err, SD_EFORMAT, "%s: the box bounds end early",
                            path);
        n = sscanf(line, "%lf %lf %lf", &u, &v, &w);
        if (n < (d->triclinic ? 3 : 2))
            SD_RETURN_ERROR(err, SD_EFORMAT, "%s: box bounds line '%.60s'",
                            path, line);
        if (k < 2) {
            lo[k] = u;
            hi[k] = v;
            t[k] = w;
        }
    }
    /* Triclinic: the bounds enclose the tilted box (xz = yz = 0 in 2D). */
    if (d->triclinic) {
        lo[0] -= fmin(0.0, t[0]);
        hi[0] -= fmax(0.0, t[0]);
    }
    d->xlo = lo[0];
    d->ylo = lo[1];
    d->L = hi[1] - lo[1];
    d->tilt = t[0];
    if (!(d->L > 0.0) || fabs((hi[0] - lo[0]) - d->L) > 1e-12 * d->L)
        SD_RETURN_ERROR(err, SD_EFORMAT,
                        "%s: the box is %.17g by %.17g, not a square", path,
                        hi[0] - lo[0], d->L);
    return SD_OK;
}

static enum sd_status read_atoms(FILE *fp, const char *path, char *item,
                                 struct dump *d, struct sd_error *err)
{
    int col[DUMP_COLS], ncol = 0, k;
    char line[4096], *tok, *save = NULL;
    size_t i;
    for (k = 0; k < DUMP_COLS; k++)
        col[k] = -1;
    strtok_r(item, " \t\r\n", &save); /* ITEM: */
    strtok_r(NULL, " \t\r\n", &save); /* ATOMS */
    for (tok = strtok_r(NULL, " \t\r\n", &save); tok != NULL;
         tok = strtok_r(NULL, " \t\r\n", &save), ncol++)
        for (k = 0; k < DUMP_COLS; k++)
            if (strcmp(tok, dump_names[k]) == 0)
                col[k] = ncol;
    for (k = 0; k < 4; k++)
        if (col[k] < 0)
            SD_RETURN_ERROR(err, SD_EFORMAT,
                            "%s: the ATOMS columns have no %s (needed: id "
                            "radius x y; optional fx fy, d_nx d_ny)",
                            path, dump_names[k]);
    d->x = calloc(d->N, sizeof *d->x);
    d->y = calloc(d->N, sizeof *d->y);
    d->a = calloc(d->N, sizeof *d->a);
    if (col[4] >= 0 && col[5] >= 0) {
        d->fx = calloc(d->N, sizeof *d->fx);
        d->fy = calloc(d->N, sizeof *d->fy);
    }
    if (col[6] >= 0 && col[7] >= 0) {
        d->nx = calloc(d->N, sizeof *d->nx);
        d->ny = calloc(d->N, sizeof *d->ny);
    }
    if (d->x == NULL || d->y == NULL || d->a == NULL ||
        (col[4] >= 0 && col[5] >= 0 && (d->fx == NULL || d->fy == NULL)) ||
        (col[6] >= 0 && col[7] >= 0 && (d->nx == NULL || d->ny == NULL)))
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu disks", d->N);
    for (i = 0; i < d->N; i++) {
        double v[DUMP_COLS];
        char *end;
        unsigned long long id;
        if (fgets(line, sizeof line, fp) == NULL)
            SD_RETURN_ERROR(err, SD_EFORMAT,
                            "%s: %zu atoms, the header says %zu", path, i,
                            d->N);
        save = NULL;
        for (k = 0; k < DUMP_COLS; k++)
            v[k] = (double)NAN;
        tok = strtok_r(line, " \t\r\n", &save);
        for (k = 0; tok != NULL; k++, tok = strtok_r(NULL, " \t\r\n", &save)) {
            int q;
            double x = strtod(tok, &end);
            if (*end != '\0' || !isfinite(x))
                SD_RETURN_ERROR(err, SD_EFORMAT,
                                "%s: atom line %zu, column %d: '%s' is not "
                                "a finite number",
                                path, i + 1, k + 1, tok);
            for (q = 0; q < DUMP_COLS; q++)
                if (col[q] == k)
                    v[q] = x;
        }
        id = (unsigned long long)v[0];
        if (!(v[0] >= 1.0) || (double)id != v[0] || id > d->N ||
            d->a[id - 1] != 0.0 || !(v[1] > 0.0))
            SD_RETURN_ERROR(err, SD_EFORMAT,
                            "%s: atom line %zu: id %g (ids 1..%zu, each "
                            "once) or radius %g (> 0) is wrong",
                            path, i + 1, v[0], d->N, v[1]);
        d->a[id - 1] = v[1];
        d->x[id - 1] = v[2] - d->xlo;
        d->y[id - 1] = v[3] - d->ylo;
        for (k = 4; k < DUMP_COLS; k++)
            if (col[k] < 0 || !isfinite(v[k])) {
                if ((k < 6 && d->fx != NULL) || (k >= 6 && d->nx != NULL))
                    SD_RETURN_ERROR(err, SD_EFORMAT,
                                    "%s: atom line %zu has no %s", path, i + 1,
                                    dump_names[k]);
            }
        if (d->fx != NULL) {
            d->fx[id - 1] = v[4];
            d->fy[id - 1] = v[5];
        }
        if (d->nx != NULL) {
            d->nx[id - 1] = v[6];
            d->ny[id - 1] = v[7];
        }
    }
    return SD_OK;
}

/* A LAMMPS custom dump with one snapshot (write_dump). */
static enum sd_status read_dump(const char *path, struct dump *d,
                                struct sd_error *err)
{
    char line[4096];
    int have_n = 0, have_box = 0;
    enum sd_status st = SD_OK;
    FILE *fp = fopen(path, "r");
    memset(d, 0, sizeof *d);
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s: %s", path,
                        strerror(errno));
    while (st == SD_OK && fgets(line, sizeof line, fp) != NULL) {
        if (strncmp(line, "ITEM: NUMBER OF ATOMS", 21) == 0) {
            unsigned long long n = 0;
            if (fgets(line, sizeof line, fp) == NULL ||
                sscanf(line, "%llu", &n) != 1 || n == 0)
                st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                                  "%s: NUMBER OF ATOMS unreadable", path);
            d->N = (size_t)n;
            have_n = 1;
        } else if (strncmp(line, "ITEM: BOX BOUNDS", 16) == 0) {
            st = read_box(fp, path, line, d, err);
            have_box = 1;
        } else if (strncmp(line, "ITEM: ATOMS", 11) == 0) {
            if (!have_n || !have_box)
                st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                                  "%s: ATOMS before NUMBER OF ATOMS and "
                                  "BOX BOUNDS",
                                  path);
            else
                st = read_atoms(fp, path, line, d, err);
            break;
        }
    }
    if (st == SD_OK && d->x == NULL)
        st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                          "%s: no ITEM: ATOMS section", path);
    if (st == SD_OK && fgets(line, sizeof line, fp) != NULL)
        st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                          "%s: more than one snapshot (convert one, e.g. "
                          "from write_dump)",
                          path);
    fclose(fp);
    return st;
}

/* The dump as a softdisk state: positions in [0, L) (Lees–Edwards wrap
 * with the tilt as the offset), label = id - 1. */
static enum sd_status dump_state(const struct dump *d, enum sd_potential pot,
                                 struct sd_state **out, struct sd_error *err)
{
    struct sd_state *s = sd_state_alloc(d->N);
    double D = fmod(d->tilt, d->L);
    enum sd_status st;
    size_t i;
    *out = NULL;
    if (s == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu disks", d->N);
    if (D < 0.0)
        D += d->L;
    if (D >= d->L)
        D = 0.0;
    st = sd_box_init(&s->box, d->L, d->triclinic, err);
    if (st == SD_OK && d->triclinic)
        st = sd_box_set_shear(&s->box, D / d->L, D, err);
    if (st == SD_OK && d->nx != NULL) {
        s->nx = malloc(d->N * sizeof *s->nx);
        s->ny = malloc(d->N * sizeof *s->ny);
        if (s->nx == NULL || s->ny == NULL)
            st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                              "no memory for directions");
    }
    if (st != SD_OK) {
        sd_state_free(s);
        return st;
    }
    s->potential = pot;
    s->p0 = (double)NAN;
    for (i = 0; i < d->N; i++) {
        s->a[i] = d->a[i];
        s->x[i] = d->x[i];
        s->y[i] = d->y[i];
        sd_box_wrap(&s->box, &s->x[i], &s->y[i]);
        if (d->nx != NULL && s->nx != NULL) {
            s->nx[i] = d->nx[i];
            s->ny[i] = d->ny[i];
        }
    }
    *out = s;
    return SD_OK;
}

/* LAMMPS's series column names (the variables of in.lmp) as softdisk's. */
static const char *const series_map[][2] = {
    {"TimeStep", "step"},         {"v_t", "t[t0]"},
    {"v_strain", "strain"},       {"v_f", "f[eps/r0]"},
    {"v_vpar", "vpar[r0/t0]"},    {"v_pxx", "pxx_c[eps/r0^2]"},
    {"v_pyy", "pyy_c[eps/r0^2]"}, {"v_pxy", "pxy_c[eps/r0^2]"},
};
#define NSERIES (sizeof series_map / sizeof series_map[0])

/* Find the header "# TimeStep v_t ..." of a fix ave/time file; 0 if none.
 * @p line keeps it. */
static int series_header(FILE *fp, char *line, size_t len, int *lineno)
{
    while (fgets(line, (int)len, fp) != NULL) {
        (*lineno)++;
        if (strncmp(line, "# TimeStep", 10) == 0)
            return 1;
    }
    return 0;
}

/* The rows of a fix ave/time file as CSV rows of ncol columns; rows of
 * step 0 left out when skip0. */
static enum sd_status series_rows(FILE *fp, const char *in, int *lineno,
                                  int ncol, int skip0, FILE *out, int *rows,
                                  struct sd_error *err)
{
    char line[4096], *tok, *save;
    while (fgets(line, sizeof line, fp) != NULL) {
        char buf[4096];
        size_t used = 0;
        int k = 0;
        double step = 0.0;
        (*lineno)++;
        if (line[0] == '#')
            continue;
        save = NULL;
        for (tok = strtok_r(line, " \t\r\n", &save); tok != NULL;
             tok = strtok_r(NULL, " \t\r\n", &save), k++) {
            char *end;
            double v = strtod(tok, &end);
            if (*end != '\0' || !isfinite(v) || k >= ncol)
                SD_RETURN_ERROR(err, SD_EFORMAT,
                                "%s:%d: column %d '%s': not a finite number, "
                                "or more than %d columns",
                                in, *lineno, k + 1, tok, ncol);
            if (k == 0)
                step = v;
            if (k == 0)
                used += (size_t)snprintf(buf, sizeof buf, "%.0f", v);
            else
                used +=
                    (size_t)snprintf(buf + used, sizeof buf - used, ",%s", tok);
            if (used >= sizeof buf)
                SD_RETURN_ERROR(err, SD_EFORMAT, "%s:%d: row too long", in,
                                *lineno);
        }
        if (k == 0)
            continue;
        if (k != ncol)
            SD_RETURN_ERROR(err, SD_EFORMAT,
                            "%s:%d: %d columns, the header has %d", in, *lineno,
                            k, ncol);
        if (skip0 && step == 0.0)
            continue;
        fprintf(out, "%s\n", buf);
        (*rows)++;
    }
    return SD_OK;
}

/* series.txt of in.lmp as series.csv; for SS the row of step 0 from
 * series0.txt (@p in0, NULL if none), the setup at the tilt of step 0. */
static enum sd_status series_csv(const char *in0, const char *in,
                                 const char *out, struct sd_error *err)
{
    char line[4096], line0[4096], *tok, *save = NULL;
    struct sd_io_atomic a;
    int ncol = 0, rows = 0, lineno = 0, lineno0 = 0;
    enum sd_status st;
    FILE *fp0 = NULL, *fp = fopen(in, "r");
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s: %s", in, strerror(errno));
    if (!series_header(fp, line, sizeof line, &lineno)) {
        fclose(fp);
        SD_RETURN_ERROR(err, SD_EFORMAT,
                        "%s: no '# TimeStep ...' header (a fix ave/time "
                        "file of in.lmp)",
                        in);
    }
    if (in0 != NULL) {
        fp0 = fopen(in0, "r");
        if (fp0 == NULL || !series_header(fp0, line0, sizeof line0, &lineno0) ||
            strcmp(line0, line) != 0) {
            fclose(fp);
            if (fp0 != NULL)
                fclose(fp0);
            SD_RETURN_ERROR(err, SD_EFORMAT,
                            "%s: missing, or its columns are not those of %s",
                            in0, in);
        }
    }
    st = sd_io_atomic_open(&a, out, err);
    for (tok = strtok_r(line + 1, " \t\r\n", &save); tok != NULL && st == SD_OK;
         tok = strtok_r(NULL, " \t\r\n", &save), ncol++) {
        size_t k;
        for (k = 0; k < NSERIES && strcmp(series_map[k][0], tok) != 0; k++)
            ;
        if (k == NSERIES || (ncol == 0) != (k == 0)) {
            sd_io_atomic_abort(&a);
            st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                              "%s:%d: column '%s' is not one of in.lmp's", in,
                              lineno, tok);
        } else
            fprintf(a.fp, "%s%s", ncol ? "," : "", series_map[k][1]);
    }
    if (st == SD_OK) {
        fputc('\n', a.fp);
        if (fp0 != NULL)
            st = series_rows(fp0, in0, &lineno0, ncol, 0, a.fp, &rows, err);
        if (st == SD_OK)
            st = series_rows(fp, in, &lineno, ncol, fp0 != NULL, a.fp, &rows,
                             err);
        if (st == SD_OK && rows == 0)
            st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                              "%s: no rows (did LAMMPS run?)", in);
        if (st != SD_OK)
            sd_io_atomic_abort(&a);
        else
            st = sd_io_atomic_commit(&a, err);
    }
    fclose(fp);
    if (fp0 != NULL)
        fclose(fp0);
    return st;
}

enum sd_status sd_lammps_dump_to_xyz(const char *dump, enum sd_potential pot,
                                     const char *xyz, const char *forces,
                                     struct sd_error *err)
{
    struct dump d;
    struct sd_state *s = NULL;
    enum sd_status st = read_dump(dump, &d, err);
    if (st == SD_OK && forces != NULL && d.fx == NULL)
        st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                          "%s has no fx fy columns", dump);
    if (st == SD_OK)
        st = dump_state(&d, pot, &s, err);
    if (st == SD_OK)
        st = sd_io_write_xyz(xyz, s, err);
    if (st == SD_OK && forces != NULL)
        st = sd_io_write_forces(forces, d.N, d.fx, d.fy, err);
    sd_state_free(s);
    dump_free(&d);
    return st;
}

enum sd_status sd_lammps_import_dir(const char *dir, struct sd_error *err)
{
    char path[SD_PATH_MAX], out[SD_PATH_MAX], fout[SD_PATH_MAX];
    struct stat sb;
    int pot;
    enum sd_status st;
    path_in(path, sizeof path, dir, "initial.xyz");
    st = sd_io_xyz_potential(path, &pot, err);
    if (st != SD_OK)
        return sd_error_prefix(err, "the exported folder's initial.xyz");
    if (pot < 0)
        SD_RETURN_ERROR(err, SD_EFORMAT, "%s names no potential", path);
    path_in(path, sizeof path, dir, "lammps");
    if (mkdir(path, 0777) != 0 && errno != EEXIST)
        SD_RETURN_ERROR(err, SD_EIO, "cannot create %s: %s", path,
                        strerror(errno));
    path_in(path, sizeof path, dir, "final.dump");
    path_in(out, sizeof out, dir, "lammps/final.xyz");
    path_in(fout, sizeof fout, dir, "lammps/forces.csv");
    st = sd_lammps_dump_to_xyz(path, (enum sd_potential)pot, out, fout, err);
    if (st != SD_OK)
        return st;
    path_in(fout, sizeof fout, dir, "series0.txt");
    path_in(path, sizeof path, dir, "series.txt");
    path_in(out, sizeof out, dir, "lammps/series.csv");
    return series_csv(stat(fout, &sb) == 0 ? fout : NULL, path, out, err);
}
