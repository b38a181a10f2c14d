/* Pair potential names and exponents (physics.md §2); kernels are inline in the
 * header so the force loop is specialised for each. */
#include "softdisk/potential.h"

#include <string.h>

const char *sd_potential_name(enum sd_potential p)
{
    switch (p) {
    case SD_POTENTIAL_HARMONIC:
        return "harmonic";
    case SD_POTENTIAL_HERTZIAN:
        return "hertzian";
    }
    /* Only a corrupted enum gets here. */
    SD_ASSERT(p == SD_POTENTIAL_HARMONIC || p == SD_POTENTIAL_HERTZIAN);
    return "?";
}

enum sd_status sd_potential_parse(const char *s, enum sd_potential *p,
                                  struct sd_error *err)
{
    if (strcmp(s, "harmonic") == 0) {
        *p = SD_POTENTIAL_HARMONIC;
        return SD_OK;
    }
    if (strcmp(s, "hertzian") == 0) {
        *p = SD_POTENTIAL_HERTZIAN;
        return SD_OK;
    }
    SD_RETURN_ERROR(err, SD_EINVAL,
                    "potential '%s' is not one of: harmonic, hertzian", s);
}

double sd_potential_alpha(enum sd_potential p)
{
    return p == SD_POTENTIAL_HARMONIC ? 2.0 : 2.5;
}
