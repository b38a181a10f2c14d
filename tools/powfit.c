/*
 * powfit FILE: the power law y = A x^b through the points of FILE by
 * sd_fit_pow (weighted least squares on the errors of y; docs/fit.md).
 * powfit --hb FILE: the Herschel-Bulkley law x = A (y - y_c)^beta by
 * sd_fit_hb (x a rate, y a stress with errors y_err), with the bootstrap
 * of softdisk flowcurve (SD_FLOWCURVE_NBOOT resamples, its seed).
 *
 * FILE holds one point per line, "x y y_err" separated by blanks (more
 * columns are ignored); lines starting with '#' and empty lines are
 * skipped. Prints a '#' line naming the columns, then one line (%.6g) in
 * the error convention of docs/fit.md: _err the covariance error (the
 * y_err taken as known), _err_scaled the same times sqrt(chi2/dof), _boot
 * the bootstrap error or n/a (boot_note says why); p the chi2 p-value;
 * doubts the warnings of the fit ("-" for none: chi2 for p < 0.01, dof
 * for fewer than 2 dof, yc<0 for a negative threshold):
 *
 *     b b_err b_err_scaled A A_err A_err_scaled chi2 dof p doubts n
 *     beta beta_err beta_err_scaled beta_boot yc yc_err yc_err_scaled
 *         yc_boot chi2 dof p doubts n boot_ok nboot boot_differ  (--hb)
 *
 * Used by tools/reproduce_small.sh for the exponents of the correlation
 * length and time against the rate and for β over windows of rates. Exit
 * status 1 on a bad file or a failed fit, with the reason on stderr.
 */
#include "softdisk/fit.h"
#include "softdisk/flowcurve.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_POINTS 1000

/* The doubts of a fit as one blank-free word: "chi2,dof,yc<0" or "-". */
static const char *doubt_word(unsigned flags)
{
    static char buf[32];
    buf[0] = '\0';
    if (flags & SD_FIT_DOUBT_CHI2)
        strcat(buf, "chi2");
    if (flags & SD_FIT_DOUBT_DOF)
        strcat(buf, buf[0] ? ",dof" : "dof");
    if (flags & SD_FIT_DOUBT_SC_NEG)
        strcat(buf, buf[0] ? ",yc<0" : "yc<0");
    return buf[0] ? buf : "-";
}

int main(int argc, char **argv)
{
    static double x[MAX_POINTS], y[MAX_POINTS], e[MAX_POINTS];
    char line[1024];
    size_t n = 0;
    long lineno = 0;
    struct sd_fit_pow fit;
    struct sd_fit_hb hb;
    struct sd_error err;
    FILE *fp;
    int use_hb = argc == 3 && strcmp(argv[1], "--hb") == 0;
    if (argc != 2 && !use_hb) {
        fprintf(stderr,
                "usage: powfit [--hb] FILE (lines \"x y y_err\")\n");
        return 2;
    }
    argv += use_hb;
    fp = fopen(argv[1], "r");
    if (fp == NULL) {
        fprintf(stderr, "powfit: cannot open %s: %s\n", argv[1],
                strerror(errno));
        return 1;
    }
    while (fgets(line, sizeof line, fp) != NULL) {
        char *p = line;
        lineno++;
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == '#' || *p == '\n' || *p == '\0')
            continue;
        if (n == MAX_POINTS) {
            fprintf(stderr, "powfit: %s: more than %d points\n", argv[1],
                    MAX_POINTS);
            fclose(fp);
            return 1;
        }
        if (sscanf(p, "%lf %lf %lf", &x[n], &y[n], &e[n]) != 3) {
            fprintf(stderr, "powfit: %s:%ld: expected \"x y y_err\", got %s",
                    argv[1], lineno, p);
            fclose(fp);
            return 1;
        }
        n++;
    }
    fclose(fp);
    if (use_hb) {
        char bb[32], yb[32];
        if (sd_fit_hb(x, y, e, n, 0, 0.0, SD_FLOWCURVE_NBOOT,
                      SD_FLOWCURVE_BOOT_SEED, &hb, &err) != SD_OK) {
            fprintf(stderr, "powfit: %s: %s\n", argv[1], err.msg);
            return 1;
        }
        snprintf(bb, sizeof bb, "%.6g", hb.beta_boot);
        snprintf(yb, sizeof yb, "%.6g", hb.sc_boot);
        printf("# beta beta_err beta_err_scaled beta_boot yc yc_err "
               "yc_err_scaled yc_boot chi2 dof p doubts n boot_ok nboot "
               "boot_differ (docs/fit.md)\n");
        printf("%.6g %.6g %.6g %s %.6g %.6g %.6g %s %.6g %d %.3g %s %zu "
               "%zu %zu %zu\n",
               hb.beta, hb.beta_err,
               hb.beta_err * sd_fit_chi2_scale(hb.chi2, hb.dof),
               hb.boot == SD_FIT_BOOT_OK ? bb : "n/a", hb.sc, hb.sc_err,
               hb.sc_err * sd_fit_chi2_scale(hb.chi2, hb.dof),
               hb.boot == SD_FIT_BOOT_OK ? yb : "n/a", hb.chi2, hb.dof,
               hb.chi2_p, doubt_word(hb.flags), n, hb.nboot_ok, hb.nboot,
               hb.nboot_differ);
        return 0;
    }
    if (sd_fit_pow(x, y, e, n, &fit, &err) != SD_OK) {
        fprintf(stderr, "powfit: %s: %s\n", argv[1], err.msg);
        return 1;
    }
    printf("# b b_err b_err_scaled A A_err A_err_scaled chi2 dof p doubts n "
           "(docs/fit.md)\n");
    printf("%.6g %.6g %.6g %.6g %.6g %.6g %.6g %d %.3g %s %zu\n", fit.b,
           fit.b_err, fit.b_err * sd_fit_chi2_scale(fit.chi2, fit.dof), fit.A,
           fit.A_err, fit.A_err * sd_fit_chi2_scale(fit.chi2, fit.dof),
           fit.chi2, fit.dof, sd_fit_chi2_p(fit.chi2, fit.dof),
           doubt_word(sd_fit_doubts(fit.chi2, fit.dof)), n);
    return 0;
}
