/* softdisk ensemble under MPI (softdisk-mpi, built by make mpi): the ranks
 * of MPI_COMM_WORLD share the tasks of one plan, each doing one task at a
 * time in its own process through the library; rank 0 reduces and prints
 * what softdisk ensemble prints (docs/ensemble.md). Compiled into
 * softdisk-mpi only: softdisk itself has no MPI in it. */
#include "app.h"

#include <mpi.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef _OPENMP
#include <omp.h>
#endif

/* The counters of rank 0's window: one per phase, so neither is reset. */
#define SLOT_PACKINGS 0
#define SLOT_MEMBERS 1
#define NSLOTS 2

const char *const app_usage_ensemble_mpi =
    "usage: mpirun -n K softdisk-mpi ensemble SCENE.ini [seeds=S1:S2,...]\n"
    "                [ns=N1,N2,...] [rates=r1,r2,...] [key=value ...]\n"
    "                [--force] [--quiet] [--dry-run [--ranks K]]\n"
    "\n"
    "softdisk ensemble with its tasks shared among the K ranks of an MPI\n"
    "job (srun under Slurm): the same folders, files and printed output\n"
    "as 'softdisk ensemble' (see its --help in softdisk), byte for byte,\n"
    "for any K. Every rank plans the ensemble (rank 0 first: it writes\n"
    "the folders); the packings, then the members, most expensive first,\n"
    "go to whichever rank asks next for work (a counter on rank 0, which\n"
    "runs tasks too); each rank runs one task at a time with one OpenMP\n"
    "thread, or OMP_NUM_THREADS threads when that is set. Rank 0 reduces\n"
    "and prints; the other ranks print only messages on stderr. --jobs is\n"
    "refused: the ranks are the processes. --dry-run (on rank 0) gives the\n"
    "wall time on K = the ranks of the job, or on --ranks K. Run again, it\n"
    "skips finished members and resumes unfinished ones.\n"
    "SIGTERM, SIGINT and SIGUSR1 make the running members checkpoint and\n"
    "stop. mpirun passes SIGUSR1 on to the ranks at once; on SIGTERM or\n"
    "SIGINT it passes SIGTERM on 1 s later, ends the job 1 s after that\n"
    "and exits with 1 (mpirun --mca odls_base_sigkill_timeout S: S s).\n"
    "Exit status, rank 0's (mpirun and srun pass on a rank's non-zero\n"
    "status): 0 done, 1 a failure (members that failed: failures.txt), 2\n"
    "bad parameters, 3 stopped (run the same command again to resume).\n";

/* This rank in the job. */
struct world {
    int rank, size;
    char who[48]; /* " (rank r of K)", after each line on the log */
    MPI_Win win;  /* the counters, in rank 0's memory */
};

/* A failed task's message, as it travels to rank 0. */
struct failure {
    uint64_t task;
    char msg[SD_ERROR_MSG_LEN];
};

/* Wait for a non-blocking operation, sleeping 2 ms between tests: a
 * rank that waits for the others leaves its core to them, where a
 * blocking call would poll at full speed. */
static void wait_for(MPI_Request *req)
{
    int done = 0;
    MPI_Test(req, &done, MPI_STATUS_IGNORE);
    while (!done) {
        struct timespec ts = {0, 2000000};
        nanosleep(&ts, NULL);
        MPI_Test(req, &done, MPI_STATUS_IGNORE);
    }
}

/* Rank 0's @p v, on every rank. */
static int share_int(int v)
{
    MPI_Request req;
    MPI_Ibcast(&v, 1, MPI_INT, 0, MPI_COMM_WORLD, &req);
    wait_for(&req);
    return v;
}

/* The largest of every rank's @p v[0, n), on every rank. */
static void max_ints(int *v, int n)
{
    int in[4];
    MPI_Request req;
    SD_ASSERT(n <= 4);
    memcpy(in, v, (size_t)n * sizeof *v);
    MPI_Iallreduce(in, v, n, MPI_INT, MPI_MAX, MPI_COMM_WORLD, &req);
    wait_for(&req);
}

static uint64_t fnv(uint64_t h, const void *data, size_t n)
{
    const unsigned char *c = data;
    size_t k;
    for (k = 0; k < n; k++)
        h = (h ^ c[k]) * 1099511628211u;
    return h;
}

/* A fingerprint of the plan: the counts and, per task in order, its
 * curve, job, mode and folder. Ranks that reach the same fingerprint
 * share out the same tasks. */
static uint64_t fingerprint(const struct sd_ensemble_plan *plan)
{
    uint64_t h = 14695981039346656037u, v[4];
    size_t i;
    v[0] = plan->ntasks;
    v[1] = plan->npack;
    v[2] = plan->members;
    v[3] = plan->finished;
    h = fnv(h, v, sizeof v);
    for (i = 0; i < plan->ntasks; i++) {
        const struct sd_ensemble_task *t = &plan->tasks[i];
        const char *path = sd_ensemble_task_path(plan, i);
        v[0] = t->curve;
        v[1] = t->job;
        v[2] = (uint64_t)t->packing;
        v[3] = plan->sweep
                   ? 0u
                   : (uint64_t)plan->curves[t->curve]->jobs[t->job].mode;
        h = fnv(h, v, sizeof v);
        h = fnv(h, path, strlen(path) + 1);
    }
    return h;
}

/* This rank's command line and plan (dry: plan only, write nothing). */
static int plan_here(int argc, char **argv, int dry, struct sd_params *p,
                     struct app_ensemble_args *a,
                     struct sd_ensemble_control *ctl,
                     struct sd_ensemble_plan **plan)
{
    struct sd_error err;
    int code = app_ensemble_args(argc, argv, p, a);
    sd_error_clear(&err);
    app_ensemble_control(a, ctl);
    if (code == EXIT_SUCCESS && a->jobs > 0) {
        fprintf(stderr,
                "softdisk ensemble: --jobs %zu: under MPI the ranks "
                "are the processes, one task at a time each: give "
                "their number to mpirun -n or srun -n instead\n",
                a->jobs);
        code = EXIT_USAGE;
    }
    if (code != EXIT_SUCCESS)
        return code;
    ctl->dry_run = ctl->dry_run || dry;
    *plan = sd_ensemble_plan_alloc();
    if (*plan == NULL || sd_ensemble_plan_make(p, ctl, *plan, &err) != SD_OK) {
        fprintf(stderr, "softdisk ensemble: %s\n",
                *plan == NULL ? "no memory for the plan" : err.msg);
        return err.code == SD_EINVAL ? EXIT_USAGE : EXIT_FAILURE;
    }
    ctl->dry_run = a->dry;
    return EXIT_SUCCESS;
}

/* Every rank's plan: rank 0's first (it makes the folders and writes the
 * parameter files), then, once it is there, the others' without writing;
 * all must reach rank 0's fingerprint. *dry says on every rank that this
 * is a --dry-run (rank 0's alone). The exit status, the same on every
 * rank. */
static int plan_all(const struct world *w, int argc, char **argv, int *dry,
                    struct sd_params *p, struct app_ensemble_args *a,
                    struct sd_ensemble_control *ctl,
                    struct sd_ensemble_plan **plan)
{
    uint64_t mine = 0, theirs = 0;
    MPI_Request req;
    int code = EXIT_SUCCESS, bad[2];
    if (w->rank == 0)
        code = plan_here(argc, argv, 0, p, a, ctl, plan);
    code = share_int(code);
    *dry = share_int(w->rank == 0 && code == EXIT_SUCCESS && a->dry);
    if (code != EXIT_SUCCESS || *dry)
        return code;
    if (w->rank != 0) {
        code = plan_here(argc, argv, 1, p, a, ctl, plan);
        if (code != EXIT_SUCCESS)
            fprintf(stderr,
                    "softdisk ensemble: rank %d of %d cannot plan "
                    "what rank 0 planned (see above)\n",
                    w->rank, w->size);
    }
    if (code == EXIT_SUCCESS)
        mine = theirs = fingerprint(*plan);
    MPI_Ibcast(&theirs, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD, &req);
    wait_for(&req);
    if (code == EXIT_SUCCESS && mine != theirs)
        fprintf(stderr,
                "softdisk ensemble: rank %d of %d planned other tasks "
                "than rank 0: every rank must see the same files "
                "under out = %s\n",
                w->rank, w->size, p->out);
    bad[0] = code != EXIT_SUCCESS || mine != theirs;
    bad[1] = code;
    max_ints(bad, 2);
    if (bad[0] && w->rank == 0)
        fprintf(stderr, "softdisk ensemble: the ranks do not share one plan; "
                        "nothing was run\n");
    return bad[0] ? (bad[1] ? bad[1] : EXIT_FAILURE) : EXIT_SUCCESS;
}

/* The counter of @p slot before adding @p add to it, atomically. */
static long take(const struct world *w, int slot, long add)
{
    long old = 0;
    MPI_Fetch_and_op(&add, &old, MPI_LONG, 0, slot, MPI_SUM, w->win);
    MPI_Win_flush(0, w->win);
    return old;
}

/* Tasks [first, last) of the plan, as many as this rank gets: each
 * ticket of the phase's counter is the next task in the plan's order.
 * A stop (a signal, or a task that checkpointed on one) pushes the
 * counter past the end, so no rank starts another task of the phase.
 * @return 1 if stopped */
static int run_phase(const struct world *w, const struct sd_ensemble_plan *plan,
                     const struct sd_ensemble_control *ctl, int slot,
                     size_t first, size_t last, char **why)
{
    const long span = (long)(last - first);
    for (;;) {
        struct sd_error err;
        enum sd_status st;
        double t0;
        long t;
        if (*ctl->stop) {
            take(w, slot, span);
            return 1;
        }
        t = take(w, slot, 1);
        if (t >= span)
            return 0;
        app_ensemble_started(plan, ctl, first + (size_t)t, w->who);
        sd_error_clear(&err);
        t0 = app_now();
        st = app_ensemble_task(plan, ctl, why, first + (size_t)t, &err);
        app_ensemble_ended(plan, ctl, first + (size_t)t, st,
                           err.msg[0] ? err.msg : "the run failed",
                           app_now() - t0, why, w->who);
        if (st == SD_CONTINUE) {
            take(w, slot, span);
            return 1;
        }
    }
}

/* Every rank's failures into every rank's @p why (each rank's own
 * stay): the packings' before the members that need them, all of them
 * before rank 0 reduces. */
static void share_failures(const struct world *w,
                           const struct sd_ensemble_plan *plan, char **why)
{
    struct failure *mine = NULL, *all = NULL;
    int n = 0, total = 0, r, size, *bytes, *at;
    MPI_Request req;
    size_t i;
    for (i = 0; i < plan->ntasks; i++)
        n += why[i] != NULL;
    mine = calloc(n ? (size_t)n : 1, sizeof *mine);
    bytes = calloc((size_t)w->size, sizeof *bytes);
    at = calloc((size_t)w->size, sizeof *at);
    SD_ASSERT(mine != NULL && bytes != NULL && at != NULL);
    for (i = 0, n = 0; i < plan->ntasks; i++)
        if (why[i] != NULL) {
            mine[n].task = i;
            snprintf(mine[n++].msg, sizeof mine->msg, "%s", why[i]);
        }
    size = n * (int)sizeof *mine;
    MPI_Iallgather(&size, 1, MPI_INT, bytes, 1, MPI_INT, MPI_COMM_WORLD, &req);
    wait_for(&req);
    for (r = 0; r < w->size; r++) {
        at[r] = total;
        total += bytes[r];
    }
    all = malloc(total ? (size_t)total : 1);
    SD_ASSERT(all != NULL);
    MPI_Iallgatherv(mine, size, MPI_BYTE, all, bytes, at, MPI_BYTE,
                    MPI_COMM_WORLD, &req);
    wait_for(&req);
    for (r = 0; r < total / (int)sizeof *all; r++) {
        const struct failure *f = &all[r];
        if (f->task < plan->ntasks && why[f->task] == NULL) {
            why[f->task] = malloc(strlen(f->msg) + 1);
            if (why[f->task] != NULL)
                strcpy(why[f->task], f->msg);
        }
    }
    free(mine);
    free(all);
    free(bytes);
    free(at);
}

/* The packings, then the members, shared out; @p why gets every task's
 * failure. SD_CONTINUE if a rank was stopped, else SD_OK. */
static enum sd_status run_all(struct world *w,
                              const struct sd_ensemble_plan *plan,
                              const struct sd_ensemble_control *ctl, char **why)
{
    long *base = NULL;
    int stopped = 0, k;
    MPI_Request req;
    MPI_Win_allocate(w->rank == 0 ? NSLOTS * (MPI_Aint)sizeof(long) : 0,
                     (int)sizeof(long), MPI_INFO_NULL, MPI_COMM_WORLD, &base,
                     &w->win);
    if (w->rank == 0) {
        MPI_Win_lock(MPI_LOCK_EXCLUSIVE, 0, 0, w->win);
        for (k = 0; k < NSLOTS; k++)
            base[k] = 0;
        MPI_Win_unlock(0, w->win);
    }
    MPI_Ibarrier(MPI_COMM_WORLD, &req);
    wait_for(&req);
    MPI_Win_lock_all(0, w->win);
    stopped = run_phase(w, plan, ctl, SLOT_PACKINGS, 0, plan->npack, why);
    stopped = stopped || *ctl->stop;
    /* Every packing is made, and every rank knows which failed, before
     * any member starts from one. */
    max_ints(&stopped, 1);
    share_failures(w, plan, why);
    if (!stopped) {
        stopped = run_phase(w, plan, ctl, SLOT_MEMBERS, plan->npack,
                            plan->ntasks, why);
        stopped = stopped || *ctl->stop;
        max_ints(&stopped, 1);
        share_failures(w, plan, why);
    }
    MPI_Win_unlock_all(w->win);
    MPI_Win_free(&w->win);
    return stopped ? SD_CONTINUE : SD_OK;
}

int app_mpi_ensemble(int argc, char **argv)
{
    struct world w;
    struct sd_params p;
    struct sd_error err;
    struct app_ensemble_args a;
    struct sd_ensemble_control ctl;
    struct sd_ensemble_plan *plan = NULL;
    enum sd_status st = SD_OK;
    char **why = NULL;
    int k, provided, dry = 0, code = EXIT_SUCCESS;
    size_t i;
    MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &w.size);
    snprintf(w.who, sizeof w.who, " (rank %d of %d)", w.rank, w.size);
    /* One thread per rank, the ranks using the cores, unless the job
     * gives each rank more (OMP_NUM_THREADS): no result depends on it. */
#ifdef _OPENMP
    if (getenv("OMP_NUM_THREADS") == NULL)
        omp_set_num_threads(1);
#endif
    for (k = 1; k < argc; k++)
        if (strcmp(argv[k], "--help") == 0 || strcmp(argv[k], "-h") == 0) {
            MPI_Finalize();
            if (w.rank == 0)
                fputs(app_usage_ensemble_mpi, stdout);
            return EXIT_SUCCESS;
        }
    sd_error_clear(&err);
    if (sd_params_init(&p, &err) != SD_OK) {
        fprintf(stderr, "softdisk ensemble: %s\n", err.msg);
        MPI_Abort(MPI_COMM_WORLD, EXIT_FAILURE);
    }
    memset(&a, 0, sizeof a);
    code = plan_all(&w, argc, argv, &dry, &p, &a, &ctl, &plan);
    if (code == EXIT_SUCCESS && !dry) {
        why = calloc(plan->ntasks ? plan->ntasks : 1, sizeof *why);
        SD_ASSERT(why != NULL);
        /* SIGUSR1 too: mpirun passes it on to every rank and lets them
         * end, where on SIGTERM and SIGINT it ends the job itself a
         * second later (docs/ensemble.md). */
        app_ensemble_catch_signal(SIGINT);
        app_ensemble_catch_signal(SIGTERM);
        app_ensemble_catch_signal(SIGUSR1);
        st = run_all(&w, plan, &ctl, why);
    }
    /* Stopped, rank 0 says so at once: mpirun, stopping the job on
     * SIGTERM, may end it before MPI_Finalize returns. */
    if (code == EXIT_SUCCESS && w.rank == 0 && !dry && st == SD_CONTINUE)
        code = app_ensemble_report(&p, plan, &ctl, st, NULL, &err);
    /* The rest is rank 0's alone, without MPI: the reductions and the
     * dry run need no other rank, and gnuplot is started by fork, which
     * some MPI networks do not allow while MPI is on. The job's exit
     * status is rank 0's (mpirun and srun pass on a rank's non-zero
     * status). */
    MPI_Finalize();
    if (code == EXIT_SUCCESS && w.rank == 0 && dry)
        code =
            app_ensemble_dry_run(&p, plan, a.ranks ? a.ranks : (size_t)w.size);
    else if (code == EXIT_SUCCESS && w.rank == 0 && st == SD_OK)
        code = app_ensemble_report(&p, plan, &ctl, st, (const char *const *)why,
                                   &err);
    for (i = 0; why != NULL && i < plan->ntasks; i++)
        free(why[i]);
    free(why);
    sd_ensemble_plan_free(plan);
    sd_params_free(&p);
    return code;
}
