/* Writes the generated fuzz seeds: small valid .prt files (float32 and
 * float16, one with compressed sections, one with a joint one) and the same synthetic scene as .glb and .gltf (with an embedded
 * PNG texture, uvs and vertex colours):  make_fuzz_seeds PRT_DIR GLTF_DIR */
#include <stdio.h>

#include "../prtfile/synthetic.h"
#include "compress/compress.h"

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: make_fuzz_seeds PRT_DIR GLTF_DIR\n");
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
    /* Version 2 with compressed sections: glossy (and, on the last
     * transfer, diffuse) clustered PCA, K 2, P 1. */
    prt_compress_params cp = {.clusters = 2, .pca = 1, .threads = 1};
    for (uint32_t k = 0; k < f.transfer_count; k++) {
        cp.diffuse = k + 1 == f.transfer_count;
        if (!prt_compress_transfer(&f.transfers[k], &cp, NULL, &err)) {
            fprintf(stderr, "%s\n", err.message);
            return 1;
        }
    }
    snprintf(path, sizeof path, "%s/seed_compressed.prt", argv[1]);
    if (!prt_file_write(path, &f, NULL, &err)) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
    }
    /* The joint form ('JCPC', K 2, P 1) on the first transfer. */
    prt_compress_params jp = {.clusters = 2, .pca = 1, .threads = 1, .joint = true, .joint_weight = 2};
    if (!prt_compress_expand(&f.transfers[0], &err) || !prt_compress_transfer(&f.transfers[0], &jp, NULL, &err)) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
    }
    snprintf(path, sizeof path, "%s/seed_joint.prt", argv[1]);
    if (!prt_file_write(path, &f, NULL, &err)) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
    }
    const char *ext[] = {"glb", "gltf"};
    for (int k = 0; k < 2; k++) {
        snprintf(path, sizeof path, "%s/grid.%s", argv[2], ext[k]);
        if (!prt_scene_write_gltf(path, &f.scene, &err)) {
            fprintf(stderr, "%s\n", err.message);
            return 1;
        }
    }
    prt_file_free(&f);
    return 0;
}
