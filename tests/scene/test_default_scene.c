/* The default scene: modest size, outward normals that agree with the
 * winding, the documented materials, objects resting above the ground; the
 * glTF writer round-trips it exactly (.glb and .gltf), and the committed
 * data/default.glb is what the generator makes today (regenerate with
 * `prt scene -o data/default.glb` when this fails after a deliberate change). */
#include <math.h>

#include "scene/scene.h"
#include "test.h"

/* Same triangles with the same corner positions and normals, bit for bit
 * (the writer regroups vertices per material, so compare per corner). */
static void same_scene(const prt_scene *a, const prt_scene *b, const char *what)
{
    CHECK(a->triangle_count == b->triangle_count && a->material_count == b->material_count, "%s: counts", what);
    if (a->triangle_count != b->triangle_count)
        return;
    int diff = 0;
    for (uint32_t t = 0; t < 3 * a->triangle_count; t++) {
        uint32_t va = a->indices[t], vb = b->indices[t];
        diff += memcmp(a->positions + 3 * va, b->positions + 3 * vb, 12) != 0 ||
                memcmp(a->normals + 3 * va, b->normals + 3 * vb, 12) != 0 ||
                a->vertex_material[va] != b->vertex_material[vb];
    }
    CHECK(diff == 0, "%s: %d triangle corners differ", what, diff);
    for (uint32_t m = 0; m < a->material_count && m < b->material_count; m++)
        CHECK(!memcmp(&a->materials[m], &b->materials[m], sizeof a->materials[m]), "%s: material %u", what, m);
}

int main(void)
{
    prt_scene s;
    prt_error err;
    CHECK(prt_scene_build_default(&s, &err), "build: %s", err.message);
    /* Modest: the README's bake of it must take well under a minute on 2 cores. */
    CHECK(s.triangle_count >= 5000 && s.triangle_count <= 20000, "triangles %u", s.triangle_count);
    CHECK(s.material_count == 3 && s.texture_count == 0 && !s.uvs && !s.colors, "materials, no textures");

    int glossy = 0;
    for (uint32_t m = 0; m < s.material_count; m++) {
        const prt_material *mt = &s.materials[m];
        if (prt_material_is_glossy(mt)) {
            glossy++;
            CHECK(mt->metallic == 0 && fabsf(mt->roughness - 0.3f) < 1e-6f && mt->specular == 1,
                  "the glossy one is a dielectric, roughness 0.3");
        } else
            CHECK(mt->specular == 0 && mt->rho_d[0] > 0, "the others are Lambertian");
    }
    CHECK(glossy == 1, "one glossy material");

    /* Normals: unit, and agreeing with the face winding (counter-clockwise
     * fronts) everywhere; the knot's exact normals are within ~10 degrees of
     * its faces at 20 sides. */
    int disagree = 0;
    for (uint32_t t = 0; t < s.triangle_count; t++) {
        const uint32_t *ix = s.indices + 3 * t;
        const float *p0 = s.positions + 3 * ix[0], *p1 = s.positions + 3 * ix[1], *p2 = s.positions + 3 * ix[2];
        double e1[3], e2[3], n[3];
        for (int k = 0; k < 3; k++)
            e1[k] = p1[k] - p0[k], e2[k] = p2[k] - p0[k];
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int c = 0; c < 3; c++) {
            const float *vn = s.normals + 3 * ix[c];
            disagree += !(l > 0) || (n[0] * vn[0] + n[1] * vn[1] + n[2] * vn[2]) / l < 0.95;
        }
    }
    CHECK(disagree == 0, "%d corners whose normal disagrees with the winding", disagree);
    /* Nothing but the ground touches y = 0: the knot and plate rest above it. */
    float min_y = INFINITY;
    for (uint32_t v = 0; v < s.vertex_count; v++)
        if (s.vertex_material[v] != 0)
            min_y = fminf(min_y, s.positions[3 * v + 1]);
    CHECK(min_y > 0.005f, "objects above the ground (min y %g)", min_y);

    /* Writer round trips. */
    const char *glb = prt_test_tmp("default_rt.glb"), *gltf = prt_test_tmp("default_rt.gltf");
    prt_scene r;
    CHECK(prt_scene_write_gltf(glb, &s, &err), "write glb: %s", err.message);
    CHECK(prt_scene_load_gltf(glb, &r, &err), "load glb: %s", err.message);
    same_scene(&s, &r, "glb round trip");
    prt_scene_free(&r);
    CHECK(prt_scene_write_gltf(gltf, &s, &err), "write gltf: %s", err.message);
    CHECK(prt_scene_load_gltf(gltf, &r, &err), "load gltf: %s", err.message);
    same_scene(&s, &r, "gltf round trip");
    prt_scene_free(&r);
    CHECK(!prt_scene_write_gltf(prt_test_tmp("default.obj"), &s, &err) && strstr(err.message, ".glb"),
          "other extensions refused: %s", err.message);

    /* The committed file is current. */
    const char *root = getenv("PRT_SOURCE_ROOT");
    char path[4096];
    snprintf(path, sizeof path, "%s/data/default.glb", root ? root : ".");
    CHECK(prt_scene_load_gltf(path, &r, &err), "load data/default.glb: %s", err.message);
    same_scene(&s, &r, "data/default.glb (regenerate: prt scene -o data/default.glb)");
    prt_scene_free(&r);
    prt_scene_free(&s);
    return prt_test_end("test_default_scene");
}
