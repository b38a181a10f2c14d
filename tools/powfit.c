/*
 * powfit FILE: the power law y = A x^b through the points of FILE by
 * sd_fit_pow (weighted least squares on the errors of y; docs/fit.md).
 *
 * FILE holds one point per line, "x y y_err" separated by blanks; lines
 * starting with '#' and empty lines are skipped. Prints one line
 *
 *     b b_err A A_err chi2 dof n
 *
 * (%.6g). Used by tools/reproduce_small.sh for the exponents of the
 * correlation length and time against the rate. Exit status 1 on a bad
 * file or a failed fit, with the reason on stderr.
 */
#include "softdisk/fit.h"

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
    struct sd_error err;
    FILE *fp;
    if (argc != 2) {
        fprintf(stderr, "usage: powfit FILE (lines \"x y y_err\")\n");
        return 2;
    }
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
    if (sd_fit_pow(x, y, e, n, &fit, &err) != SD_OK) {
        fprintf(stderr, "powfit: %s: %s\n", argv[1], err.msg);
        return 1;
    }
    printf("%.6g %.6g %.6g %.6g %.6g %d %zu\n", fit.b, fit.b_err, fit.A,
           fit.A_err, fit.chi2, fit.dof, n);
    return 0;
}
