/*
 * powfit FILE: the power law y = A x^b through the points of FILE by
 * sd_fit_pow (weighted least squares on the errors of y; docs/fit.md).
 * powfit --hb FILE: the Herschel-Bulkley law x = A (y - y_c)^beta by
 * sd_fit_hb (x a rate, y a stress with errors y_err), with the bootstrap
 * of softdisk flowcurve (SD_FLOWCURVE_NBOOT resamples, its seed).
 *
 * FILE holds one point per line, "x y y_err" separated by blanks (more
 * columns are ignored); lines starting with '#' and empty lines are
 * skipped. Prints one line (%.6g)
 *
 *     b b_err A A_err chi2 dof n                                (power law)
 *     beta beta_err beta_boot yc yc_err yc_boot chi2 dof n      (--hb)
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
        if (sd_fit_hb(x, y, e, n, 0, 0.0, SD_FLOWCURVE_NBOOT,
                      SD_FLOWCURVE_BOOT_SEED, &hb, &err) != SD_OK) {
            fprintf(stderr, "powfit: %s: %s\n", argv[1], err.msg);
            return 1;
        }
        printf("%.6g %.6g %.6g %.6g %.6g %.6g %.6g %d %zu\n", hb.beta,
               hb.beta_err, hb.beta_boot, hb.sc, hb.sc_err, hb.sc_boot,
               hb.chi2, hb.dof, n);
        return 0;
    }
    if (sd_fit_pow(x, y, e, n, &fit, &err) != SD_OK) {
        fprintf(stderr, "powfit: %s: %s\n", argv[1], err.msg);
        return 1;
    }
    printf("%.6g %.6g %.6g %.6g %.6g %d %zu\n", fit.b, fit.b_err, fit.A,
           fit.A_err, fit.chi2, fit.dof, n);
    return 0;
}
