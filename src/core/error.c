/* Reported errors and the always-on assert (STYLE §4). */
#include "softdisk/error.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The function itself, not the analyzer's model of it (error.h). */
#undef sd_error_set

enum sd_status sd_error_set(struct sd_error *err, enum sd_status code,
                            const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    if (err == NULL)
        return code;
    err->code = code;
    err->file = file;
    err->line = line;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    return code;
}

enum sd_status sd_error_prefix(struct sd_error *err, const char *fmt, ...)
{
    char head[SD_ERROR_MSG_LEN];
    char old[SD_ERROR_MSG_LEN];
    va_list ap;
    if (err == NULL)
        return SD_OK;
    va_start(ap, fmt);
    vsnprintf(head, sizeof head, fmt, ap);
    va_end(ap);
    memcpy(old, err->msg, sizeof old);
    old[sizeof old - 1] = '\0';
    /* "head: old", cut at the buffer's end (truncation is intended). */
    {
        size_t cap = sizeof err->msg, n = strlen(head), m;
        if (n > cap - 3)
            n = cap - 3;
        memcpy(err->msg, head, n);
        err->msg[n] = ':';
        err->msg[n + 1] = ' ';
        m = strlen(old);
        if (m > cap - n - 3)
            m = cap - n - 3;
        memcpy(err->msg + n + 2, old, m);
        err->msg[n + 2 + m] = '\0';
    }
    return err->code;
}

void sd_error_clear(struct sd_error *err)
{
    if (err == NULL)
        return;
    err->code = SD_OK;
    err->msg[0] = '\0';
    err->file = NULL;
    err->line = 0;
}

const char *sd_error_name(enum sd_status code)
{
    switch (code) {
    case SD_CONTINUE:
        return "continue";
    case SD_OK:
        return "ok";
    case SD_EINVAL:
        return "invalid value";
    case SD_EFORMAT:
        return "malformed file";
    case SD_EIO:
        return "input/output error";
    case SD_ENOMEM:
        return "out of memory";
    case SD_EBOX:
        return "box too small";
    case SD_ECOINCIDENT:
        return "coincident disks";
    case SD_EBOUND:
        return "fixed-point bound exceeded";
    case SD_ENONFINITE:
        return "non-finite value";
    case SD_EMAXITER:
        return "iteration limit reached";
    }
    return "unknown status";
}

void sd_error_abort(const char *expr, const char *file, int line)
{
    fflush(stdout);
    fprintf(stderr, "softdisk: assertion failed: %s (%s:%d)\n", expr, file,
            line);
    abort();
}

double sd_error_fp_contract_probe(double a, double b, double c)
{
    /* With -ffp-contract=off this is round(round(a*b) + c); a fused
     * multiply-add would give round(a*b + c) instead. */
    return a * b + c;
}
