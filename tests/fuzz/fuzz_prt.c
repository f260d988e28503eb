/* libFuzzer target for the .prt reader. Random mutations would nearly all
 * stop at the checksum, so the target recomputes it first (FNV-1a 64 of
 * bytes 32.. into bytes 24..31) and the fuzzer explores the validation
 * behind it; the checksum check itself is covered by
 * tests/prtfile/test_prtfile_corrupt.c. */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "prtfile/prtfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    prt_file f;
    prt_error err;
    uint8_t *copy = malloc(size + 1);
    if (!copy)
        return 0;
    memcpy(copy, data, size);
    if (size >= 32) {
        uint64_t h = 0xcbf29ce484222325ull;
        for (size_t i = 32; i < size; i++)
            h = (h ^ copy[i]) * 0x100000001b3ull;
        memcpy(copy + 24, &h, 8);
    }
    data = copy;
    if (prt_file_read_memory(data, size, "input.prt", &f, &err))
        prt_file_free(&f);
    free(copy);
    return 0;
}
