/* libFuzzer harness: parameter files (sd_params_read_file, _validate). */
#include "softdisk/params.h"

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct sd_params p;
    struct sd_error err;
    const char *path = fuzz_file(data, size);
    if (sd_params_init(&p, &err) != SD_OK)
        abort();
    if (sd_params_read_file(&p, path, &err) == SD_OK)
        (void)sd_params_validate(&p, SD_PARAMS_RUN, path, &err);
    sd_params_free(&p);
    return 0;
}
