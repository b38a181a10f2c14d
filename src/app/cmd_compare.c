/* softdisk compare A B: two results side by side, quantity by quantity,
 * with a verdict and an exit status (docs/crossval.md). */
#include "app.h"

#include "softdisk/compare.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *const app_usage_compare =
    "usage: softdisk compare A B [--z Z] [--tol-pos P] [--tol-rel R]\n"
    "\n"
    "Compares two results of the same kind, quantity by quantity:\n"
    "  two state files (.xyz): L, the Lees-Edwards offset, every disk's\n"
    "    radius and position (file order, minimum image), agreeing when\n"
    "    the largest distance is at most P L (default 1e-12), and the\n"
    "    potentials where both headers name one;\n"
    "  two forces files (.csv of eval --forces, i,fx,fy): the largest\n"
    "    |F_B - F_A| relative to the largest |F_A|, at most R;\n"
    "  two run folders or summary.txt files, two ensemble folders or\n"
    "    ensemble.csv files (rows by size and rate), two series.csv files\n"
    "    (each column's mean and block error over all rows; the columns\n"
    "    both hold, the others listed as not compared): per quantity\n"
    "    the difference B - A, the joint standard error sqrt(eA^2 + eB^2)\n"
    "    and z = difference / error, agreeing when |z| <= Z (default 3);\n"
    "    a quantity the scene holds fixed agrees when the relative\n"
    "    difference is at most R (default 1e-12). 'lower' marks a row\n"
    "    whose error is a lower bound (no blocking plateau): its |z| is\n"
    "    then an upper bound, and a disagreement there may be the error's.\n"
    "Prints one row per quantity and a last line 'verdict agree' or\n"
    "'verdict disagree (K of N)'. Exit status: 0 agree, 1 disagree, 2 bad\n"
    "arguments or a result it cannot read or compare (then a message on\n"
    "stderr and no verdict).\n";

static int number(const char *flag, const char *v, double *out)
{
    char *end;
    *out = strtod(v, &end);
    if (end == v || *end != '\0' || !(isfinite(*out) && *out > 0.0)) {
        fprintf(stderr,
                "softdisk compare: %s %s: not a finite positive number\n", flag,
                v);
        return 0;
    }
    return 1;
}

int app_cmd_compare(int argc, char **argv)
{
    const char *path[2] = {NULL, NULL};
    struct sd_compare_options o;
    struct sd_compare_result *r;
    struct sd_error err;
    int k, np = 0;
    size_t i;
    sd_error_clear(&err);
    sd_compare_defaults(&o);
    for (k = 1; k < argc; k++) {
        const char *a = argv[k];
        double *dst = NULL;
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            fputs(app_usage_compare, stdout);
            return EXIT_SUCCESS;
        }
        if (strcmp(a, "--z") == 0)
            dst = &o.z_max;
        else if (strcmp(a, "--tol-pos") == 0)
            dst = &o.tol_pos;
        else if (strcmp(a, "--tol-rel") == 0)
            dst = &o.tol_rel;
        if (dst != NULL) {
            if (k + 1 >= argc) {
                fprintf(stderr, "softdisk compare: %s needs a value\n", a);
                return EXIT_USAGE;
            }
            if (!number(a, argv[++k], dst))
                return EXIT_USAGE;
            continue;
        }
        if (a[0] == '-') {
            fprintf(stderr, "softdisk compare: unknown option '%s'\n%s", a,
                    app_usage_compare);
            return EXIT_USAGE;
        }
        if (np == 2) {
            fprintf(stderr, "softdisk compare: more than two results ('%s')\n",
                    a);
            return EXIT_USAGE;
        }
        path[np++] = a;
    }
    if (np != 2) {
        fprintf(stderr, "softdisk compare: needs two results A and B\n%s",
                app_usage_compare);
        return EXIT_USAGE;
    }
    r = malloc(sizeof *r);
    if (r == NULL) {
        fprintf(stderr, "softdisk compare: no memory\n");
        return EXIT_USAGE;
    }
    if (sd_compare_paths(path[0], path[1], &o, r, &err) != SD_OK) {
        fprintf(stderr, "softdisk compare: %s\n", err.msg);
        free(r);
        return EXIT_USAGE;
    }
    printf("# softdisk compare: A = %s, B = %s (%s); agree: |z| <= %g, "
           "positions within %g L, fixed quantities within %g relative\n",
           path[0], path[1], r->what, o.z_max, o.tol_pos, o.tol_rel);
    printf("# quantity A +-eA B +-eB B-A z verdict (z: (B-A)/sqrt(eA^2+eB^2); "
           "exact: |B-A|/max|A,B|; config: the largest difference over its "
           "tolerance)\n");
    for (i = 0; i < r->n; i++) {
        const struct sd_compare_row *w = &r->row[i];
        const char *v = w->na      ? "agree (n/a: undefined in both)"
                        : w->agree ? "agree"
                                   : "DISAGREE";
        if (w->kind == SD_COMPARE_CONFIG)
            printf("%s largest %.6g (%.3g of the tolerance) %s\n", w->name,
                   w->diff, w->z, v);
        else if (w->kind == SD_COMPARE_EXACT)
            printf("%s %.10g %.10g exact: relative %.3g %s\n", w->name, w->a,
                   w->b, w->z, v);
        else
            printf("%s %.10g +-%.3g %.10g +-%.3g %.4g z %.3g %s%s\n", w->name,
                   w->a, w->ea, w->b, w->eb, w->diff, w->z, v,
                   w->lower ? " (lower: an error is a lower bound)" : "");
    }
    if (r->only[0] != '\0')
        printf("# not compared, in one side only: %s\n", r->only);
    if (r->disagree == 0)
        printf("verdict agree (%zu quantities)\n", r->n);
    else
        printf("verdict disagree (%zu of %zu)\n", r->disagree, r->n);
    k = r->disagree == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
    free(r);
    return k;
}
