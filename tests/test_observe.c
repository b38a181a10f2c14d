/* Contacts and rattlers (physics.md §5). */
#include "testlib.h"

#include "softdisk/observe.h"

/* A 4-clique of large disks (each with 3 contacts), and a dangling
 * branch: disk 4 touches 0, 5 and 6; disk 5 touches only 4; disk 6 touches
 * 4 and 2. Distances, by hand (d = 2.8 large-large, 2.4 large-small, 2 small):
 *   clique: sides 1.9, diagonals 2.687 < 2.8;
 *   4-0: 2.3 < 2.4; 4-5: 1.9 < 2; 4-6: 1.9 < 2; 6-2: 2.3 < 2.4;
 *   4-2, 6-0, 5-0: sqrt(2.3^2 + 1.9^2) = 2.98 > 2.4; 5-6: 3.8 > 2.
 * First pass removes 5 (1 contact) and 6 (2); then 4 is left with 1 and
 * goes in the second pass: 3 rattlers, and the clique has z = 3. */
static struct sd_state *clique_with_branch(void)
{
    static const double xy[7][3] = {{10.0, 10.0, 1.4}, {11.9, 10.0, 1.4},
                                    {10.0, 11.9, 1.4}, {11.9, 11.9, 1.4},
                                    {7.7, 10.0, 1.0},  {7.7, 8.1, 1.0},
                                    {7.7, 11.9, 1.0}};
    struct sd_state *s = sd_state_alloc(7);
    size_t i;
    assert_int_equal(sd_box_init(&s->box, 30.0, 0, NULL), SD_OK);
    for (i = 0; i < 7; i++) {
        s->x[i] = xy[i][0];
        s->y[i] = xy[i][1];
        s->a[i] = xy[i][2];
    }
    return s;
}

static void test_observe_rattlers_removed_iteratively(void **state)
{
    struct sd_state *s = clique_with_branch();
    struct sd_error err;
    struct sd_pairs p;
    struct sd_contacts c;
    unsigned char rat[7];
    (void)state;
    sd_cells_pairs_init(&p);
    assert_int_equal(sd_cells_pairs_brute(s, 0.5, &p, &err), SD_OK);
    assert_int_equal(sd_observe_contacts(s, &p, rat, &c, &err), SD_OK);
    assert_int_equal(c.contacts, 10);
    sd_assert_close(c.z, 20.0 / 7.0, 1e-15, 0);
    assert_int_equal(c.rattlers, 3);
    sd_assert_close(c.z_no_rattlers, 3.0, 1e-15, 0);
    assert_memory_equal(rat, "\0\0\0\0\1\1\1", 7);
    sd_cells_pairs_free(&p);
    sd_state_free(s);
}

static void test_observe_all_rattlers_gives_zero(void **state)
{
    struct sd_state *s = clique_with_branch();
    struct sd_error err;
    struct sd_pairs p;
    struct sd_contacts c;
    (void)state;
    /* Pull disk 3 away: the rest of the clique has 2 contacts each, and
     * everything unravels. */
    s->x[3] = 20.0;
    sd_cells_pairs_init(&p);
    assert_int_equal(sd_cells_pairs_brute(s, 0.0, &p, &err), SD_OK);
    assert_int_equal(sd_observe_contacts(s, &p, NULL, &c, &err), SD_OK);
    assert_int_equal(c.rattlers, 7);
    sd_assert_bits_equal(c.z_no_rattlers, 0.0);
    sd_cells_pairs_free(&p);
    sd_state_free(s);
}

static void test_observe_pressure_and_stress_from_tensor(void **state)
{
    struct sd_forces f;
    (void)state;
    memset(&f, 0, sizeof f);
    f.pxx = 0.25;
    f.pyy = 0.5;
    f.pxy = -0.125;
    sd_assert_bits_equal(sd_observe_pressure(&f), 0.375);
    sd_assert_bits_equal(sd_observe_shear_stress(&f), 0.125);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_observe_rattlers_removed_iteratively),
        cmocka_unit_test(test_observe_all_rattlers_gives_zero),
        cmocka_unit_test(test_observe_pressure_and_stress_from_tensor),
    };
    return cmocka_run_group_tests_name("observe", tests, NULL, NULL);
}
