/* Neighbour search against the brute-force oracle (physics.md §4). */
#include "testlib.h"

#include "softdisk/cells.h"

/* Pair sets of the cell search and of brute force are the same. */
static void assert_same_pairs(const struct sd_state *s, double skin)
{
    struct sd_pairs a, b;
    struct sd_error err;
    uint64_t *ka, *kb;
    size_t na, nb, k;
    sd_cells_pairs_init(&a);
    sd_cells_pairs_init(&b);
    assert_int_equal(sd_cells_pairs_cell(s, skin, &a, &err), SD_OK);
    assert_int_equal(sd_cells_pairs_brute(s, skin, &b, &err), SD_OK);
    na = sd_test_pair_keys(&a, s->N, &ka);
    nb = sd_test_pair_keys(&b, s->N, &kb);
    if (na != nb)
        print_error("cell list %zu pairs, brute force %zu (offset %.17g)\n", na,
                    nb, s->box.offset);
    assert_int_equal(na, nb);
    for (k = 0; k < na; k++)
        assert_true(ka[k] == kb[k]);
    assert_true(na > 0);
    free(ka);
    free(kb);
    sd_cells_pairs_free(&a);
    sd_cells_pairs_free(&b);
}

static void test_cells_pairs_equal_brute_at_le_offsets(void **state)
{
    uint64_t seed = sd_test_seed(20261212);
    int rep;
    (void)state;
    for (rep = 0; rep < 4; rep++) {
        struct sd_state *s = sd_test_random_state(
            600, 0.9137, SD_POTENTIAL_HARMONIC, 1, seed + (uint64_t)rep);
        const double L = s->box.L;
        const double offsets[] = {0.0,   0.5 * L,     L - 1e-12,
                                  1e-13, 0.37137 * L, 0.999 * L};
        size_t k;
        for (k = 0; k < sizeof offsets / sizeof offsets[0]; k++) {
            s->box.offset = offsets[k];
            assert_same_pairs(s, 0.0);
            assert_same_pairs(s, 0.4);
        }
        sd_state_free(s);
    }
}

static void test_cells_pairs_equal_brute_just_after_offset_wrap(void **state)
{
    struct sd_state *s =
        sd_test_random_state(400, 0.88, SD_POTENTIAL_HERTZIAN, 1, 77);
    int k;
    (void)state;
    /* Shear until the reduced offset wraps past L, checking on the way. */
    s->box.offset = s->box.L - 0.05;
    for (k = 0; k < 12; k++) {
        sd_box_shear(&s->box, 0.01 / s->box.L);
        assert_same_pairs(s, 0.3);
    }
    assert_true(s->box.offset < 0.1);
    sd_state_free(s);
}

static void test_cells_pairs_equal_brute_across_corners(void **state)
{
    /* Disks packed around the four corners, where both images meet. */
    struct sd_state *s = sd_state_alloc(64);
    struct sd_error err;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    size_t i;
    const double offsets[] = {0.0, 3.3, 17.77};
    size_t k;
    (void)state;
    gsl_rng_set(r, 909);
    assert_int_equal(
        sd_state_init_mixture(s, 0.3, SD_POTENTIAL_HARMONIC, 1, &err), SD_OK);
    for (i = 0; i < s->N; i++) {
        double u = 3.0 * gsl_rng_uniform(r), v = 3.0 * gsl_rng_uniform(r);
        s->x[i] = (i % 2) ? u : s->box.L - u;
        s->y[i] = ((i / 2) % 2) ? v : s->box.L - v;
        sd_box_wrap(&s->box, &s->x[i], &s->y[i]);
    }
    for (k = 0; k < 3; k++) {
        s->box.offset = offsets[k];
        assert_same_pairs(s, 0.0);
        assert_same_pairs(s, 0.7);
    }
    gsl_rng_free(r);
    sd_state_free(s);
}

static void test_cells_pairs_equal_brute_in_smallest_boxes(void **state)
{
    /* Boxes of 2 to 4 cells a side, where neighbour cells repeat. */
    size_t N;
    (void)state;
    for (N = 8; N <= 40; N += 8) {
        struct sd_state *s =
            sd_test_random_state(N, 0.85, SD_POTENTIAL_HARMONIC, 1, 1000 + N);
        double skin = 0.5 * s->box.L - 2.8 - 1e-9;
        int k;
        if (skin > 1.0)
            skin = 1.0;
        for (k = 0; k < 7; k++) {
            s->box.offset = s->box.L * (double)k / 7.3;
            assert_same_pairs(s, skin);
        }
        sd_state_free(s);
    }
}

static void test_cells_verlet_list_covers_contacts_until_stale(void **state)
{
    /* Move disks randomly by small steps and shear; while the list is not
     * stale every overlapping pair must be in it. */
    struct sd_state *s =
        sd_test_random_state(500, 0.9, SD_POTENTIAL_HARMONIC, 1, 31);
    struct sd_error err;
    struct sd_cells *c = sd_cells_alloc(s, 0.4, &err);
    struct sd_pairs b;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    int step, checked = 0;
    (void)state;
    gsl_rng_set(r, 32);
    sd_cells_pairs_init(&b);
    assert_non_null(c);
    assert_int_equal(sd_cells_rebuild(c, s, &err), SD_OK);
    for (step = 0; step < 400; step++) {
        size_t i;
        uint64_t *kv, *kb;
        size_t nv, nb, k, m = 0;
        for (i = 0; i < s->N; i++) {
            s->x[i] += 0.02 * (gsl_rng_uniform(r) - 0.5);
            s->y[i] += 0.02 * (gsl_rng_uniform(r) - 0.5);
            sd_box_wrap(&s->box, &s->x[i], &s->y[i]);
        }
        sd_box_shear(&s->box, 0.004 / s->box.L);
        if (sd_cells_stale(c, s)) {
            assert_int_equal(sd_cells_rebuild(c, s, &err), SD_OK);
            continue;
        }
        assert_int_equal(sd_cells_pairs_brute(s, 0.0, &b, &err), SD_OK);
        nv = sd_test_pair_keys(&c->pairs, s->N, &kv);
        nb = sd_test_pair_keys(&b, s->N, &kb);
        /* Every contact (brute, skin 0) is in the Verlet list. */
        for (k = 0; k < nb; k++) {
            while (m < nv && kv[m] < kb[k])
                m++;
            assert_true(m < nv && kv[m] == kb[k]);
        }
        checked++;
        free(kv);
        free(kb);
    }
    assert_true(c->rebuilds > 2);
    assert_true(checked > 100);
    sd_cells_pairs_free(&b);
    sd_cells_free(c);
    gsl_rng_free(r);
    sd_state_free(s);
}

static void test_cells_stale_after_moving_half_the_skin(void **state)
{
    struct sd_state *s =
        sd_test_random_state(200, 0.9, SD_POTENTIAL_HARMONIC, 1, 5);
    struct sd_error err;
    struct sd_cells *c = sd_cells_alloc(s, 0.4, &err);
    (void)state;
    assert_int_equal(sd_cells_rebuild(c, s, &err), SD_OK);
    assert_false(sd_cells_stale(c, s));
    /* One disk moving 0.19 leaves the list valid; two moving 0.21 do not
     * (u1 + u2 = 0.42 >= 0.4). */
    s->x[3] = s->x[3] + 0.19 < s->box.L ? s->x[3] + 0.19 : s->x[3] - 0.19;
    assert_false(sd_cells_stale(c, s));
    s->x[3] = c->x0[3];
    s->y[7] = s->y[7] + 0.21 < s->box.L ? s->y[7] + 0.21 : s->y[7] - 0.21;
    s->y[9] = s->y[9] + 0.21 < s->box.L ? s->y[9] + 0.21 : s->y[9] - 0.21;
    assert_true(sd_cells_stale(c, s));
    s->y[7] = c->y0[7];
    s->y[9] = c->y0[9];
    /* The offset moving 0.3 under disks that stay put is a displacement
     * from the affine flow of up to 0.3 near y = L. */
    sd_box_shear(&s->box, 0.3 / s->box.L);
    assert_true(sd_cells_stale(c, s));
    sd_cells_free(c);
    sd_state_free(s);
}

static void test_cells_affine_flow_keeps_the_list(void **state)
{
    /* Every disk carried exactly by the flow x += dg y through a strain
     * of 0.02 (the top of the box moves by 0.02 L, far beyond the skin):
     * the list stays valid, since only (1 - sigma_min) rc ~ 0.03 counts,
     * and it covers every contact (checked by brute force). */
    struct sd_state *s =
        sd_test_random_state(2000, 0.9, SD_POTENTIAL_HARMONIC, 1, 8);
    struct sd_error err;
    struct sd_cells *c = sd_cells_alloc(s, 0.4, &err);
    struct sd_pairs b;
    uint64_t *kv, *kb;
    size_t i, k, nv, nb, m = 0;
    const double dg = 0.02;
    (void)state;
    sd_cells_pairs_init(&b);
    assert_int_equal(sd_cells_rebuild(c, s, &err), SD_OK);
    assert_true(dg * s->box.L > 1.0);
    for (i = 0; i < s->N; i++) {
        s->x[i] += dg * s->y[i];
        sd_box_wrap(&s->box, &s->x[i], &s->y[i]);
    }
    sd_box_shear(&s->box, dg);
    assert_false(sd_cells_stale(c, s));
    assert_int_equal(sd_cells_pairs_brute(s, 0.0, &b, &err), SD_OK);
    nv = sd_test_pair_keys(&c->pairs, s->N, &kv);
    nb = sd_test_pair_keys(&b, s->N, &kb);
    assert_true(nb > s->N);
    for (k = 0; k < nb; k++) {
        while (m < nv && kv[m] < kb[k])
            m++;
        assert_true(m < nv && kv[m] == kb[k]);
    }
    free(kv);
    free(kb);
    /* A strain of 0.3 shrinks some far pairs by (1 - sigma_min) rc > 0.4. */
    for (i = 0; i < s->N; i++) {
        s->x[i] += 0.28 * s->y[i];
        sd_box_wrap(&s->box, &s->x[i], &s->y[i]);
    }
    sd_box_shear(&s->box, 0.28);
    assert_true(sd_cells_stale(c, s));
    sd_cells_pairs_free(&b);
    sd_cells_free(c);
    sd_state_free(s);
}

static void test_cells_narrow_box_is_an_error(void **state)
{
    struct sd_state *s =
        sd_test_random_state(4, 0.7, SD_POTENTIAL_HARMONIC, 0, 1);
    struct sd_error err;
    struct sd_pairs p;
    (void)state;
    sd_cells_pairs_init(&p);
    /* N = 4 at phi 0.7: L = 5.15 < 2 (2.8 + 0) = 5.6. */
    assert_null(sd_cells_alloc(s, 0.0, &err));
    assert_int_equal(err.code, SD_EBOX);
    assert_non_null(strstr(err.msg, "smaller than 2 (d_max + skin)"));
    assert_int_equal(sd_cells_pairs_brute(s, 0.0, &p, &err), SD_EBOX);
    sd_state_free(s);
    s = sd_test_random_state(16, 0.8, SD_POTENTIAL_HARMONIC, 0, 1);
    assert_null(sd_cells_alloc(s, -0.1, &err));
    assert_int_equal(err.code, SD_EINVAL);
    sd_state_free(s);
}

static void test_cells_memory_and_pairs_linear_in_n(void **state)
{
    /* Cells and pairs per disk stay bounded as N grows 16-fold. */
    size_t N;
    double per[3];
    int k = 0;
    (void)state;
    for (N = 1024; N <= 16384; N *= 4) {
        struct sd_state *s =
            sd_test_random_state(N, 0.9, SD_POTENTIAL_HARMONIC, 1, 3 + N);
        struct sd_error err;
        struct sd_cells *c = sd_cells_alloc(s, 0.4, &err);
        assert_int_equal(sd_cells_rebuild(c, s, &err), SD_OK);
        assert_true(c->nx * c->ny <= s->N);
        per[k++] = (double)c->pairs.n / (double)N;
        sd_cells_free(c);
        sd_state_free(s);
    }
    sd_assert_close(per[2], per[0], 0.05, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cells_pairs_equal_brute_at_le_offsets),
        cmocka_unit_test(test_cells_pairs_equal_brute_just_after_offset_wrap),
        cmocka_unit_test(test_cells_pairs_equal_brute_across_corners),
        cmocka_unit_test(test_cells_pairs_equal_brute_in_smallest_boxes),
        cmocka_unit_test(test_cells_verlet_list_covers_contacts_until_stale),
        cmocka_unit_test(test_cells_stale_after_moving_half_the_skin),
        cmocka_unit_test(test_cells_affine_flow_keeps_the_list),
        cmocka_unit_test(test_cells_narrow_box_is_an_error),
        cmocka_unit_test(test_cells_memory_and_pairs_linear_in_n),
    };
    return cmocka_run_group_tests_name("cells", tests, NULL, NULL);
}
