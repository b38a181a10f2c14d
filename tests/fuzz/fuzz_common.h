/* Shared by the libFuzzer harnesses: the readers take a path, so each
 * input is written to one private temporary file first. */
#ifndef SOFTDISK_FUZZ_COMMON_H
#define SOFTDISK_FUZZ_COMMON_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static char fuzz_path[64];

/* Write the input to the harness's file; its path, or NULL. */
static const char *fuzz_file(const uint8_t *data, size_t size)
{
    FILE *fp;
    if (fuzz_path[0] == '\0') {
        int fd;
        snprintf(fuzz_path, sizeof fuzz_path, "/tmp/softdisk-fuzz-XXXXXX");
        fd = mkstemp(fuzz_path);
        if (fd < 0)
            abort();
        close(fd);
    }
    fp = fopen(fuzz_path, "wb");
    if (fp == NULL)
        abort();
    if (size > 0 && fwrite(data, 1, size, fp) != size)
        abort();
    fclose(fp);
    return fuzz_path;
}

#endif
