/* Parameter files from one table (include/softdisk/params.h). */
#include "softdisk/params.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

enum kind { KIND_INT, KIND_REAL, KIND_STR, KIND_CHOICE };
#define KIND_OF_INT KIND_INT
#define KIND_OF_REAL KIND_REAL
#define KIND_OF_STR KIND_STR
#define KIND_OF_CHOICE KIND_CHOICE

struct entry {
    const char *name;
    enum kind kind;
    const char *def;
    const char *unit;
    double lo, hi;
    int lo_open, hi_open;
    const char *choices;
    int required;
    const char *doc;
    size_t offset;
};

#define SD_PARAMS_ROW(name, kind, def, unit, lo, hi, lo_open, hi_open,      \
                      choices, req, doc)                                     \
    {#name,  KIND_OF_##kind, def, unit, lo, hi, lo_open, hi_open, choices,   \
     req,    doc,            offsetof(struct sd_params, name)},

static const struct entry table[SD_PARAM_COUNT] = {
    SD_PARAMS_TABLE(SD_PARAMS_ROW)};

static void range_text(const struct entry *e, char *buf, size_t len)
{
    if (e->kind == KIND_CHOICE)
        snprintf(buf, len, "one of %s", e->choices);
    else if (e->kind == KIND_STR)
        snprintf(buf, len, "a string");
    else
        snprintf(buf, len, "%s%.10g, %.10g%s", e->lo_open ? "(" : "[", e->lo,
                 e->hi, e->hi_open ? ")" : "]");
}

static int find_key(const char *name)
{
    int k;
    for (k = 0; k < SD_PARAM_COUNT; k++)
        if (strcmp(table[k].name, name) == 0)
            return k;
    return -1;
}

static char *dup_string(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d != NULL)
        memcpy(d, s, n);
    return d;
}

static enum sd_status store_string(char *slot, const char *v,
                                   const char *name, struct sd_error *err)
{
    char **sp = (char **)(void *)slot;
    char *d = dup_string(v);
    if (d == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for parameter %s", name);
    free(*sp);
    *sp = d;
    return SD_OK;
}

/* Set entry k from text; `where` is "file:line" or "command line". */
static enum sd_status set_value(struct sd_params *p, int k, const char *v,
                                const char *where, struct sd_error *err)
{
    const struct entry *e = &table[k];
    char *slot = (char *)p + e->offset;
    char range[128];
    range_text(e, range, sizeof range);
    switch (e->kind) {
    case KIND_INT: {
        char *end = NULL;
        unsigned long long u;
        errno = 0;
        if (!isdigit((unsigned char)v[0]) ||
            (u = strtoull(v, &end, 10), *end != '\0') || errno == ERANGE)
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "%s: %s = '%s' is not a whole number (allowed: "
                            "%s)",
                            where, e->name, v, range);
        if ((double)u < e->lo || (double)u > e->hi)
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "%s: %s = %s is outside the allowed range %s",
                            where, e->name, v, range);
        *(uint64_t *)(void *)slot = (uint64_t)u;
        break;
    }
    case KIND_REAL: {
        char *end = NULL;
        double d = strtod(v, &end);
        if (v[0] == '\0' || *end != '\0' || !isfinite(d))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "%s: %s = '%s' is not a finite number (allowed: "
                            "%s)",
                            where, e->name, v, range);
        if (d < e->lo || d > e->hi || (e->lo_open && d == e->lo) ||
            (e->hi_open && d == e->hi))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "%s: %s = %s is outside the allowed range %s",
                            where, e->name, v, range);
        *(double *)(void *)slot = d;
        break;
    }
    case KIND_CHOICE: {
        const char *c = e->choices;
        size_t n = strlen(v);
        int ok = 0;
        while (*c) {
            const char *bar = strchr(c, '|');
            size_t m = bar ? (size_t)(bar - c) : strlen(c);
            if (m == n && strncmp(c, v, n) == 0)
                ok = 1;
            c += m + (bar ? 1 : 0);
        }
        if (!ok)
            SD_RETURN_ERROR(err, SD_EINVAL, "%s: %s = '%s' is not %s", where,
                            e->name, v, range);
        return store_string(slot, v, e->name, err);
    }
    case KIND_STR:
        if (e->required && v[0] == '\0')
            SD_RETURN_ERROR(err, SD_EINVAL, "%s: %s must not be empty (%s)",
                            where, e->name, e->doc);
        return store_string(slot, v, e->name, err);
    }
    return SD_OK;
}

enum sd_status sd_params_init(struct sd_params *p, struct sd_error *err)
{
    int k;
    memset(p, 0, sizeof *p);
    for (k = 0; k < SD_PARAM_COUNT; k++) {
        enum sd_status st;
        if (table[k].kind == KIND_STR || table[k].kind == KIND_CHOICE) {
            char **sp = (char **)(void *)((char *)p + table[k].offset);
            *sp = dup_string(table[k].def);
            if (*sp == NULL)
                SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for parameters");
            continue;
        }
        st = set_value(p, k, table[k].def, "default", err);
        SD_ASSERT(st == SD_OK);
    }
    memset(p->set, 0, sizeof p->set);
    return SD_OK;
}

void sd_params_free(struct sd_params *p)
{
    int k;
    for (k = 0; k < SD_PARAM_COUNT; k++)
        if (table[k].kind == KIND_STR || table[k].kind == KIND_CHOICE) {
            char **sp = (char **)(void *)((char *)p + table[k].offset);
            free(*sp);
            *sp = NULL;
        }
}

static char *trim(char *s)
{
    char *e;
    while (isspace((unsigned char)*s))
        s++;
    e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1]))
        *--e = '\0';
    return s;
}

static enum sd_status set_pair(struct sd_params *p, char *key, char *val,
                               const char *where, int line,
                               struct sd_error *err)
{
    int k = find_key(key);
    enum sd_status st;
    if (k < 0) {
        char known[1024] = "";
        int j;
        for (j = 0; j < SD_PARAM_COUNT; j++) {
            strncat(known, table[j].name, sizeof known - strlen(known) - 3);
            if (j + 1 < SD_PARAM_COUNT)
                strncat(known, ", ", sizeof known - strlen(known) - 1);
        }
        SD_RETURN_ERROR(err, SD_EINVAL, "%s: unknown key '%s' (known: %s)",
                        where, key, known);
    }
    if (p->set[k] && (line > 0 || p->set_line[k] == 0)) {
        if (p->set_line[k] > 0)
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "%s: duplicate key '%s' (first set at line %d)",
                            where, key, p->set_line[k]);
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: duplicate key '%s' (given twice on the "
                        "command line)",
                        where, key);
    }
    st = set_value(p, k, val, where, err);
    if (st != SD_OK)
        return st;
    p->set[k] = 1;
    p->set_line[k] = line;
    return SD_OK;
}

enum sd_status sd_params_read_file(struct sd_params *p, const char *path,
                                   struct sd_error *err)
{
    FILE *fp = fopen(path, "r");
    char *buf = NULL;
    size_t cap = 0;
    int line = 0;
    enum sd_status st = SD_OK;
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s: %s", path,
                        strerror(errno));
    while (getline(&buf, &cap, fp) >= 0) {
        char where[4200], *s, *eq, *hash;
        line++;
        snprintf(where, sizeof where, "%s:%d", path, line);
        hash = strchr(buf, '#');
        if (hash != NULL)
            *hash = '\0';
        s = trim(buf);
        if (*s == '\0')
            continue;
        eq = strchr(s, '=');
        if (eq == NULL) {
            st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                              "%s: '%s' is not a 'key = value' line", where,
                              s);
            break;
        }
        *eq = '\0';
        st = set_pair(p, trim(s), trim(eq + 1), where, line, err);
        if (st != SD_OK)
            break;
    }
    free(buf);
    fclose(fp);
    return st;
}

enum sd_status sd_params_set_arg(struct sd_params *p, const char *word,
                                 struct sd_error *err)
{
    char buf[4096], *eq, where[4200];
    if (strlen(word) >= sizeof buf)
        SD_RETURN_ERROR(err, SD_EINVAL, "command line: argument too long");
    strcpy(buf, word);
    snprintf(where, sizeof where, "command line '%s'", word);
    eq = strchr(buf, '=');
    if (eq == NULL)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "command line: '%s' is not key=value", word);
    *eq = '\0';
    return set_pair(p, trim(buf), trim(eq + 1), where, 0, err);
}

enum sd_status sd_params_validate(const struct sd_params *p,
                                  const char *source, struct sd_error *err)
{
    int k, lengths;
    for (k = 0; k < SD_PARAM_COUNT; k++)
        if (table[k].required && !p->set[k])
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "%s: missing required key '%s' (%s)", source,
                            table[k].name, table[k].doc);
    lengths = (p->steps > 0) + (p->strain > 0.0) + (p->time > 0.0) +
              (p->travel > 0.0);
    if (lengths != 1)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: give exactly one run length, steps, strain, "
                        "time or travel, > 0 (%d given)",
                        source, lengths);
    if (p->strain > 0.0 && strcmp(p->scene, "ss") != 0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: a run length in strain is for scene = ss; give "
                        "steps or time for %s",
                        source, p->scene);
    if (p->strain > 0.0 && p->gdot == 0.0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: a run length in strain needs gdot != 0", source);
    if (p->snapshot_every > 0 && p->snapshot_spacing > 0.0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: give snapshot_every (steps) or snapshot_spacing "
                        "(run length unit), not both",
                        source);
    if (p->travel > 0.0 && strcmp(p->scene, "srf-cpv") != 0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: a run length in travel (vpar t) is for scene = "
                        "srf-cpv, not %s",
                        source, p->scene);
    if (p->stop_speed > 0.0 && strcmp(p->scene, "srf-csf") != 0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: stop_speed (stagnation) is for scene = srf-csf",
                        source);
    if (p->reverse_every > 0.0 && strcmp(p->scene, "ss") != 0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: reverse_every (shear reversal) is for scene = "
                        "ss, not %s",
                        source, p->scene);
    if (p->reverse_every > 0.0 && p->gdot == 0.0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: reverse_every = %g needs gdot != 0", source,
                        p->reverse_every);
    /* Each interval between reversals must hold rows for the mean stress
     * before the next reversal and for the crossing after it. */
    if (p->reverse_every > 0.0 &&
        p->reverse_every < 4.0 * (double)p->sample_every * fabs(p->gdot) *
                               p->dt)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: reverse_every = %g is shorter than 4 rows of "
                        "series.csv (4 sample_every |gdot| dt = %g); give a "
                        "larger reverse_every or a smaller sample_every",
                        source, p->reverse_every,
                        4.0 * (double)p->sample_every * fabs(p->gdot) * p->dt);
    if (p->n % 2 != 0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: n = %llu must be even (N/2 small and N/2 large "
                        "disks)",
                        source, (unsigned long long)p->n);
    return SD_OK;
}

static void print_value(const struct sd_params *p, int k, FILE *fp)
{
    const char *slot = (const char *)p + table[k].offset;
    switch (table[k].kind) {
    case KIND_INT:
        fprintf(fp, "%llu",
                (unsigned long long)*(const uint64_t *)(const void *)slot);
        break;
    case KIND_REAL:
        fprintf(fp, "%.17g", *(const double *)(const void *)slot);
        break;
    case KIND_STR:
    case KIND_CHOICE:
        fputs(*(char *const *)(const void *)slot, fp);
        break;
    }
}

void sd_params_print(const struct sd_params *p, FILE *fp)
{
    int k;
    fprintf(fp, "# softdisk parameters, fully resolved: "
                "'softdisk run THIS_FILE out=DIR' reproduces the run\n");
    for (k = 0; k < SD_PARAM_COUNT; k++) {
        fprintf(fp, "%s = ", table[k].name);
        print_value(p, k, fp);
        fprintf(fp, "    # [%s] %s\n", table[k].unit, table[k].doc);
    }
}

void sd_params_markdown(FILE *fp)
{
    int k;
    fprintf(fp, "# Parameters of `softdisk run`\n\n"
                "Generated from the table in `include/softdisk/params.h` by "
                "`make docs`; CI fails if this file is stale.\n\n"
                "A parameter file has `key = value` lines; `#` starts a "
                "comment. `key=value` words after the file on the command "
                "line override it. Units are code units (SPEC 1): r0 = 1, "
                "eps = 1, D = 1, t0 = 1.\n\n"
                "| key | type | default | unit | allowed | required | "
                "meaning |\n|---|---|---|---|---|---|---|\n");
    for (k = 0; k < SD_PARAM_COUNT; k++) {
        char range[128];
        static const char *kinds[] = {"integer", "real", "string", "choice"};
        char *c;
        range_text(&table[k], range, sizeof range);
        fprintf(fp, "| `%s` | %s | %s%s%s | %s | ", table[k].name,
                kinds[table[k].kind], table[k].def[0] ? "`" : "",
                table[k].def[0] ? table[k].def : "(none)",
                table[k].def[0] ? "`" : "", table[k].unit);
        /* A '|' inside a cell must be escaped in Markdown. */
        for (c = range; *c; c++)
            fputs(*c == '|' ? "\\|" : (char[]){*c, '\0'}, fp);
        fprintf(fp, " | %s | %s |\n", table[k].required ? "yes" : "no",
                table[k].doc);
    }
}

/* The real keys added after checkpoints had a parameter hash. */
static int added_later(int k)
{
    return k == SD_PARAM_reverse_every || k == SD_PARAM_travel ||
           k == SD_PARAM_snapshot_spacing || k == SD_PARAM_time_max;
}

uint64_t sd_params_hash(const struct sd_params *p)
{
    uint64_t h = 1469598103934665603u;
    char buf[64];
    int k;
    for (k = 0; k < SD_PARAM_COUNT; k++) {
        const char *slot = (const char *)p + table[k].offset;
        const char *s = buf;
        /* Where the output goes, and how the disks sit in memory, change
         * no result: a run may resume with other values. */
        if (k == SD_PARAM_out || k == SD_PARAM_reorder_every)
            continue;
        /* A key added later hashes only when used (not 0), so the
         * checkpoints of runs without it keep their bytes. */
        SD_ASSERT(!added_later(k) || table[k].kind == KIND_REAL);
        if (added_later(k) && *(const double *)(const void *)slot == 0.0)
            continue;
        if (table[k].kind == KIND_INT)
            snprintf(buf, sizeof buf, "%llu",
                     (unsigned long long)*(const uint64_t *)(const void *)slot);
        else if (table[k].kind == KIND_REAL)
            snprintf(buf, sizeof buf, "%.17g",
                     *(const double *)(const void *)slot);
        else
            s = *(char *const *)(const void *)slot;
        for (; *s; s++) {
            h ^= (unsigned char)*s;
            h *= 1099511628211u;
        }
        h ^= 0xff;
        h *= 1099511628211u;
    }
    return h;
}
