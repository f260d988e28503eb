/* libFuzzer target: the environment-map reading path (prt_envmap_load through
 * OpenImageIO, then validation and SH-ready checks). The input bytes are
 * written to a scratch file with an extension chosen by the first byte, so
 * the .hdr, .exr and .pfm readers are all reached. Any crash, leak or hang is
 * a bug (in our adapter, or one we must guard against). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "image/envmap.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const ext[] = {".hdr", ".exr", ".pfm"};
    if (size < 1)
        return 0;
    char path[256];
    snprintf(path, sizeof path, "/tmp/prt-fuzz-image-%ld%s", (long)getpid(), ext[data[0] % 3]);
    FILE *f = fopen(path, "wb");
    if (!f)
        return 0;
    fwrite(data + 1, 1, size - 1, f);
    fclose(f);
    prt_set_quiet(true);
    prt_image img;
    prt_error err;
    if (prt_envmap_load(path, &img, &err))
        prt_image_free(&img);
    remove(path);
    return 0;
}
