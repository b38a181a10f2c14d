/* Bit-exact restart files (docs/checkpoint.md). */
#include "softdisk/checkpoint.h"

#include "softdisk/io.h"
#include "softdisk/params.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAGIC "softdisk"
#define BOM 0x01020304u
#define NAME_LEN 24
enum { T_U64 = 1, T_F64 = 2, T_F64_ARRAY = 3 };

/* FNV-1a 64 from offset basis h. */
static uint64_t fnv1a_from(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211u;
    }
    return h;
}

uint64_t sd_checkpoint_fnv1a(const void *data, size_t n)
{
    return fnv1a_from(14695981039346656037u, data, n);
}

uint64_t sd_checkpoint_fnv1a_v1(const void *data, size_t n)
{
    return fnv1a_from(1469598103934665603u, data, n);
}

uint64_t sd_checkpoint_params_hash(const struct sd_checkpoint_meta *meta,
                                   const struct sd_params *p)
{
    SD_ASSERT(meta->version == 1 || meta->version == SD_CHECKPOINT_VERSION);
    return meta->version == 1 ? sd_params_hash_v1(p) : sd_params_hash(p);
}

/* A growing byte buffer. */
struct buf {
    unsigned char *p;
    size_t n, cap;
    int failed;
};

static void put(struct buf *b, const void *data, size_t n)
{
    if (b->failed)
        return;
    if (b->n + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        unsigned char *q;
        while (cap < b->n + n)
            cap *= 2;
        q = realloc(b->p, cap);
        if (q == NULL) {
            b->failed = 1;
            return;
        }
        b->p = q;
        b->cap = cap;
    }
    memcpy(b->p + b->n, data, n);
    b->n += n;
}

static void put_u32(struct buf *b, uint32_t v)
{
    put(b, &v, sizeof v);
}

static void put_field(struct buf *b, const char *name, uint32_t type,
                      uint64_t count, const void *data)
{
    char nm[NAME_LEN];
    memset(nm, 0, sizeof nm);
    strncpy(nm, name, NAME_LEN - 1);
    put(b, nm, sizeof nm);
    put_u32(b, type);
    put(b, &count, sizeof count);
    put(b, data, (size_t)count * 8u);
}

/* The writer proper; s is in label order. */
static enum sd_status write_checkpoint(const char *path,
                                       const struct sd_state *s,
                                       const struct sd_checkpoint_meta *meta,
                                       struct sd_error *err)
{
    struct buf b = {NULL, 0, 0, 0};
    struct sd_io_atomic a;
    uint64_t u, h;
    double d;
    /* 7 integers, 6 doubles, 3 arrays, and 2 direction arrays if any. */
    uint32_t nfields = 16 + (s->nx != NULL ? 2 : 0);
    enum sd_status st;
    size_t i;
    for (i = 0; i < s->N; i++)
        if (!(isfinite(s->x[i]) && isfinite(s->y[i])))
            SD_RETURN_ERROR(err, SD_ENONFINITE,
                            "refusing to checkpoint: disk %zu position is "
                            "not finite",
                            i);
    put(&b, MAGIC, 8);
    put_u32(&b, SD_CHECKPOINT_VERSION);
    put_u32(&b, BOM);
    put_u32(&b, nfields);
#define U64(name, value)                                                       \
    (u = (uint64_t)(value), put_field(&b, name, T_U64, 1, &u))
#define F64(name, value) (d = (value), put_field(&b, name, T_F64, 1, &d))
    U64("N", s->N);
    U64("step", s->step);
    U64("lees_edwards", s->box.lees_edwards);
    U64("potential", s->potential);
    U64("params_hash", meta->params_hash);
    U64("series_bytes", meta->series_bytes);
    U64("finished", meta->finished);
    F64("L", s->box.L);
    F64("gamma", s->box.gamma);
    F64("offset", s->box.offset);
    F64("dt", s->dt);
    F64("p0", s->p0);
    F64("lambda_max", meta->lambda_max);
#undef U64
#undef F64
    put_field(&b, "a", T_F64_ARRAY, s->N, s->a);
    put_field(&b, "x", T_F64_ARRAY, s->N, s->x);
    put_field(&b, "y", T_F64_ARRAY, s->N, s->y);
    if (s->nx != NULL) {
        put_field(&b, "nx", T_F64_ARRAY, s->N, s->nx);
        put_field(&b, "ny", T_F64_ARRAY, s->N, s->ny);
    }
    if (b.failed) {
        free(b.p);
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for the checkpoint");
    }
    h = sd_checkpoint_fnv1a(b.p, b.n);
    put(&b, &h, sizeof h);
    st = sd_io_atomic_open(&a, path, err);
    if (st == SD_OK) {
        if (fwrite(b.p, 1, b.n, a.fp) != b.n) {
            sd_io_atomic_abort(&a);
            st = sd_error_set(err, SD_EIO, __FILE__, __LINE__,
                              "cannot write %s", path);
        } else {
            st = sd_io_atomic_commit(&a, err);
        }
    }
    free(b.p);
    return st;
}

enum sd_status sd_checkpoint_write(const char *path, const struct sd_state *s,
                                   const struct sd_checkpoint_meta *meta,
                                   struct sd_error *err)
{
    struct sd_state *copy;
    const struct sd_state *w = sd_state_in_label_order(s, &copy, err);
    enum sd_status st;
    if (w == NULL)
        return SD_ENOMEM;
    st = write_checkpoint(path, w, meta, err);
    sd_state_free(copy);
    return st;
}

struct field {
    char name[NAME_LEN];
    uint32_t type;
    uint64_t count;
    const unsigned char *data;
};

static const struct field *get(const struct field *f, uint32_t n,
                               const char *name, uint32_t type)
{
    uint32_t k;
    for (k = 0; k < n; k++)
        if (strcmp(f[k].name, name) == 0 && f[k].type == type)
            return &f[k];
    return NULL;
}

/* The whole file into *p (n bytes; the caller frees it). */
static enum sd_status slurp(const char *path, unsigned char **p, size_t *n,
                            struct sd_error *err)
{
    FILE *fp = fopen(path, "rb");
    long len;
    *p = NULL;
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s: %s", path,
                        strerror(errno));
    if (fseek(fp, 0, SEEK_END) != 0 || (len = ftell(fp)) < 0 ||
        fseek(fp, 0, SEEK_SET) != 0) {
        fclose(fp);
        SD_RETURN_ERROR(err, SD_EIO, "cannot read %s", path);
    }
    *n = (size_t)len;
    *p = malloc(*n ? *n : 1);
    if (*p == NULL || fread(*p, 1, *n, fp) != *n) {
        fclose(fp);
        SD_RETURN_ERROR(err, SD_EIO, "cannot read %s", path);
    }
    fclose(fp);
    return SD_OK;
}

#define BAD(...) SD_RETURN_ERROR(err, SD_EFORMAT, __VA_ARGS__)

/* Magic, byte order, version and checksum, then the field table into
 * *fields (nf entries, pointing into p; the caller frees the table). */
static enum sd_status parse_fields(const char *path, const unsigned char *p,
                                   size_t n, uint32_t *version,
                                   struct field **fields, uint32_t *nf,
                                   struct sd_error *err)
{
    uint32_t bom, k;
    uint64_t h, stored;
    size_t pos;
    struct field *f;
    *fields = NULL;
    if (n < 28 || memcmp(p, MAGIC, 8) != 0)
        BAD("%s is not a softdisk checkpoint (no magic)", path);
    memcpy(version, p + 8, 4);
    memcpy(&bom, p + 12, 4);
    memcpy(nf, p + 16, 4);
    if (bom != BOM)
        BAD("%s was written with another byte order (marker 0x%08x)", path,
            (unsigned)bom);
    /* Format 1 differs only in the offset basis of its checksum (and of
     * the parameter hash it stores). */
    if (*version != 1 && *version != SD_CHECKPOINT_VERSION)
        BAD("%s has checkpoint format version %u; this softdisk reads 1 "
            "and %u",
            path, (unsigned)*version, SD_CHECKPOINT_VERSION);
    memcpy(&stored, p + n - 8, 8);
    h = *version == 1 ? sd_checkpoint_fnv1a_v1(p, n - 8)
                      : sd_checkpoint_fnv1a(p, n - 8);
    if (h != stored)
        BAD("%s is corrupt or truncated (checksum mismatch)", path);
    if (*nf > 64)
        BAD("%s: implausible field count %u", path, (unsigned)*nf);
    f = calloc(*nf ? *nf : 1, sizeof *f);
    if (f == NULL)
        BAD("no memory for %s", path);
    *fields = f;
    pos = 20;
    for (k = 0; k < *nf; k++) {
        if (pos + NAME_LEN + 12 > n - 8)
            BAD("%s: field %u runs past the end", path, (unsigned)k);
        memcpy(f[k].name, p + pos, NAME_LEN);
        f[k].name[NAME_LEN - 1] = '\0';
        memcpy(&f[k].type, p + pos + NAME_LEN, 4);
        memcpy(&f[k].count, p + pos + NAME_LEN + 4, 8);
        pos += NAME_LEN + 12;
        if (f[k].count > (n - 8 - pos) / 8)
            BAD("%s: field '%s' runs past the end", path, f[k].name);
        f[k].data = p + pos;
        pos += (size_t)f[k].count * 8u;
    }
    if (pos != n - 8)
        BAD("%s: %zu unexplained bytes after the fields", path, n - 8 - pos);
    return SD_OK;
}

/* The arrays of N values: radii, positions, and the directions if
 * present (both or neither). */
static enum sd_status read_arrays(const char *path, const struct field *fields,
                                  uint32_t nf, struct sd_state *s,
                                  struct sd_error *err)
{
    const size_t N = s->N;
    const struct field *fx = get(fields, nf, "nx", T_F64_ARRAY);
    const struct field *fy = get(fields, nf, "ny", T_F64_ARRAY);
    memcpy(s->a, get(fields, nf, "a", T_F64_ARRAY)->data, N * 8);
    memcpy(s->x, get(fields, nf, "x", T_F64_ARRAY)->data, N * 8);
    memcpy(s->y, get(fields, nf, "y", T_F64_ARRAY)->data, N * 8);
    if ((fx == NULL) != (fy == NULL) ||
        (fx != NULL && (fx->count != N || fy->count != N)))
        BAD("%s: direction fields incomplete", path);
    if (fx != NULL) {
        s->nx = malloc(N * 8);
        s->ny = malloc(N * 8);
        if (s->nx == NULL || s->ny == NULL)
            BAD("no memory for directions");
        memcpy(s->nx, fx->data, N * 8);
        memcpy(s->ny, fy->data, N * 8);
    }
    return SD_OK;
}

/* The state and the run's metadata from the fields. */
static enum sd_status read_state(const char *path, const struct field *fields,
                                 uint32_t nf, uint32_t version,
                                 struct sd_state **out,
                                 struct sd_checkpoint_meta *meta,
                                 struct sd_error *err)
{
    static const char *u64s[] = {"N",         "step",        "lees_edwards",
                                 "potential", "params_hash", "series_bytes",
                                 "finished"};
    static const char *f64s[] = {"L",  "gamma", "offset",
                                 "dt", "p0",    "lambda_max"};
    static const char *arrays[] = {"a", "x", "y"};
    uint64_t uv[7], N;
    double fv[6];
    size_t q;
    struct sd_state *s;
    enum sd_status st;
    for (q = 0; q < 7; q++) {
        const struct field *f = get(fields, nf, u64s[q], T_U64);
        if (f == NULL || f->count != 1)
            BAD("%s: missing field '%s'", path, u64s[q]);
        memcpy(&uv[q], f->data, 8);
    }
    for (q = 0; q < 6; q++) {
        const struct field *f = get(fields, nf, f64s[q], T_F64);
        if (f == NULL || f->count != 1)
            BAD("%s: missing field '%s'", path, f64s[q]);
        memcpy(&fv[q], f->data, 8);
    }
    N = uv[0];
    for (q = 0; q < 3; q++) {
        const struct field *f = get(fields, nf, arrays[q], T_F64_ARRAY);
        if (f == NULL || f->count != N)
            BAD("%s: field '%s' missing or not of N = %llu values", path,
                arrays[q], (unsigned long long)N);
    }
    if (uv[3] > 1)
        BAD("%s: unknown potential %llu", path, (unsigned long long)uv[3]);
    *out = s = sd_state_alloc((size_t)N);
    if (s == NULL)
        BAD("no memory for %llu disks", (unsigned long long)N);
    st = read_arrays(path, fields, nf, s, err);
    if (st != SD_OK)
        return st;
    s->step = uv[1];
    s->potential = (enum sd_potential)uv[3];
    /* The box through its own checks: L > 0, offset in [0, L), none on a
     * periodic box, all finite. */
    if (sd_box_init(&s->box, fv[0], uv[2] != 0, err) != SD_OK ||
        sd_box_set_shear(&s->box, fv[1], fv[2], err) != SD_OK) {
        sd_error_prefix(err, "%s", path);
        if (err != NULL)
            err->code = SD_EFORMAT;
        return SD_EFORMAT;
    }
    if (!(fv[3] >= 0.0 && isfinite(fv[3])))
        BAD("%s: dt = %g is not finite and >= 0", path, fv[3]);
    s->dt = fv[3];
    s->p0 = fv[4];
    meta->params_hash = uv[4];
    meta->series_bytes = uv[5];
    meta->finished = uv[6] != 0;
    meta->lambda_max = fv[5];
    meta->version = version;
    st = sd_state_validate(s, err);
    if (st != SD_OK)
        sd_error_prefix(err, "%s", path);
    return st;
}

#undef BAD

enum sd_status sd_checkpoint_read(const char *path, struct sd_state **out,
                                  struct sd_checkpoint_meta *meta,
                                  struct sd_error *err)
{
    unsigned char *p = NULL;
    struct field *fields = NULL;
    struct sd_state *s = NULL;
    size_t n = 0;
    uint32_t version = 0, nf = 0;
    enum sd_status st = slurp(path, &p, &n, err);
    *out = NULL;
    if (st == SD_OK)
        st = parse_fields(path, p, n, &version, &fields, &nf, err);
    if (st == SD_OK)
        st = read_state(path, fields, nf, version, &s, meta, err);
    free(p);
    free(fields);
    if (st != SD_OK) {
        sd_state_free(s);
        return st;
    }
    *out = s;
    return SD_OK;
}
