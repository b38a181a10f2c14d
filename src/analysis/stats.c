/* Block averaging (Flyvbjerg and Petersen 1989). */
#include "softdisk/stats.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double level_error(const double *b, size_t m, double mean)
{
    double v = 0.0;
    size_t i;
    for (i = 0; i < m; i++)
        v += (b[i] - mean) * (b[i] - mean);
    v /= (double)m;
    return sqrt(v / (double)(m - 1));
}

enum sd_status sd_stats_block(const double *x, size_t n,
                              struct sd_stats_block *out, struct sd_error *err)
{
    double *b;
    double mean = 0.0, best;
    size_t i, m, level = 0, blocks = n, k = 0;
    if (n < 2)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "block averaging needs at least 2 samples, got %zu", n);
    for (i = 0; i < n; i++) {
        if (!isfinite(x[i]))
            SD_RETURN_ERROR(err, SD_EINVAL, "sample %zu is not finite", i);
        mean += x[i];
    }
    mean /= (double)n;
    b = malloc(n * sizeof *b);
    if (b == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu samples", n);
    memcpy(b, x, n * sizeof *b);
    out->n = n;
    out->mean = mean;
    out->err_naive = level_error(b, n, mean);
    best = out->err_naive;
    out->plateau = 0;
    for (m = n; m >= 2 * SD_STATS_MIN_BLOCKS;) {
        double e, bm = 0.0, ratio, B;
        /* Pair neighbours; an odd last sample is dropped. */
        m /= 2;
        k++;
        for (i = 0; i < m; i++)
            b[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
        for (i = 0; i < m; i++)
            bm += b[i];
        bm /= (double)m;
        e = level_error(b, m, bm);
        best = e;
        level = k;
        blocks = m;
        ratio = out->err_naive > 0.0 ? e / out->err_naive : 0.0;
        B = ldexp(1.0, (int)k);
        if (B * B * B > 2.0 * (double)n * ratio * ratio * ratio * ratio) {
            out->plateau = 1;
            break;
        }
    }
    if (out->err_naive == 0.0) {
        best = 0.0;
        out->plateau = 1;
    }
    free(b);
    out->err = best;
    out->level = level;
    out->blocks = blocks;
    out->tau_int = out->err_naive > 0.0
                       ? 0.5 * (best / out->err_naive) * (best / out->err_naive)
                       : 0.0;
    return SD_OK;
}

void sd_stats_mean_se(const double *x, size_t n, double *mean, double *se)
{
    double s = 0.0, q = 0.0;
    size_t j;
    SD_ASSERT(x != NULL || n == 0);
    for (j = 0; j < n; j++)
        s += x[j];
    *mean = n > 0 ? s / (double)n : (double)NAN;
    for (j = 0; j < n; j++)
        q += (x[j] - *mean) * (x[j] - *mean);
    *se = n > 1 ? sqrt(q / (double)(n - 1) / (double)n) : (double)NAN;
}
