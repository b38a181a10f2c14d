/* Throughput of the stepping: particle-steps per second and peak memory per
 * disk for one scene, potential, integrator and N (make bench runs it many
 * times; docs/performance.md).
 *
 *   bench --n N --scene ss|cpv --potential harmonic|hertzian
 *         --integrator euler|heun [--steps S] [--reorder R] [--base DIR]
 *         [--write FILE.xyz]
 *
 * The scene is the issue's: phi = 0.90, SS gdot = 1e-3 (Lees-Edwards), CPV
 * vpar = 1e-3, dt = 0.1, skin 0.4. N = 1024 is its own FIRE packing; larger
 * N are an m x m tiling of a 4096-disk FIRE packing (N = 4096 m^2, cached in
 * DIR as base-POT.xyz), with the labels shuffled so that memory order is
 * as unrelated to space as in a fresh packing. Threads: OMP_NUM_THREADS.
 *
 * Timed: 'steps' steps of sd_integrate_forces + sd_integrate_advance after
 * 10 untimed ones (the first sorts the disks when reordering is on), with
 * no sampling (the run's measurement rows cost O(N) per sample on top).
 * Prints one CSV row (header with --header). */
#include "softdisk/force.h"
#include "softdisk/integrate.h"
#include "softdisk/io.h"
#include "softdisk/packing.h"
#include "softdisk/par.h"
#include "softdisk/rng.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void die(const char *what, const struct sd_error *err)
{
    fprintf(stderr, "bench: %s: %s\n", what, err != NULL ? err->msg : "");
    exit(1);
}

static struct sd_state *packing(size_t N, enum sd_potential pot)
{
    struct sd_packing_params par;
    struct sd_packing_report rep;
    struct sd_state *s = NULL;
    struct sd_error err;
    sd_packing_defaults(&par);
    par.N = N;
    par.phi = 0.9;
    par.potential = pot;
    par.seed = 1;
    if (sd_packing_make(&par, &s, &rep, NULL, &err) != SD_OK)
        die("packing", &err);
    return s;
}

/* The 4096-disk base packing, made once and kept in dir. */
static struct sd_state *base(const char *dir, enum sd_potential pot)
{
    char path[1024];
    struct sd_state *s = NULL;
    struct sd_error err;
    snprintf(path, sizeof path, "%s/base-%s.xyz", dir,
             sd_potential_name(pot));
    if (sd_io_read_xyz(path, (int)pot, &s, &err) == SD_OK)
        return s;
    s = packing(4096, pot);
    if (sd_io_write_xyz(path, s, &err) != SD_OK)
        die(path, &err);
    return s;
}

/* m x m copies of b, labels shuffled by a fixed-seed Fisher-Yates. */
static struct sd_state *tile(const struct sd_state *b, size_t m)
{
    const size_t nb = b->N, N = nb * m * m;
    struct sd_state *s = sd_state_alloc(N);
    struct sd_error err;
    uint32_t *perm = malloc(N * sizeof *perm);
    uint64_t z = 0x243F6A8885A308D3u;
    size_t a, c, i, k = 0;
    if (s == NULL || perm == NULL)
        die("no memory", NULL);
    for (a = 0; a < m; a++)
        for (c = 0; c < m; c++)
            for (i = 0; i < nb; i++, k++) {
                s->a[k] = b->a[i];
                s->x[k] = b->x[i] + (double)a * b->box.L;
                s->y[k] = b->y[i] + (double)c * b->box.L;
            }
    if (sd_box_init(&s->box, b->box.L * (double)m, 0, &err) != SD_OK)
        die("box", &err);
    s->potential = b->potential;
    for (i = 0; i < N; i++)
        perm[i] = (uint32_t)i;
    for (i = N - 1; i > 0; i--) {
        uint32_t t;
        z = z * 6364136223846793005u + 1442695040888963407u;
        k = (size_t)((z >> 33) % (i + 1));
        t = perm[i];
        perm[i] = perm[k];
        perm[k] = t;
    }
    if (sd_state_permute(s, perm, &err) != SD_OK)
        die("shuffle", &err);
    /* The shuffled order is the labelling: forget the old labels. */
    free(s->id);
    s->id = NULL;
    free(perm);
    return s;
}

/* The timed steps, a function of its own so that callgrind can count it
 * alone (--toggle-collect=timed_steps). */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static void timed_steps(struct sd_integrate *in, struct sd_state *s,
                        const struct sd_drive *d, size_t steps)
{
    struct sd_error err;
    size_t m;
    for (m = 0; m < steps; m++)
        if (sd_integrate_forces(in, s, d, 0, &err) != SD_OK ||
            sd_integrate_advance(in, s, d, &err) != SD_OK)
            die("step", &err);
}

int main(int argc, char **argv)
{
    size_t N = 1024, steps = 0, m;
    const char *scene = "ss", *potname = "harmonic", *method = "heun";
    const char *dir = "build/bench", *write = NULL;
    unsigned reorder = 8;
    int k, header = 0;
    enum sd_potential pot;
    enum sd_integrator meth;
    struct sd_state *s;
    struct sd_integrate *in;
    struct sd_drive d;
    struct sd_error err;
    struct rusage ru;
    double t0, t1, setup;
    uint64_t evals0, reb0;
    for (k = 1; k < argc; k++) {
        const char *a = argv[k], *v = k + 1 < argc ? argv[k + 1] : NULL;
        if (strcmp(a, "--header") == 0) {
            header = 1;
            continue;
        }
        if (v == NULL) {
            fprintf(stderr, "bench: %s needs a value\n", a);
            return 1;
        }
        k++;
        if (strcmp(a, "--n") == 0)
            N = (size_t)strtoull(v, NULL, 10);
        else if (strcmp(a, "--scene") == 0)
            scene = v;
        else if (strcmp(a, "--potential") == 0)
            potname = v;
        else if (strcmp(a, "--integrator") == 0)
            method = v;
        else if (strcmp(a, "--steps") == 0)
            steps = (size_t)strtoull(v, NULL, 10);
        else if (strcmp(a, "--reorder") == 0)
            reorder = (unsigned)strtoul(v, NULL, 10);
        else if (strcmp(a, "--base") == 0)
            dir = v;
        else if (strcmp(a, "--write") == 0)
            write = v;
        else {
            fprintf(stderr, "bench: unknown option %s\n", a);
            return 1;
        }
    }
    if (header) {
        printf("scene,potential,integrator,n,threads,reorder_every,steps,"
               "seconds[s],particle_steps_per_s[1/s],"
               "force_evals_per_step,rebuilds_per_1000_steps,"
               "setup_seconds[s],peak_rss[KiB],bytes_per_disk[B],"
               "force_kernel\n");
        return 0;
    }
    if (sd_potential_parse(potname, &pot, &err) != SD_OK)
        die("potential", &err);
    if (sd_integrate_parse(method, &meth, &err) != SD_OK)
        die("integrator", &err);
    if (strcmp(scene, "ss") != 0 && strcmp(scene, "cpv") != 0)
        die("scene must be ss or cpv", NULL);
    t0 = now();
    if (N == 1024) {
        s = packing(N, pot);
    } else {
        struct sd_state *b = base(dir, pot);
        m = (size_t)(sqrt((double)N / 4096.0) + 0.5);
        if (m * m * 4096 != N)
            die("N must be 1024 or 4096 m^2", NULL);
        s = tile(b, m);
        sd_state_free(b);
    }
    memset(&d, 0, sizeof d);
    if (strcmp(scene, "ss") == 0) {
        s->box.lees_edwards = 1;
        d.scene = &sd_scene_ss;
        d.gdot = 1e-3;
    } else {
        gsl_rng *r = sd_rng_alloc(1, SD_RNG_DIRECTIONS, &err);
        s->nx = malloc(N * sizeof *s->nx);
        s->ny = malloc(N * sizeof *s->ny);
        if (r == NULL || s->nx == NULL || s->ny == NULL ||
            sd_rng_directions(r, N, s->nx, s->ny, &err) != SD_OK)
            die("directions", &err);
        gsl_rng_free(r);
        d.scene = &sd_scene_cpv;
        d.vpar = 1e-3;
        d.nx = s->nx;
        d.ny = s->ny;
    }
    if (write != NULL) {
        if (sd_io_write_xyz(write, s, &err) != SD_OK)
            die(write, &err);
        sd_state_free(s);
        return 0;
    }
    in = sd_integrate_alloc(s, meth, 0.1, 0.4, &err);
    if (in == NULL)
        die("integrator", &err);
    in->reorder_every = reorder;
    if (steps == 0)
        steps = (size_t)fmax(1e7 / (double)N, 400.0);
    for (k = 0; k < 10; k++)
        if (sd_integrate_forces(in, s, &d, 0, &err) != SD_OK ||
            sd_integrate_advance(in, s, &d, &err) != SD_OK)
            die("step", &err);
    setup = now() - t0;
    evals0 = in->evaluations;
    reb0 = in->cells->rebuilds;
    t0 = now();
    timed_steps(in, s, &d, steps);
    t1 = now();
    getrusage(RUSAGE_SELF, &ru);
    printf("%s,%s,%s,%zu,%d,%u,%zu,%.6g,%.6g,%.3g,%.4g,%.3g,%ld,%.1f,%s\n",
           scene, potname, method, N, sd_par_threads(), reorder, steps,
           t1 - t0, (double)N * (double)steps / (t1 - t0),
           (double)(in->evaluations - evals0) / (double)steps,
           1000.0 * (double)(in->cells->rebuilds - reb0) / (double)steps,
           setup, ru.ru_maxrss, 1024.0 * (double)ru.ru_maxrss / (double)N,
           sd_force_kernel_name(in->f1->kernel));
    sd_integrate_free(in);
    sd_state_free(s);
    return 0;
}
