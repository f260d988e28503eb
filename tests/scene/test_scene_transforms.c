/* Node transforms and primitive handling on a hand-made glTF with known
 * answers: TRS (non-uniform scale, so normals need the inverse transpose),
 * matrices, a parent chain, a mirroring matrix (winding flipped), triangle
 * strips and fans, a non-indexed primitive, generated normals, zero and NaN
 * normals repaired, normalised COLOR_0, materials and the default material,
 * and the default scene chosen by "scene" (nodes outside it are ignored). */
#include <math.h>

#include "gltf_builder.h"
#include "scene/scene.h"
#include "test.h"

static gltf_builder g;

/* The world vertex nearest to p: returns its index or -1. */
static int find_vertex(const prt_scene *s, const double p[3])
{
    int best = -1;
    double bd = 1e-5;
    for (uint32_t v = 0; v < s->vertex_count; v++) {
        double d = 0;
        for (int k = 0; k < 3; k++)
            d += fabs(s->positions[3 * v + k] - p[k]);
        if (d < bd)
            bd = d, best = (int)v;
    }
    return best;
}

static void check_normal(const prt_scene *s, int v, double x, double y, double z, const char *what)
{
    CHECK(v >= 0, "%s: vertex found", what);
    if (v < 0)
        return;
    double l = sqrt(x * x + y * y + z * z);
    CHECK_NEAR(s->normals[3 * v], x / l, 1e-6, what);
    CHECK_NEAR(s->normals[3 * v + 1], y / l, 1e-6, what);
    CHECK_NEAR(s->normals[3 * v + 2], z / l, 1e-6, what);
}

int main(void)
{
    const float quad[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const float s2 = (float)M_SQRT1_2;
    const float tilted[] = {s2, 0, s2, s2, 0, s2, s2, 0, s2, s2, 0, s2};
    const float up[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const uint16_t tris[] = {0, 1, 2, 0, 2, 3};
    const uint8_t strip[] = {0, 1, 3, 2}, fan[] = {0, 1, 2, 3};
    /* Non-indexed: two triangles; vertex 1 has a zero normal, vertex 4 NaN. */
    const float soup[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0};
    const float soup_n[] = {0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0, 1, NAN, NAN, NAN, 0, 0, 1};
    const uint8_t rgba[] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 128, 255, 255, 255, 0, 51, 102, 153, 204, 0, 0, 0, 255};

    int a_quad = gb_accessor(&g, quad, sizeof quad, GLTF_FLOAT, "VEC3", 4,
                             "\"min\": [0, 0, 0], \"max\": [1, 1, 0]");
    int a_tilt = gb_accessor(&g, tilted, sizeof tilted, GLTF_FLOAT, "VEC3", 4, NULL);
    int a_up = gb_accessor(&g, up, sizeof up, GLTF_FLOAT, "VEC3", 4, NULL);
    int a_tris = gb_accessor(&g, tris, sizeof tris, GLTF_USHORT, "SCALAR", 6, NULL);
    int a_strip = gb_accessor(&g, strip, sizeof strip, GLTF_UBYTE, "SCALAR", 4, NULL);
    int a_fan = gb_accessor(&g, fan, sizeof fan, GLTF_UBYTE, "SCALAR", 4, NULL);
    int a_soup = gb_accessor(&g, soup, sizeof soup, GLTF_FLOAT, "VEC3", 6, NULL);
    int a_soup_n = gb_accessor(&g, soup_n, sizeof soup_n, GLTF_FLOAT, "VEC3", 6, NULL);
    int a_rgba = gb_accessor(&g, rgba, sizeof rgba, GLTF_UBYTE, "VEC4", 6, "\"normalized\": true");
    char rest[8192];
    double h = sin(M_PI / 4), c = cos(M_PI / 4); /* 90 degrees about +Y */
    snprintf(rest, sizeof rest,
             "\"meshes\": ["
             "{\"primitives\": [{\"attributes\": {\"POSITION\": %d, \"NORMAL\": %d}, \"indices\": %d, \"material\": 0}]},"
             "{\"primitives\": [{\"attributes\": {\"POSITION\": %d, \"NORMAL\": %d}, \"indices\": %d, \"material\": 0}]},"
             "{\"primitives\": [{\"attributes\": {\"POSITION\": %d}, \"indices\": %d, \"mode\": 5},"
             "                  {\"attributes\": {\"POSITION\": %d}, \"indices\": %d, \"mode\": 6}]},"
             "{\"primitives\": [{\"attributes\": {\"POSITION\": %d, \"NORMAL\": %d, \"COLOR_0\": %d}, \"material\": 1}]}],\n"
             "\"materials\": [{\"name\": \"half specular\", \"pbrMetallicRoughness\": {\"baseColorFactor\": [0.5, 0.25, 1, 1],"
             " \"metallicFactor\": 0, \"roughnessFactor\": 0.5}, \"extensions\": {\"KHR_materials_specular\": {\"specularFactor\": 0.5}}},"
             " {\"name\": \"gold\", \"pbrMetallicRoughness\": {\"baseColorFactor\": [0.9, 0.6, 0.3, 1], \"roughnessFactor\": 0.2},"
             " \"doubleSided\": true}],\n"
             "\"extensionsUsed\": [\"KHR_materials_specular\"],\n"
             "\"nodes\": ["
             "{\"translation\": [1, 2, 3], \"rotation\": [0, %.17g, 0, %.17g], \"scale\": [2, 1, 1], \"mesh\": 0},"
             "{\"matrix\": [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1], \"mesh\": 1, \"children\": [2]},"
             "{\"translation\": [0, 10, 0], \"mesh\": 2},"
             "{\"mesh\": 3},"
             "{\"mesh\": 0, \"translation\": [100, 0, 0]}],\n"
             "\"scene\": 0, \"scenes\": [{\"nodes\": [0, 1, 3]}, {\"nodes\": [4]}]",
             a_quad, a_tilt, a_tris, a_quad, a_up, a_tris, a_quad, a_strip, a_quad, a_fan, a_soup, a_soup_n, a_rgba,
             h, c);
    const char *path = prt_test_tmp("transforms.gltf");
    CHECK(gb_write(&g, path, rest, NULL), "write %s", path);

    prt_scene s;
    prt_error err;
    prt_set_quiet(true); /* the repaired normals warn */
    bool ok = prt_scene_load_gltf(path, &s, &err);
    CHECK(ok, "load: %s", err.message);
    if (!ok)
        return prt_test_end("test_scene_transforms");
    /* 4 + 4 + (4 + 4) + 6 vertices; 2 + 2 + (2 + 2) + 2 triangles; node 4 is in scene 1 only. */
    CHECK(s.vertex_count == 22 && s.triangle_count == 10, "counts %u / %u", s.vertex_count, s.triangle_count);
    CHECK(s.material_count == 3, "2 materials + the default one: %u", s.material_count);
    CHECK(s.bounds_max[0] < 50, "node 4 (scene 1) not loaded");
    CHECK(s.colors != NULL && s.uvs == NULL, "colours present, no uvs without textures");

    /* Node 0: p -> T + R_y(90) S p, R_y(90) (x, y, z) = (z, y, -x). */
    int v = find_vertex(&s, (double[3]){1, 2, 1});       /* local (1, 0, 0) */
    CHECK(v >= 0, "TRS: (1,0,0) -> (1,2,1)");
    CHECK(find_vertex(&s, (double[3]){1, 3, 1}) >= 0, "TRS: (1,1,0) -> (1,3,1)");
    /* Normal (1, 0, 1): inverse transpose gives R S^-1 n = R (0.5, 0, 1) = (1, 0, -0.5). */
    check_normal(&s, v, 1, 0, -0.5, "TRS normal (inverse transpose)");

    /* Node 1: mirror x, then +5 z. Winding must flip so the geometric normal
     * still agrees with the vertex normal (0, 0, 1). */
    v = find_vertex(&s, (double[3]){-1, 1, 5});
    check_normal(&s, v, 0, 0, 1, "mirrored normal");
    /* Node 2 under node 1: local p -> mirror(p + (0, 10, 0)) + (0, 0, 5). */
    v = find_vertex(&s, (double[3]){-1, 11, 5});
    check_normal(&s, v, 0, 0, 1, "generated normal of a strip under a mirror");

    /* Every triangle of the indexed meshes faces along its vertex normals. */
    for (uint32_t t = 0; t < s.triangle_count; t++) {
        const uint32_t *ix = s.indices + 3 * t;
        const float *p0 = s.positions + 3 * ix[0], *p1 = s.positions + 3 * ix[1], *p2 = s.positions + 3 * ix[2];
        double e1[3], e2[3], n[3];
        for (int k = 0; k < 3; k++)
            e1[k] = p1[k] - p0[k], e2[k] = p2[k] - p0[k];
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        const float *vn = s.normals + 3 * ix[0];
        double d = (n[0] * vn[0] + n[1] * vn[1] + n[2] * vn[2]) / sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        /* The tilted normals of node 0 are 45 degrees off the face on purpose. */
        CHECK(d > 0.4, "triangle %u faces its normals (cos %.3f)", t, d);
    }

    /* Strip and fan: 2 triangles each, and the strip's second triangle is
     * (3, 1, 2) in local numbering (odd triangles swap their first two). */
    CHECK(s.triangle_count == 10, "strip and fan converted");

    /* Non-indexed primitive: indices generated, zero and NaN normals repaired
     * to the face normal (0, 0, 1); every normal is unit length. */
    for (uint32_t k = 0; k < s.vertex_count; k++) {
        const float *n = s.normals + 3 * k;
        CHECK_NEAR(sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1, 1e-6, "unit normal");
    }
    int soup_first = 16;
    check_normal(&s, soup_first + 1, 0, 0, 1, "zero normal repaired");
    check_normal(&s, soup_first + 4, 0, 0, 1, "NaN normal repaired");
    CHECK(s.vertex_material[soup_first] == 1, "soup has material 1");
    /* COLOR_0 unsigned byte normalised: 128 / 255, 51 / 255 ... */
    CHECK_NEAR(s.colors[4 * (soup_first + 2) + 3], 128 / 255.0, 1e-7, "normalised colour alpha");
    CHECK_NEAR(s.colors[4 * (soup_first + 4) + 1], 102 / 255.0, 1e-7, "normalised colour green");
    CHECK(s.colors[4 * 0 + 0] == 1 && s.colors[4 * 0 + 3] == 1, "no COLOR_0: white");

    /* Materials. */
    const prt_material *m0 = &s.materials[0], *m1 = &s.materials[1], *md = &s.materials[2];
    CHECK(!strcmp(m0->name, "half specular") && m0->specular == 0.5f, "KHR_materials_specular read");
    CHECK_NEAR(m0->k_s[0], 0.02, 1e-7, "k_s = 0.04 * 0.5");
    CHECK_NEAR(m0->rho_d[1], 0.25 * (1 - 0.02), 1e-7, "rho_d = base (1 - 0.04 specular)");
    CHECK(m1->metallic == 1 && m1->double_sided == 1 && m1->specular == 1, "metallic defaults to 1, doubleSided");
    CHECK_NEAR(m1->k_s[1], 0.6, 1e-7, "metal k_s = base");
    CHECK(m1->rho_d[0] == 0, "metal rho_d = 0");
    CHECK(!strcmp(md->name, "default") && md->metallic == 1 && md->roughness == 1 && md->base_color[0] == 1,
          "default material");
    CHECK(s.vertex_material[8] == 2, "the strip (no material) uses the default material");
    prt_scene_free(&s);
    CHECK(s.positions == NULL && s.vertex_count == 0, "free zeroes");
    prt_scene_free(&s); /* twice is fine */
    return prt_test_end("test_scene_transforms");
}
