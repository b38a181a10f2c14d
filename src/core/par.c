/* Threads that change no bit (par.h). */
#include "softdisk/par.h"

size_t sd_par_grain = 2048;

int sd_par_threads_for(size_t work)
{
    int T = sd_par_threads();
    size_t g = sd_par_grain > 0 ? sd_par_grain : 1;
    if ((size_t)T > 1 + work / g)
        T = (int)(1 + work / g);
    return T;
}
