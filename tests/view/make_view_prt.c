/* Test helper (not a test): bakes the default scene (data/default.glb:
 * ground, glossy knot, plate) with all three policies at order 3 and few
 * samples into OUT.prt, for the prt view tests. Low sample counts make the
 * transfer noisy, which does not matter here: the tests compare prt view
 * with prt render of the same file.
 * usage: make_view_prt SCENE.glb OUT.prt [SAMPLES] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake.h"
#include "prtfile/prtfile.h"
#include "scene/scene.h"

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: make_view_prt SCENE.glb OUT.prt [SAMPLES]\n");
        return 2;
    }
    prt_error err;
    prt_file f;
    memset(&f, 0, sizeof f);
    if (!prt_scene_load_gltf(argv[1], &f.scene, &err)) {
        fprintf(stderr, "make_view_prt: %s\n", err.message);
        return 1;
    }
    prt_bake_params bp = {.policies = PRT_BAKE_ALL_POLICIES, .order = 3, .bounces = 1,
                          .samples = argc > 3 ? atoi(argv[3]) : 32, .threads = 2};
    prt_transfer t[3];
    if (!prt_bake(&f.scene, &bp, t, NULL, &err)) {
        fprintf(stderr, "make_view_prt: %s\n", err.message);
        prt_scene_free(&f.scene);
        return 1;
    }
    f.transfers = t;
    f.transfer_count = 3;
    snprintf(f.source, sizeof f.source, "%s", argv[1]);
    prt_write_options wo = {0};
    bool ok = prt_file_write(argv[2], &f, &wo, &err);
    if (!ok)
        fprintf(stderr, "make_view_prt: %s\n", err.message);
    for (int i = 0; i < 3; i++)
        prt_transfer_free(&t[i]);
    prt_scene_free(&f.scene);
    return ok ? 0 : 1;
}
