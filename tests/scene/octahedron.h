/* The test octahedron of the subdivision tests (test_subdivide.c,
 * test_subdivide_smooth.c): a closed mesh with two materials, uvs and
 * colours, whose exact properties the tests check. */
#ifndef PRT_TESTS_SCENE_OCTAHEDRON_H
#define PRT_TESTS_SCENE_OCTAHEDRON_H

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "scene/scene.h"

static const float octa[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
static const uint32_t octa_tris[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                         {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};

/* The closed octahedron with the unit sphere's normals. Vertices are not
 * shared between materials (scene.h): 0-4 are the upper half (equator 0-3
 * and +z, material 0), 5-9 the lower half (its own equator copies and -z,
 * material 1). hard: the lower copies' normals point down-and-out instead
 * (a hard edge at the equator). uvs and colours distinct per corner. */
static void octahedron_build(prt_scene *s, bool hard)
{
    memset(s, 0, sizeof *s);
    s->vertex_count = 10;
    s->triangle_count = 8;
    s->positions = malloc(sizeof(float) * 3 * 10);
    s->normals = malloc(sizeof(float) * 3 * 10);
    s->uvs = malloc(sizeof(float) * 2 * 10);
    s->colors = malloc(sizeof(float) * 4 * 10);
    s->vertex_material = malloc(sizeof(uint32_t) * 10);
    s->indices = malloc(sizeof(uint32_t) * 3 * 8);
    const int map_upper[6] = {0, 1, 2, 3, 4, -1}, map_lower[6] = {5, 6, 7, 8, -1, 9};
    for (int o = 0; o < 6; o++)
        for (int half = 0; half < 2; half++) {
            int v = half ? map_lower[o] : map_upper[o];
            if (v < 0)
                continue;
            for (int k = 0; k < 3; k++)
                s->positions[3 * v + k] = s->normals[3 * v + k] = octa[o][k];
            if (half && hard && o < 4) {
                s->normals[3 * v + 0] *= (float)M_SQRT1_2;
                s->normals[3 * v + 1] *= (float)M_SQRT1_2;
                s->normals[3 * v + 2] = -(float)M_SQRT1_2;
            }
            s->uvs[2 * v] = 0.25f * (float)o;
            s->uvs[2 * v + 1] = half ? 0.5f : 1.0f;
            for (int k = 0; k < 4; k++)
                s->colors[4 * v + k] = 0.125f * (float)(o + k);
            s->vertex_material[v] = (uint32_t)half;
        }
    for (int t = 0; t < 8; t++)
        for (int k = 0; k < 3; k++)
            s->indices[3 * t + k] = (uint32_t)(t < 4 ? map_upper[octa_tris[t][k]] : map_lower[octa_tris[t][k]]);
    s->material_count = 2;
    s->materials = calloc(2, sizeof *s->materials);
    prt_scene_update_bounds(s);
}

/* Triangle t's geometric normal, |n| = twice its area (double). */
static void tri_normal(const prt_scene *s, uint32_t t, double n[3])
{
    const uint32_t *c = &s->indices[3 * t];
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = s->positions[3 * c[1] + k] - s->positions[3 * c[0] + k];
        e2[k] = s->positions[3 * c[2] + k] - s->positions[3 * c[0] + k];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

#endif
