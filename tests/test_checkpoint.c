/* Restart files: bit-exact round trip, and the refusal of damaged,
 * truncated, foreign, wrong-version, wrong-byte-order and out-of-range
 * files and of non-finite states. */
#include "testlib.h"

#include "softdisk/checkpoint.h"

static char *write_sample(const char *dir, struct sd_state **sp, size_t *len)
{
    static char path[512];
    struct sd_state *s =
        sd_test_random_state(100, 0.9137, SD_POTENTIAL_HERTZIAN, 1, 97);
    struct sd_checkpoint_meta m = {0x0123456789abcdefu, 4242u, 1.2521606, 1,
                                   SD_CHECKPOINT_VERSION};
    struct sd_error err;
    s->box.gamma = 3.1415926535897931;
    s->box.offset = 0.1234567890123 * s->box.L;
    s->step = 987654321u;
    s->dt = 0.085;
    s->p0 = 4.858e-3;
    snprintf(path, sizeof path, "%s/c.bin", dir);
    assert_int_equal(sd_checkpoint_write(path, s, &m, &err), SD_OK);
    *sp = s;
    free(sd_test_slurp(path, len));
    return path;
}

static void test_checkpoint_round_trip_is_bit_exact(void **state)
{
    const char *dir = sd_test_tmpdir();
    struct sd_state *s, *t = NULL;
    struct sd_checkpoint_meta m;
    struct sd_error err;
    size_t len, i;
    const char *path = write_sample(dir, &s, &len);
    (void)state;
    assert_int_equal(sd_checkpoint_read(path, &t, &m, &err), SD_OK);
    assert_true(m.params_hash == 0x0123456789abcdefu);
    assert_true(m.series_bytes == 4242u);
    sd_assert_bits_equal(m.lambda_max, 1.2521606);
    assert_true(t->step == s->step && t->N == s->N);
    sd_assert_bits_equal(t->box.gamma, s->box.gamma);
    sd_assert_bits_equal(t->box.offset, s->box.offset);
    sd_assert_bits_equal(t->box.L, s->box.L);
    sd_assert_bits_equal(t->dt, s->dt);
    sd_assert_bits_equal(t->p0, s->p0);
    assert_int_equal(t->potential, SD_POTENTIAL_HERTZIAN);
    for (i = 0; i < s->N; i++) {
        sd_assert_bits_equal(t->x[i], s->x[i]);
        sd_assert_bits_equal(t->y[i], s->y[i]);
        sd_assert_bits_equal(t->a[i], s->a[i]);
    }
    sd_state_free(s);
    sd_state_free(t);
    sd_test_rmdir(dir);
}

/* Change the file and expect a refusal with a message. */
static void expect_refusal(const char *path, size_t at, long cut,
                           unsigned char xor_byte, const char *msg)
{
    char *buf;
    size_t len;
    FILE *fp;
    struct sd_state *t = NULL;
    struct sd_checkpoint_meta m;
    struct sd_error err;
    buf = sd_test_slurp(path, &len);
    assert_non_null(buf);
    if (cut >= 0)
        len = (size_t)cut;
    else
        buf[at] ^= (char)xor_byte;
    fp = fopen(path, "wb");
    fwrite(buf, 1, len, fp);
    fclose(fp);
    assert_int_equal(sd_checkpoint_read(path, &t, &m, &err), SD_EFORMAT);
    if (strstr(err.msg, msg) == NULL)
        fail_msg("expected '%s' in '%s'", msg, err.msg);
    assert_null(t);
    /* Put the byte back for the next case. */
    if (cut < 0) {
        buf[at] ^= (char)xor_byte;
        fp = fopen(path, "wb");
        fwrite(buf, 1, len, fp);
        fclose(fp);
    }
    free(buf);
}

static void test_checkpoint_refuses_damaged_files(void **state)
{
    const char *dir = sd_test_tmpdir();
    struct sd_state *s;
    size_t len;
    const char *path = write_sample(dir, &s, &len);
    (void)state;
    expect_refusal(path, 0, -1, 0x20, "not a softdisk checkpoint");
    expect_refusal(path, 8, -1, 0x04, "format version 6");
    expect_refusal(path, 12, -1, 0x05, "another byte order");
    expect_refusal(path, len / 2, -1, 0x01, "checksum mismatch");
    expect_refusal(path, len - 1, -1, 0x80, "checksum mismatch");
    expect_refusal(path, 0, (long)len - 100, 0, "checksum mismatch");
    expect_refusal(path, 0, 10, 0, "not a softdisk checkpoint");
    {
        struct sd_state *t = NULL;
        struct sd_checkpoint_meta m;
        struct sd_error err;
        assert_int_equal(sd_checkpoint_read("/nonexistent/c.bin", &t, &m, &err),
                         SD_EIO);
    }
    sd_state_free(s);
    sd_test_rmdir(dir);
}

static void test_checkpoint_refuses_nonfinite_state(void **state)
{
    const char *dir = sd_test_tmpdir();
    char path[512];
    struct sd_state *s =
        sd_test_random_state(10, 0.5, SD_POTENTIAL_HARMONIC, 1, 98);
    struct sd_checkpoint_meta m = {1, 2, 3.0, 0, SD_CHECKPOINT_VERSION};
    struct sd_error err;
    FILE *fp;
    (void)state;
    snprintf(path, sizeof path, "%s/c.bin", dir);
    s->x[4] = (double)INFINITY;
    assert_int_equal(sd_checkpoint_write(path, s, &m, &err), SD_ENONFINITE);
    fp = fopen(path, "rb");
    assert_null(fp);
    sd_state_free(s);
    sd_test_rmdir(dir);
}

static void test_checkpoint_refuses_a_box_out_of_range(void **state)
{
    /* A valid checksum over an offset outside [0, L): the box checks of
     * the reader refuse it (a NaN offset would silently drop pairs). */
    const char *dir = sd_test_tmpdir();
    char path[512];
    struct sd_state *s =
        sd_test_random_state(10, 0.5, SD_POTENTIAL_HARMONIC, 1, 99);
    struct sd_state *t = NULL;
    struct sd_checkpoint_meta m = {1, 2, 3.0, 0, SD_CHECKPOINT_VERSION};
    struct sd_error err;
    (void)state;
    snprintf(path, sizeof path, "%s/c.bin", dir);
    s->box.offset = s->box.L;
    assert_int_equal(sd_checkpoint_write(path, s, &m, &err), SD_OK);
    assert_int_equal(sd_checkpoint_read(path, &t, &m, &err), SD_EFORMAT);
    assert_non_null(strstr(err.msg, "outside [0, L)"));
    s->box.offset = 1.0;
    s->box.lees_edwards = 0;
    assert_int_equal(sd_checkpoint_write(path, s, &m, &err), SD_OK);
    assert_int_equal(sd_checkpoint_read(path, &t, &m, &err), SD_EFORMAT);
    assert_non_null(strstr(err.msg, "periodic"));
    assert_null(t);
    sd_state_free(s);
    sd_test_rmdir(dir);
}

/* The checksum is FNV-1a 64 as published (offset basis
 * 14695981039346656037, prime 1099511628211): the reference test vectors
 * of the FNV authors, and a file's last 8 bytes against the function
 * written out here from the published algorithm. */
static void test_checkpoint_checksum_is_standard_fnv1a(void **state)
{
    const char *dir = sd_test_tmpdir();
    struct sd_state *s;
    size_t len, i;
    const char *path = write_sample(dir, &s, &len);
    unsigned char *buf = (unsigned char *)sd_test_slurp(path, &len);
    uint64_t h = 0xcbf29ce484222325u, stored;
    (void)state;
    assert_true(sd_checkpoint_fnv1a("", 0) == 0xcbf29ce484222325u);
    assert_true(sd_checkpoint_fnv1a("a", 1) == 0xaf63dc4c8601ec8cu);
    assert_true(sd_checkpoint_fnv1a("foobar", 6) == 0x85944171f73967e8u);
    for (i = 0; i + 8 < len; i++) {
        h ^= buf[i];
        h *= 0x100000001b3u;
    }
    memcpy(&stored, buf + len - 8, 8);
    assert_true(stored == h);
    {
        uint32_t version;
        memcpy(&version, buf + 8, 4);
        assert_true(version == 2u);
    }
    free(buf);
    sd_state_free(s);
    sd_test_rmdir(dir);
}

/* Format 1 (checksum from the basis 1469598103934665603) is still read: a
 * file written by the code of format 1 (the fuzz corpus), and each
 * checksum only with its own version. */
static void test_checkpoint_reads_format_1(void **state)
{
    const char *dir = sd_test_tmpdir();
    const char *v1 = "tests/fuzz/corpus/checkpoint/ss16.bin";
    struct sd_state *t = NULL;
    struct sd_checkpoint_meta m;
    struct sd_error err;
    char path[512];
    size_t len;
    unsigned char *buf = (unsigned char *)sd_test_slurp(v1, &len);
    uint64_t h;
    FILE *fp;
    (void)state;
    assert_non_null(buf);
    assert_true(buf[8] == 1);
    assert_int_equal(sd_checkpoint_read(v1, &t, &m, &err), SD_OK);
    assert_true(m.version == 1u && t->N == 16u);
    sd_state_free(t);
    t = NULL;
    /* The same bytes with the standard checksum are not format 1. */
    h = sd_checkpoint_fnv1a(buf, len - 8);
    memcpy(buf + len - 8, &h, 8);
    snprintf(path, sizeof path, "%s/c.bin", dir);
    fp = fopen(path, "wb");
    fwrite(buf, 1, len, fp);
    fclose(fp);
    assert_int_equal(sd_checkpoint_read(path, &t, &m, &err), SD_EFORMAT);
    assert_non_null(strstr(err.msg, "checksum mismatch"));
    /* ... and become a valid format 2 file with version 2. */
    buf[8] = 2;
    h = sd_checkpoint_fnv1a(buf, len - 8);
    memcpy(buf + len - 8, &h, 8);
    fp = fopen(path, "wb");
    fwrite(buf, 1, len, fp);
    fclose(fp);
    assert_int_equal(sd_checkpoint_read(path, &t, &m, &err), SD_OK);
    assert_true(m.version == 2u);
    sd_state_free(t);
    free(buf);
    sd_test_rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_checkpoint_round_trip_is_bit_exact),
        cmocka_unit_test(test_checkpoint_refuses_damaged_files),
        cmocka_unit_test(test_checkpoint_refuses_nonfinite_state),
        cmocka_unit_test(test_checkpoint_refuses_a_box_out_of_range),
        cmocka_unit_test(test_checkpoint_checksum_is_standard_fnv1a),
        cmocka_unit_test(test_checkpoint_reads_format_1),
    };
    return cmocka_run_group_tests_name("checkpoint", tests, NULL, NULL);
}
