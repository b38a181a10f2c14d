/* The jobs of a flow curve as processes of their own: started at most J
 * at a time, waited for, stopped on a signal (the library plans and does
 * each job; the application runs them side by side). */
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

/* Exit codes of a job's process: a failure with status st exits with
 * CHILD_FAILED + st. */
#define CHILD_OK 0
#define CHILD_STOPPED 3
#define CHILD_FAILED 10

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* A process at work. */
struct proc {
    const struct sd_flowcurve_job *job;
    pid_t pid;
    int fd; /* read end of its message pipe */
    double t0;
};

/* The job's work in its own process; the exit code; a failure's message
 * goes to @p fd. */
static int child_work(const struct sd_flowcurve_plan *plan,
                      const struct sd_flowcurve_job *job,
                      const struct sd_flowcurve_control *ctl, int fd)
{
    struct sd_error err;
    enum sd_status st;
    sd_error_clear(&err);
    /* One thread per process: the processes use the cores. */
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
    setenv("OMP_NUM_THREADS", "1", 1);
    st = sd_flowcurve_job_do(plan, job, ctl, &err);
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

static enum sd_status launch(struct proc *pr,
                             const struct sd_flowcurve_plan *plan,
                             const struct sd_flowcurve_job *job,
                             const struct sd_flowcurve_control *ctl,
                             struct sd_error *err)
{
    int fds[2];
    if (pipe(fds) != 0)
        SD_RETURN_ERROR(err, SD_EIO, "cannot make a pipe: %s", strerror(errno));
    if (ctl->log != NULL)
        fflush(ctl->log);
    fflush(stdout);
    pr->job = job;
    pr->t0 = now_seconds();
    pr->pid = fork();
    if (pr->pid < 0) {
        close(fds[0]);
        close(fds[1]);
        SD_RETURN_ERROR(err, SD_EIO, "cannot start a process for %s: %s",
                        job->dir, strerror(errno));
    }
    if (pr->pid == 0) {
        /* The child ends here, never returning into the caller's code;
         * _exit leaves the parent's stdio buffers alone. */
        int code;
        close(fds[0]);
        code = child_work(plan, job, ctl, fds[1]);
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
        /* Poll the jobs' own processes in turn: the caller may have other
         * children (gnuplot), which are not ours to reap. */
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

/* Run jobs [first, last) of the plan, at most J at a time. */
static enum sd_status run_jobs(const struct sd_flowcurve_plan *plan,
                               size_t first, size_t last,
                               const struct sd_params *p,
                               const struct sd_flowcurve_control *ctl,
                               struct sd_error *err)
{
    struct proc run[SD_FLOWCURVE_MAX + 1];
    size_t nrun = 0, next = first, J = ctl->jobs;
    enum sd_status st = SD_OK;
    int stopped = 0, signalled = 0;
    char first_msg[SD_ERROR_MSG_LEN] = "";
    enum sd_status first_st = SD_OK;
    if (J == 0) {
        long c = sysconf(_SC_NPROCESSORS_ONLN);
        J = c > 0 ? (size_t)c : 1;
    }
    if (J > SD_FLOWCURVE_MAX)
        J = SD_FLOWCURVE_MAX;
    while (next < last || nrun > 0) {
        struct proc done;
        char msg[SD_ERROR_MSG_LEN];
        int code = 0;
        const int halt = stopped || first_msg[0] != '\0' ||
                         (ctl->stop != NULL && *ctl->stop);
        while (!halt && nrun < J && next < last) {
            const struct sd_flowcurve_job *j = &plan->jobs[next];
            st = launch(&run[nrun], plan, j, ctl, err);
            if (st != SD_OK)
                break;
            if (ctl->verbose && j->mode != SD_FLOWCURVE_PACK)
                sd_flowcurve_job_note(plan, j, p, ctl->log);
            nrun++;
            next++;
        }
        if (st != SD_OK || nrun == 0) {
            if (halt || st != SD_OK)
                break;
            continue;
        }
        if (halt && !signalled && ctl->stop != NULL && *ctl->stop) {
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
        if (code == CHILD_STOPPED) {
            stopped = 1;
        } else if (code != CHILD_OK) {
            if (first_msg[0] == '\0') {
                snprintf(first_msg, sizeof first_msg, "%s",
                         msg[0] ? msg : "the run failed");
                first_st = code > CHILD_FAILED && code <= CHILD_FAILED + 9
                               ? (enum sd_status)(code - CHILD_FAILED)
                               : SD_EIO;
            }
        } else if (ctl->verbose && ctl->log != NULL &&
                   done.job->mode != SD_FLOWCURVE_PACK) {
            fprintf(ctl->log, "flowcurve: %s done in %.1f s\n", done.job->dir,
                    now_seconds() - done.t0);
        }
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
    if (first_msg[0] != '\0')
        return sd_error_set(err, first_st, __FILE__, __LINE__, "%s", first_msg);
    if (stopped || (ctl->stop != NULL && *ctl->stop))
        return SD_CONTINUE;
    return SD_OK;
}

enum sd_status app_flowcurve_jobs(const struct sd_flowcurve_plan *plan,
                                  const struct sd_params *p,
                                  const struct sd_flowcurve_control *ctl,
                                  struct sd_error *err)
{
    size_t first = 0;
    enum sd_status st;
    /* The packing first, alone: every run starts from it. */
    if (plan->make_packing) {
        if (ctl->verbose)
            sd_flowcurve_job_note(plan, &plan->jobs[0], p, ctl->log);
        st = run_jobs(plan, 0, 1, p, ctl, err);
        if (st != SD_OK)
            return st;
        first = 1;
    }
    if (ctl->verbose)
        sd_flowcurve_skip_notes(plan, ctl->log);
    return run_jobs(plan, first, plan->njobs, p, ctl, err);
}
