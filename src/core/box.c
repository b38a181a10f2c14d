/* Periodic and Lees–Edwards boxes (physics.md §4). */
#include "softdisk/box.h"

#include <math.h>

enum sd_status sd_box_init(struct sd_box *box, double L, int lees_edwards,
                           struct sd_error *err)
{
    if (!(isfinite(L) && L > 0.0))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "box side L = %.17g must be finite and positive", L);
    box->L = L;
    box->lees_edwards = lees_edwards ? 1 : 0;
    box->gamma = 0.0;
    box->offset = 0.0;
    return SD_OK;
}

enum sd_status sd_box_set_shear(struct sd_box *box, double gamma, double offset,
                                struct sd_error *err)
{
    if (!isfinite(gamma) || !isfinite(offset))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "strain %.17g and offset %.17g must be finite", gamma,
                        offset);
    if (!box->lees_edwards && offset != 0.0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "offset %.17g given for a periodic box (needs "
                        "Lees-Edwards boundaries)",
                        offset);
    if (!(offset >= 0.0 && offset < box->L))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "offset %.17g outside [0, L) with L = %.17g", offset,
                        box->L);
    box->gamma = gamma;
    box->offset = offset;
    return SD_OK;
}

void sd_box_shear(struct sd_box *box, double dgamma)
{
    const double L = box->L;
    double off = box->offset + dgamma * L;
    SD_ASSERT(box->lees_edwards);
    box->gamma += dgamma;
    /* A step shears by far less than L; the loops run at most once. */
    while (off >= L)
        off -= L;
    while (off < 0.0)
        off += L;
    /* off = -tiny gives off + L == L after rounding: keep [0, L). */
    if (off >= L)
        off = 0.0;
    box->offset = off;
    SD_ASSERT(box->offset >= 0.0 && box->offset < L);
}

static double wrap_interval(double v, double L)
{
    double k = floor(v / L);
    v -= k * L;
    /* v in [0, L] after one correction; L itself (rounding of -tiny + L)
     * maps to 0, a move of one ulp of L at most. */
    if (v >= L)
        v -= L;
    if (v < 0.0)
        v += L;
    if (v >= L)
        v = 0.0;
    return v;
}

void sd_box_wrap_outside(const struct sd_box *box, double *x, double *y)
{
    const double L = box->L;
    double yy = *y;
    double xx = *x;
    if (yy >= L || yy < 0.0) {
        double k = floor(yy / L);
        yy -= k * L;
        if (yy >= L) {
            yy -= L;
            k += 1.0;
        }
        if (yy < 0.0) {
            yy += L;
            k -= 1.0;
        }
        if (yy >= L) {
            yy = 0.0;
            k += 1.0;
        }
        /* Leaving through y = L re-enters at y - L with x -> x - Delta. */
        xx -= k * box->offset;
    }
    if (xx >= L || xx < 0.0)
        xx = wrap_interval(xx, L);
    *x = xx;
    *y = yy;
    SD_ASSERT(*x >= 0.0 && *x < L && *y >= 0.0 && *y < L);
}

double sd_box_side_mixture(size_t N, double phi)
{
    const double pi = 3.141592653589793238462643383279502884;
    return sqrt((double)N * pi * (1.0 + 1.4 * 1.4) / (2.0 * phi));
}
