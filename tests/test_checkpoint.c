/* Restart files: bit-exact round trip and every refusal. */
#include "testlib.h"

#include "softdisk/checkpoint.h"

static char *write_sample(const char *dir, struct sd_state **sp,
                          size_t *len)
{
    static char path[512];
    struct sd_state *s = sd_test_random_state(100, 0.9137,
                                              SD_POTENTIAL_HERTZIAN, 1, 97);
    struct sd_checkpoint_meta m = {0x0123456789abcdefu, 4242u, 1.2521606, 1};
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
    expect_refusal(path, 8, -1, 0x02, "format version 3");
    expect_refusal(path, 12, -1, 0x05, "another byte order");
    expect_refusal(path, len / 2, -1, 0x01, "checksum mismatch");
    expect_refusal(path, len - 1, -1, 0x80, "checksum mismatch");
    expect_refusal(path, 0, (long)len - 100, 0, "checksum mismatch");
    expect_refusal(path, 0, 10, 0, "not a softdisk checkpoint");
    {
        struct sd_state *t = NULL;
        struct sd_checkpoint_meta m;
        struct sd_error err;
        assert_int_equal(sd_checkpoint_read("/nonexistent/c.bin", &t, &m,
                                            &err),
                         SD_EIO);
    }
    sd_state_free(s);
    sd_test_rmdir(dir);
}

static void test_checkpoint_refuses_nonfinite_state(void **state)
{
    const char *dir = sd_test_tmpdir();
    char path[512];
    struct sd_state *s = sd_test_random_state(10, 0.5, SD_POTENTIAL_HARMONIC,
                                              1, 98);
    struct sd_checkpoint_meta m = {1, 2, 3.0, 0};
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
    struct sd_state *s = sd_test_random_state(10, 0.5, SD_POTENTIAL_HARMONIC,
                                              1, 99);
    struct sd_state *t = NULL;
    struct sd_checkpoint_meta m = {1, 2, 3.0, 0};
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_checkpoint_round_trip_is_bit_exact),
        cmocka_unit_test(test_checkpoint_refuses_damaged_files),
        cmocka_unit_test(test_checkpoint_refuses_nonfinite_state),
        cmocka_unit_test(test_checkpoint_refuses_a_box_out_of_range),
    };
    return cmocka_run_group_tests_name("checkpoint", tests, NULL, NULL);
}
