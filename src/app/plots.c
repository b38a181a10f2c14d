/* gnuplot, started and waited for: the application runs the scripts the
 * library writes. */
#include "app.h"

#include <errno.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

enum sd_status app_gnuplot(const struct sd_io_plot *job, FILE *log,
                           int *plotted, struct sd_error *err)
{
    pid_t pid;
    int status = 0, ok;
    *plotted = 0;
    if (!job->ready)
        return SD_OK;
    if (log != NULL)
        fflush(log);
    fflush(stdout);
    pid = fork();
    if (pid < 0)
        SD_RETURN_ERROR(err, SD_EIO, "cannot start gnuplot: %s",
                        strerror(errno));
    if (pid == 0) {
        execlp("gnuplot", "gnuplot", "-e", "suffix='.tmp'", job->script,
               (char *)NULL);
        _exit(127);
    }
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
        ;
    ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok && log != NULL)
        fprintf(log,
                "%s: %s: no plots (%s are written); install it with "
                "scripts/ensure-deps.sh gnuplot-nox, then run gnuplot %s\n",
                job->who,
                WIFEXITED(status) && WEXITSTATUS(status) == 127
                    ? "gnuplot not found"
                    : "gnuplot failed",
                job->kept, job->script);
    return sd_io_plot_finish(job, ok, plotted, err);
}
