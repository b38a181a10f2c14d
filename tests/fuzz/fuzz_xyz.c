/* libFuzzer harness: extended XYZ state files (sd_io_read_xyz), and the
 * force evaluation of whatever reads back. */
#include "softdisk/cells.h"
#include "softdisk/force.h"
#include "softdisk/io.h"

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct sd_state *s = NULL;
    struct sd_error err;
    const char *path = fuzz_file(data, size);
    if (sd_io_read_xyz(path, 0, &s, &err) == SD_OK) {
        struct sd_pairs pairs;
        struct sd_forces *f = NULL;
        sd_cells_pairs_init(&pairs);
        /* Small states only: the point is the reader, not O(N) work. */
        if (s->N <= 4096 &&
            sd_cells_pairs_cell(s, 0.0, &pairs, &err) == SD_OK) {
            f = sd_force_alloc(s, &err);
            if (f != NULL)
                (void)sd_force_compute(s, &pairs, SD_FORCE_ALL, f, &err);
        }
        sd_force_free(f);
        sd_cells_pairs_free(&pairs);
        sd_state_free(s);
    }
    return 0;
}
