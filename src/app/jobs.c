/* Tasks as processes of their own: started at most J at a time, waited
 * for, stopped on a signal (the library plans and does each task; the
 * application runs them side by side). Used by flowcurve and ensemble. */
#include "app.h"

#include <errno.h>
#include <signal.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

/* Exit codes of a task's process: a failure with status st exits with
 * CHILD_FAILED + st. */
#define CHILD_OK 0
#define CHILD_STOPPED 3
#define CHILD_FAILED 10

/* Most processes at once. */
#define POOL_MAX 256

double app_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

size_t app_cores(void)
{
    long c = sysconf(_SC_NPROCESSORS_ONLN);
    return c > 0 ? (size_t)c : 1;
}

/* A process at work. */
struct proc {
    size_t task;
    pid_t pid;
    int fd; /* read end of its message pipe */
    double t0;
};

/* The task's work in its own process; the exit code; a failure's message
 * goes to @p fd. */
static int child_work(const struct app_pool *pool, size_t task, int fd)
{
    struct sd_error err;
    enum sd_status st;
    sd_error_clear(&err);
    /* One thread per process: the processes use the cores. */
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
    setenv("OMP_NUM_THREADS", "1", 1);
    st = pool->work(pool->ctx, task, &err);
    if (st == SD_CONTINUE)
        return CHILD_STOPPED;
    if (st == SD_OK)
        return CHILD_OK;
    {
        /* A message that cannot be passed on still leaves the status. */
        ssize_t w = write(fd, err.msg, strlen(err.msg));
        (void)w;
    }
    return CHILD_FAILED + (int)st;
}

static enum sd_status launch(struct proc *pr, const struct app_pool *pool,
                             size_t task, struct sd_error *err)
{
    int fds[2];
    if (pipe(fds) != 0)
        SD_RETURN_ERROR(err, SD_EIO, "cannot make a pipe: %s", strerror(errno));
    if (pool->log != NULL)
        fflush(pool->log);
    fflush(stdout);
    pr->task = task;
    pr->t0 = app_now();
    pr->pid = fork();
    if (pr->pid < 0) {
        close(fds[0]);
        close(fds[1]);
        SD_RETURN_ERROR(err, SD_EIO, "cannot start a process: %s",
                        strerror(errno));
    }
    if (pr->pid == 0) {
        /* The child ends here, never returning into the caller's code;
         * _exit leaves the parent's stdio buffers alone. */
        int code;
        close(fds[0]);
        code = child_work(pool, task, fds[1]);
        close(fds[1]);
        _exit(code);
    }
    close(fds[1]);
    pr->fd = fds[0];
    return SD_OK;
}

/* Wait for one of the @p nrun processes (for it, not for any child); it
 * is moved to *done. @p code gets its exit code and @p msg its message. */
static enum sd_status reap(struct proc *run, size_t nrun, struct proc *done,
                           int *code, char *msg, size_t msglen,
                           struct sd_error *err)
{
    for (;;) {
        int status = 0;
        size_t a;
        ssize_t got;
        pid_t pid = 0;
        /* Poll the tasks' own processes in turn: the caller may have
         * other children (gnuplot), which are not ours to reap. */
        for (a = 0; a < nrun; a++) {
            pid = waitpid(run[a].pid, &status, WNOHANG);
            if (pid != 0)
                break;
        }
        if (pid == 0) {
            struct timespec ts = {0, 20000000};
            nanosleep(&ts, NULL);
            continue;
        }
        if (pid < 0) {
            if (errno == EINTR)
                continue;
            SD_RETURN_ERROR(err, SD_EIO, "waiting for the runs: %s",
                            strerror(errno));
        }
        *done = run[a];
        run[a] = run[nrun - 1];
        got = read(done->fd, msg, msglen - 1);
        msg[got > 0 ? (size_t)got : 0] = '\0';
        close(done->fd);
        if (WIFEXITED(status))
            *code = WEXITSTATUS(status);
        else {
            *code = CHILD_FAILED + (int)SD_EIO;
            if (msg[0] == '\0')
                snprintf(msg, msglen, "the process was killed by signal %d",
                         WIFSIGNALED(status) ? WTERMSIG(status) : 0);
        }
        return SD_OK;
    }
}

/* The status a failed task's exit code stands for. */
static enum sd_status failure_status(int code)
{
    return code > CHILD_FAILED && code <= CHILD_FAILED + 9
               ? (enum sd_status)(code - CHILD_FAILED)
               : SD_EIO;
}

/* A finished process: its outcome to the caller, and the pool's state. */
static void settle(const struct app_pool *pool, const struct proc *done,
                   int code, const char *msg, int *stopped, char *first_msg,
                   enum sd_status *first_st)
{
    const double secs = app_now() - done->t0;
    if (code == CHILD_STOPPED) {
        *stopped = 1;
        if (pool->ended != NULL)
            pool->ended(pool->ctx, done->task, SD_CONTINUE, "", secs);
        return;
    }
    if (code == CHILD_OK) {
        if (pool->ended != NULL)
            pool->ended(pool->ctx, done->task, SD_OK, "", secs);
        return;
    }
    if (pool->ended != NULL)
        pool->ended(pool->ctx, done->task, failure_status(code),
                    msg[0] ? msg : "the run failed", secs);
    if (first_msg[0] == '\0') {
        snprintf(first_msg, SD_ERROR_MSG_LEN, "%s",
                 msg[0] ? msg : "the run failed");
        *first_st = failure_status(code);
    }
}

enum sd_status app_pool_run(const struct app_pool *pool, size_t first,
                            size_t last, struct sd_error *err)
{
    struct proc run[POOL_MAX];
    size_t nrun = 0, next = first, J = pool->jobs ? pool->jobs : app_cores();
    enum sd_status st = SD_OK, first_st = SD_OK;
    int stopped = 0, signalled = 0;
    char first_msg[SD_ERROR_MSG_LEN] = "";
    if (J > POOL_MAX)
        J = POOL_MAX;
    while (next < last || nrun > 0) {
        struct proc done;
        char msg[SD_ERROR_MSG_LEN];
        int code = 0;
        const int halt = stopped ||
                         (!pool->keep_going && first_msg[0] != '\0') ||
                         (pool->stop != NULL && *pool->stop);
        while (!halt && nrun < J && next < last) {
            st = launch(&run[nrun], pool, next, err);
            if (st != SD_OK)
                break;
            if (pool->started != NULL)
                pool->started(pool->ctx, next);
            nrun++;
            next++;
        }
        if (st != SD_OK || nrun == 0) {
            if (halt || st != SD_OK)
                break;
            continue;
        }
        if (halt && !signalled && pool->stop != NULL && *pool->stop) {
            size_t a;
            /* Ask the running ones to checkpoint and stop. */
            for (a = 0; a < nrun; a++)
                kill(run[a].pid, SIGTERM);
            signalled = 1;
        }
        st = reap(run, nrun, &done, &code, msg, sizeof msg, err);
        if (st != SD_OK)
            break;
        nrun--;
        settle(pool, &done, code, msg, &stopped, first_msg, &first_st);
    }
    /* Whatever happened, no process of ours is left running. */
    while (nrun > 0) {
        struct proc done;
        char msg[SD_ERROR_MSG_LEN];
        int code;
        struct sd_error e2;
        if (reap(run, nrun, &done, &code, msg, sizeof msg, &e2) != SD_OK)
            break;
        nrun--;
    }
    if (st != SD_OK)
        return st;
    if (first_msg[0] != '\0' && !pool->keep_going)
        return sd_error_set(err, first_st, __FILE__, __LINE__, "%s", first_msg);
    if (stopped || (pool->stop != NULL && *pool->stop))
        return SD_CONTINUE;
    return SD_OK;
}

/* The flow curve's tasks are its plan's jobs. */
struct fc_ctx {
    const struct sd_flowcurve_plan *plan;
    const struct sd_params *p;
    const struct sd_flowcurve_control *ctl;
};

static enum sd_status fc_work(void *ctx, size_t i, struct sd_error *err)
{
    const struct fc_ctx *c = ctx;
    return sd_flowcurve_job_do(c->plan, &c->plan->jobs[i], c->ctl, err);
}

static void fc_started(void *ctx, size_t i)
{
    const struct fc_ctx *c = ctx;
    if (c->ctl->verbose && c->plan->jobs[i].mode != SD_FLOWCURVE_PACK)
        sd_flowcurve_job_note(c->plan, &c->plan->jobs[i], c->p, c->ctl->log);
}

static void fc_ended(void *ctx, size_t i, enum sd_status st, const char *msg,
                     double seconds)
{
    const struct fc_ctx *c = ctx;
    (void)msg;
    if (st == SD_OK && c->ctl->verbose && c->ctl->log != NULL &&
        c->plan->jobs[i].mode != SD_FLOWCURVE_PACK)
        fprintf(c->ctl->log, "flowcurve: %s done in %.1f s\n",
                c->plan->jobs[i].dir, seconds);
}

enum sd_status app_flowcurve_jobs(const struct sd_flowcurve_plan *plan,
                                  const struct sd_params *p,
                                  const struct sd_flowcurve_control *ctl,
                                  struct sd_error *err)
{
    struct fc_ctx c = {plan, p, ctl};
    struct app_pool pool;
    size_t first = 0;
    enum sd_status st;
    memset(&pool, 0, sizeof pool);
    pool.jobs = ctl->jobs;
    pool.stop = ctl->stop;
    pool.log = ctl->log;
    pool.ctx = &c;
    pool.work = fc_work;
    pool.started = fc_started;
    pool.ended = fc_ended;
    if (pool.jobs > SD_FLOWCURVE_MAX)
        pool.jobs = SD_FLOWCURVE_MAX;
    /* The packing first, alone: every run starts from it. */
    if (plan->make_packing) {
        if (ctl->verbose)
            sd_flowcurve_job_note(plan, &plan->jobs[0], p, ctl->log);
        st = app_pool_run(&pool, 0, 1, err);
        if (st != SD_OK)
            return st;
        first = 1;
    }
    if (ctl->verbose)
        sd_flowcurve_skip_notes(plan, ctl->log);
    return app_pool_run(&pool, first, plan->njobs, err);
}
