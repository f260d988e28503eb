/* Writes small valid .prt files (float32 and float16) as fuzz seeds:
 * make_prt_seed DIR. */
#include <stdio.h>

#include "../prtfile/synthetic.h"

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_prt_seed DIR\n");
        return 2;
    }
    char path[4096];
    prt_file f;
    prt_error err;
    synth_file(&f, 2, 2);
    for (int half = 0; half < 2; half++) {
        snprintf(path, sizeof path, "%s/seed_%s.prt", argv[1], half ? "f16" : "f32");
        prt_write_options o = {.half = half != 0};
        if (!prt_file_write(path, &f, &o, &err)) {
            fprintf(stderr, "%s\n", err.message);
            return 1;
        }
    }
    prt_file_free(&f);
    return 0;
}
