/* Every shared model loads with the counts of the assets README (vertices
 * and triangles per instance), finite unit normals, indices and materials in
 * range, and bounds that hold every position. Plus what each model is for:
 * the Duck's node transform (scale 0.01), BoxTextured's external buffer and
 * texture, suzanne's data-URI buffer and default material. */
#include <math.h>

#include "scene/scene.h"
#include "test.h"

typedef struct model {
    const char *path;
    uint32_t vertices, triangles;
} model;

/* From ../shared/assets/README.md. 2CylinderEngine's README row counts each
 * mesh once (55843 / 75730); its nodes instance meshes several times, and the
 * scene in world space has 84657 / 121496 (summed over node instances by an
 * independent script reading the JSON). */
static const model models[] = {
    {"models/khronos/Box/glTF-Binary/Box.glb", 24, 12},
    {"models/khronos/BoxTextured/glTF/BoxTextured.gltf", 24, 12},
    {"models/khronos/Duck/glTF-Binary/Duck.glb", 2399, 4212},
    {"models/khronos/Duck/glTF/Duck.gltf", 2399, 4212},
    {"models/khronos/Lantern/glTF-geometry-only/Lantern.gltf", 4145, 5394},
    {"models/khronos/2CylinderEngine/glTF-Binary/2CylinderEngine.glb", 84657, 121496},
    {"models/stanford-bunny/bunny.glb", 35947, 69451},
    {"models/spot/spot.glb", 3225, 5856},
    {"models/newell-teapot/teapot.glb", 3644, 6320},
    {"models/cornellbox-suzanne/cornellbox_suzanne.glb", 2928, 980},
    {"models/suzanne/suzanne.gltf", 10206, 15744},
};

static void check_scene(const char *name, const prt_scene *s)
{
    int bad_normal = 0, bad_pos = 0, outside = 0;
    for (uint32_t v = 0; v < s->vertex_count; v++) {
        const float *n = s->normals + 3 * v, *p = s->positions + 3 * v;
        double l = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        /* Unit to float rounding (a few ulp). */
        bad_normal += !(fabs(l - 1) < 1e-6);
        for (int k = 0; k < 3; k++) {
            bad_pos += !isfinite(p[k]);
            outside += p[k] < s->bounds_min[k] || p[k] > s->bounds_max[k];
        }
    }
    CHECK(bad_normal == 0, "%s: %d normals not unit or not finite", name, bad_normal);
    CHECK(bad_pos == 0 && outside == 0, "%s: %d non-finite positions, %d outside bounds", name, bad_pos, outside);
    for (int k = 0; k < 3; k++)
        CHECK(isfinite(s->bounds_min[k]) && s->bounds_min[k] <= s->bounds_max[k], "%s: bounds", name);
    int bad_index = 0, bad_mat = 0;
    for (uint64_t i = 0; i < 3 * (uint64_t)s->triangle_count; i++)
        bad_index += s->indices[i] >= s->vertex_count;
    for (uint32_t v = 0; v < s->vertex_count; v++)
        bad_mat += s->vertex_material[v] >= s->material_count;
    CHECK(bad_index == 0 && bad_mat == 0, "%s: %d indices, %d materials out of range", name, bad_index, bad_mat);
    /* Vertices are never shared between primitives: a triangle's three
     * vertices have one material. */
    int mixed = 0;
    for (uint32_t t = 0; t < s->triangle_count; t++) {
        const uint32_t *ix = s->indices + 3 * t;
        mixed += s->vertex_material[ix[0]] != s->vertex_material[ix[1]] ||
                 s->vertex_material[ix[0]] != s->vertex_material[ix[2]];
    }
    CHECK(mixed == 0, "%s: %d triangles mix materials", name, mixed);
    bool textured = false;
    for (uint32_t m = 0; m < s->material_count; m++) {
        const prt_material *mt = &s->materials[m];
        textured |= mt->texture >= 0;
        CHECK(mt->texture < (int32_t)s->texture_count, "%s: texture index", name);
        CHECK(mt->phong_s >= 0 && isfinite(mt->phong_s), "%s: phong s", name);
    }
    CHECK((s->uvs != NULL) == textured, "%s: uvs exactly when a material is textured", name);
}

int main(void)
{
    prt_set_quiet(true);
    /* Every asset resolved before the first check (a missing one skips or fails, test.h). */
    for (size_t k = 0; k < sizeof models / sizeof *models; k++)
        prt_test_asset(models[k].path);
    prt_test_asset("models/khronos/Duck/glTF/Duck.gltf");
    prt_test_asset("models/khronos/BoxTextured/glTF/BoxTextured.gltf");
    prt_test_asset("models/suzanne/suzanne.gltf");
    for (size_t k = 0; k < sizeof models / sizeof *models; k++) {
        const char *path = prt_test_asset(models[k].path);
        prt_scene s;
        prt_error err;
        bool ok = prt_scene_load_gltf(path, &s, &err);
        CHECK(ok, "%s: %s", models[k].path, err.message);
        if (!ok)
            continue;
        CHECK(s.vertex_count == models[k].vertices && s.triangle_count == models[k].triangles,
              "%s: %u / %u, README says %u / %u", models[k].path, s.vertex_count, s.triangle_count,
              models[k].vertices, models[k].triangles);
        check_scene(models[k].path, &s);
        prt_scene_free(&s);
    }

    prt_scene s;
    prt_error err;
    /* Duck: the root node scales by 0.01; the accessor's min/max (from the
     * JSON) are [-69.2985, 9.92937, -61.3282] and [96.1799, 163.97, 53.9252]. */
    if (prt_scene_load_gltf(prt_test_asset("models/khronos/Duck/glTF/Duck.gltf"), &s, &err)) {
        const double lo[3] = {-69.29850006103516, 9.929369926452637, -61.32819747924805};
        const double hi[3] = {96.17990112304688, 163.97000122070312, 53.92519760131836};
        for (int k = 0; k < 3; k++) {
            /* float positions after a float-valued 0.01 scale: a few ulp of 1 */
            CHECK_NEAR(s.bounds_min[k], lo[k] * 0.009999999776482582, 1e-6, "Duck min (node scale 0.01)");
            CHECK_NEAR(s.bounds_max[k], hi[k] * 0.009999999776482582, 1e-6, "Duck max (node scale 0.01)");
        }
        CHECK(s.texture_count == 1 && s.materials[0].texture == 0 && s.uvs, "Duck texture");
        prt_scene_free(&s);
    }
    /* BoxTextured: external .bin and .png; the texture is decoded RGBA8 with a
     * linear average inside (0, 1). */
    if (prt_scene_load_gltf(prt_test_asset("models/khronos/BoxTextured/glTF/BoxTextured.gltf"), &s, &err)) {
        CHECK(s.texture_count == 1 && s.textures[0].width > 0 && s.textures[0].height > 0, "texture decoded");
        const prt_texture *t = &s.textures[0];
        for (int c = 0; c < 3; c++)
            CHECK(t->average[c] > 0 && t->average[c] < 1, "texture average %g", t->average[c]);
        /* The average is linear: recompute it from the sRGB bytes. */
        double sum = 0;
        for (int p = 0; p < t->width * t->height; p++) {
            double e = t->rgba[4 * p] / 255.0;
            sum += e <= 0.04045 ? e / 12.92 : pow((e + 0.055) / 1.055, 2.4);
        }
        CHECK_NEAR(t->average[0], sum / (t->width * t->height), 1e-5, "linear average of red");
        CHECK(s.materials[0].base_color[0] == 1 && s.materials[0].metallic == 0, "BoxTextured factors");
        prt_scene_free(&s);
    } else
        CHECK(false, "BoxTextured: %s", err.message);
    /* suzanne: base64 data-URI buffer, no material: glTF's default (white,
     * metallic 1, roughness 1), so by CONVENTIONS k_s = 1, rho_d = 0, s = 0. */
    if (prt_scene_load_gltf(prt_test_asset("models/suzanne/suzanne.gltf"), &s, &err)) {
        CHECK(s.material_count == 1, "one (default) material");
        const prt_material *m = &s.materials[0];
        CHECK(!strcmp(m->name, "default") && m->metallic == 1 && m->roughness == 1 && m->specular == 1,
              "default material factors");
        CHECK(m->k_s[0] == 1 && m->rho_d[0] == 0 && m->phong_s == 0, "default material derived: k_s %g rho_d %g s %g",
              m->k_s[0], m->rho_d[0], m->phong_s);
        prt_scene_free(&s);
    } else
        CHECK(false, "suzanne: %s", err.message);
    return prt_test_end("test_scene_assets");
}
