/* Measured quantities (physics.md §5). */
#include "softdisk/observe.h"

#include <stdlib.h>

double sd_observe_pressure(const struct sd_forces *f)
{
    return 0.5 * (f->pxx + f->pyy);
}

double sd_observe_shear_stress(const struct sd_forces *f)
{
    return -f->pxy;
}

/* The same contact test as the force loop: r^2 < d_ij^2. */
static int in_contact(const struct sd_state *s, size_t i, size_t j)
{
    double dx = s->x[i] - s->x[j];
    double dy = s->y[i] - s->y[j];
    double d = s->a[i] + s->a[j];
    sd_box_min_image(&s->box, &dx, &dy);
    return dx * dx + dy * dy < d * d;
}

enum sd_status sd_observe_contacts(const struct sd_state *s,
                                   const struct sd_pairs *pairs,
                                   unsigned char *rattler,
                                   struct sd_contacts *out,
                                   struct sd_error *err)
{
    const size_t N = s->N, n = N ? N : 1;
    size_t *deg = calloc(n, sizeof *deg);
    size_t *start = calloc(n + 1, sizeof *start);
    size_t *adj = NULL, *fill = NULL, *queue = NULL;
    unsigned char *gone = calloc(n, 1);
    size_t k, i, c = 0, head = 0, tail = 0, removed = 0, left_contacts;
    enum sd_status st = SD_OK;
    if (deg == NULL || start == NULL || gone == NULL)
        goto nomem;
    /* Contact graph in compressed rows. */
    for (k = 0; k < pairs->n; k++)
        if (in_contact(s, pairs->i[k], pairs->j[k])) {
            deg[pairs->i[k]]++;
            deg[pairs->j[k]]++;
            c++;
        }
    for (i = 0; i < N; i++)
        start[i + 1] = start[i] + deg[i];
    adj = malloc((c > 0 ? 2 * c : 1) * sizeof *adj);
    fill = malloc(n * sizeof *fill);
    queue = malloc(n * sizeof *queue);
    if (adj == NULL || fill == NULL || queue == NULL)
        goto nomem;
    for (i = 0; i < N; i++)
        fill[i] = start[i];
    for (k = 0; k < pairs->n; k++) {
        size_t a = pairs->i[k], b = pairs->j[k];
        if (in_contact(s, a, b)) {
            adj[fill[a]++] = b;
            adj[fill[b]++] = a;
        }
    }
    /* Remove disks with fewer than 3 contacts until none is left. */
    left_contacts = c;
    for (i = 0; i < N; i++)
        if (deg[i] < 3) {
            gone[i] = 1;
            queue[tail++] = i;
        }
    while (head < tail) {
        size_t a = queue[head++];
        removed++;
        for (k = start[a]; k < start[a + 1]; k++) {
            size_t b = adj[k];
            if (gone[b] == 2)
                continue;
            /* Each contact is dropped once, when its first end goes. */
            left_contacts--;
            deg[b]--;
            if (!gone[b] && deg[b] < 3) {
                gone[b] = 1;
                queue[tail++] = b;
            }
        }
        gone[a] = 2;
    }
    out->contacts = c;
    out->z = N ? 2.0 * (double)c / (double)N : 0.0;
    out->rattlers = removed;
    out->z_no_rattlers =
        (N > removed) ? 2.0 * (double)left_contacts / (double)(N - removed)
                      : 0.0;
    if (rattler != NULL)
        for (i = 0; i < N; i++)
            rattler[i] = gone[i] ? 1 : 0;
    goto out;
nomem:
    st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                      "no memory for the contact graph of %zu disks", N);
out:
    free(deg);
    free(start);
    free(adj);
    free(fill);
    free(queue);
    free(gone);
    return st;
}
