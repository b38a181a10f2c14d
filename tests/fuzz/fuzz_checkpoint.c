/* libFuzzer harness: checkpoint files (sd_checkpoint_read). The checksum
 * rejects almost every mutation, so the input's last 8 bytes are replaced
 * by the right checksum half of the time, to reach the field parser. */
#include "softdisk/checkpoint.h"

#include "fuzz_common.h"

#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct sd_state *s = NULL;
    struct sd_checkpoint_meta m;
    struct sd_error err;
    const char *path;
    uint8_t *buf = malloc(size ? size : 1);
    if (buf == NULL)
        abort();
    memcpy(buf, data, size);
    if (size >= 9 && (data[0] & 1)) {
        uint64_t h = size >= 12 && buf[8] == 1
                         ? sd_checkpoint_fnv1a_v1(buf, size - 8)
                         : sd_checkpoint_fnv1a(buf, size - 8);
        memcpy(buf + size - 8, &h, 8);
    }
    path = fuzz_file(buf, size);
    if (sd_checkpoint_read(path, &s, &m, &err) == SD_OK)
        sd_state_free(s);
    free(buf);
    return 0;
}
