/* libFuzzer target for the .prt reader. Most random inputs stop at the
 * checksum; -use_value_profile=1 or a dictionary helps, but the crafted-file
 * cases in tests/prtfile/test_prtfile_corrupt.c cover what lies behind it.
 * With PRT_FUZZ_RESEAL set at build time the target recomputes the checksum
 * first, so the fuzzer explores the validation after it. */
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
#ifdef PRT_FUZZ_RESEAL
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
#endif
    if (prt_file_read_memory(data, size, "input.prt", &f, &err))
        prt_file_free(&f);
#ifdef PRT_FUZZ_RESEAL
    free(copy);
#endif
    return 0;
}
