/* Every shared model bakes (S = 16, order 3, shadowed; the small ones also
 * interreflected) without error, to finite transfer in its valid range:
 * 0 <= T_00 <= 2 Y_00 (cosine-weighted vertices reach at most Y_00, uniform
 * ones 2 Y_00 in the worst Monte Carlo case). */
#include "bake/bake.h"
#include "scene/scene.h"
#include "test.h"

int main(void)
{
    const char *models[] = {
        "models/khronos/Box/glTF-Binary/Box.glb",
        "models/khronos/BoxTextured/glTF/BoxTextured.gltf",
        "models/khronos/Duck/glTF-Binary/Duck.glb",
        "models/khronos/Lantern/glTF-geometry-only/Lantern.gltf",
        "models/khronos/2CylinderEngine/glTF-Binary/2CylinderEngine.glb",
        "models/stanford-bunny/bunny.glb",
        "models/spot/spot.glb",
        "models/newell-teapot/teapot.glb",
        "models/cornellbox-suzanne/cornellbox_suzanne.glb",
        "models/suzanne/suzanne.gltf",
    };
    for (size_t m = 0; m < sizeof models / sizeof models[0]; m++) /* all resolved before the first check */
        prt_test_asset(models[m]);
    for (size_t m = 0; m < sizeof models / sizeof models[0]; m++) {
        const char *path = prt_test_asset(models[m]);
        prt_scene s;
        prt_error err;
        if (!prt_scene_load_gltf(path, &s, &err)) {
            CHECK(0, "load: %s", err.message);
            continue;
        }
        bool small = s.vertex_count < 12000;
        prt_bake_params p = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED) |
                                         (small ? PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED) : 0),
                             .bounces = 1, .order = 3, .samples = 16, .threads = 2};
        prt_transfer t[2];
        prt_bake_stats st;
        if (!prt_bake(&s, &p, t, &st, &err)) {
            CHECK(0, "%s: bake: %s", models[m], err.message);
            prt_scene_free(&s);
            continue;
        }
        int n = prt_bake_policy_count(&p);
        for (int k = 0; k < n; k++) {
            size_t nd = (size_t)t[k].vertex_count * t[k].channels * 9, bad = 0, range = 0;
            for (size_t i = 0; i < nd; i++)
                bad += !isfinite(t[k].diffuse[i]);
            for (uint32_t v = 0; v < t[k].vertex_count; v++) {
                float t00 = t[k].diffuse[(size_t)v * t[k].channels * 9];
                range += !(t00 >= 0 && t00 <= 2 * 0.2820948f + 1e-6f);
            }
            size_t ng = (size_t)t[k].glossy_count * t[k].channels * 81;
            for (size_t i = 0; i < ng; i++)
                bad += !isfinite(t[k].glossy[i]);
            CHECK(bad == 0, "%s: %zu non-finite entries", models[m], bad);
            CHECK(range == 0 || t[k].policy == PRT_POLICY_INTERREFLECTED, "%s: %zu T_00 out of range", models[m],
                  range);
            CHECK(isfinite(t[k].diffuse_stderr) && isfinite(t[k].glossy_stderr), "stderr finite");
            prt_transfer_free(&t[k]);
        }
        printf("%s: %u vertices (%u glossy, %u bake points), %.2f M rays, %.2f s\n", models[m], s.vertex_count,
               st.glossy_vertices, st.bake_points, st.rays / 1e6, st.seconds);
        prt_scene_free(&s);
    }
    return prt_test_end("test_bake_assets");
}
