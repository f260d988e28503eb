/* The reference path tracer does not depend on the CPU: the default scene
 * (data/default.glb: a glossy knot, a Lambertian plate, a backdrop) and the
 * sphere-over-floor scene, interreflected with 2 bounces and a fixed seed,
 * render to the same image under every Embree kernel set this machine runs
 * (PRT_EMBREE_ISA = sse2 .. avx512) as under the widest.
 *
 * The sample sequence is the seed's alone; only the kernels' float rounding
 * of hit distances and barycentrics differs (a few ulp, 1e-7 relative),
 * carried along paths of at most 3 segments into normals, directions and
 * weights. Limit: relative RMSE 1e-5, 100 x that rounding. A flipped sample
 * (a ray grazing an edge hitting under one kernel and missing under another)
 * changes its pixel by up to value / spp, about 1e-3 of this image's RMSE, so
 * the limit also says that none flips here. */
#include <stdlib.h>

#include "core/cpu.h"
#include "image/compare.h"
#include "image/envmap.h"
#include "ref_scenes.h"
#include "scene/scene.h"
#include "test.h"

#define LIMIT 1e-5

static bool render(const prt_scene *scene, const prt_image *env, const prt_camera *cam, int isa, prt_image *img)
{
    setenv("PRT_EMBREE_ISA", prt_embree_isa_names[isa], 1);
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params p = {.policy = PRT_POLICY_INTERREFLECTED, .bounces = 2};
    bool ok = prt_reference_create(&ref, scene, env, &p, &err);
    CHECK(ok, "create under %s: %s", prt_embree_isa_names[isa], err.message);
    if (ok) {
        prt_reference_render_params rp = {.spp = 8, .threads = 2, .seed = 17};
        ok = prt_reference_render(ref, cam, &rp, img, &err);
        CHECK(ok, "render under %s: %s", prt_embree_isa_names[isa], err.message);
    }
    prt_reference_destroy(&ref);
    unsetenv("PRT_EMBREE_ISA");
    return ok;
}

static void all_isas(const char *what, const prt_scene *scene, const prt_image *env, prt_camera *cam)
{
    prt_error err;
    int widest = prt_embree_isa(&err);
    CHECK(widest >= 0, "%s", err.message);
    if (cam->tan_half_fov == 0)
        prt_camera_update(cam);
    prt_image ref = {0};
    if (widest < 0 || !render(scene, env, cam, widest, &ref))
        return;
    for (int isa = 0; isa < widest; isa++) {
        if (!prt_cpu_has_embree_isa(isa))
            continue;
        prt_image img = {0};
        if (render(scene, env, cam, isa, &img)) {
            prt_compare_result r;
            bool ok = prt_image_compare(&img, &ref, prt_embree_isa_names[isa], "widest", &r, &err);
            CHECK(ok, "compare: %s", err.message);
            if (ok) {
                printf("%s: %s vs %s: relative RMSE %.3g (limit %.0e), max error %.3g of peak %.3g over %ld "
                       "pixels\n", what, prt_embree_isa_names[isa], prt_embree_isa_names[widest], r.rel_rmse,
                       LIMIT, r.max_error, r.peak, r.compared);
                CHECK(r.rel_rmse <= LIMIT, "%s under %s: relative RMSE %.3g", what, prt_embree_isa_names[isa],
                      r.rel_rmse);
            }
        }
        prt_image_free(&img);
    }
    prt_image_free(&ref);
}

int main(void)
{
    unsetenv("PRT_EMBREE_ISA");
    char path[4096];
    const char *root = getenv("PRT_SOURCE_ROOT");
    snprintf(path, sizeof path, "%s/data/default.glb", root ? root : ".");
    prt_error err;
    prt_scene scene;
    if (!prt_scene_load_gltf(path, &scene, &err)) {
        CHECK(0, "%s", err.message);
        return prt_test_end("test_ref_isa");
    }
    snprintf(path, sizeof path, "%s/data/sky.exr", root ? root : ".");
    prt_image env;
    if (!prt_envmap_load(path, &env, &err)) {
        CHECK(0, "%s", err.message);
        prt_scene_free(&scene);
        return prt_test_end("test_ref_isa");
    }
    prt_camera cam = {.width = 48, .height = 48};
    prt_camera_frame_bounds(&cam, scene.bounds_min, scene.bounds_max);
    all_isas("default scene", &scene, &env, &cam);
    prt_scene_free(&scene);

    prt_scene s2 = {0};
    ref_scene_sphere_over_floor(&s2);
    prt_camera cam2 = {.width = 32, .height = 24, .pos = {0.5, 2.5, 4}, .target = {0, 0.5, 0}};
    all_isas("sphere over floor", &s2, &env, &cam2);
    ref_scene_free(&s2);
    prt_image_free(&env);
    return prt_test_end("test_ref_isa");
}
