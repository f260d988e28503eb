/* prt_scene_subdivide, by exact properties of midpoint subdivision on a
 * closed octahedron (two materials, uvs and colours):
 *  - counts: F' = 4^L F; a closed mesh stays closed (every edge in exactly two
 *    triangles, V - E + F = 2), so V' = 2 + F' / 2;
 *  - the surface is unchanged: total area equal (relative 1e-6, float
 *    positions) and every new vertex on its original face's plane (1e-6);
 *  - winding kept: every child's geometric normal points as its parent's;
 *  - attributes: a first-level midpoint's uv and colour are its edge's
 *    averages (exact in float for these values), its normal the normalised
 *    average; every normal unit length (1e-6);
 *  - materials: each child's corners carry its parent's material;
 *  - L = 0 changes nothing. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "scene/scene.h"
#include "octahedron.h"
#include "test.h"

static double total_area(const prt_scene *s)
{
    double a = 0;
    for (uint32_t t = 0; t < s->triangle_count; t++) {
        double n[3];
        tri_normal(s, t, n);
        a += 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    return a;
}

/* Edges by position (the two halves' equator copies are the same edge), so
 * the closed surface's count: every edge must appear exactly twice. */
static bool closed(const prt_scene *s, uint64_t *edges)
{
    uint32_t ne = 3 * s->triangle_count;
    uint64_t *keys = malloc(sizeof *keys * ne);
    for (uint32_t t = 0; t < s->triangle_count; t++)
        for (int e = 0; e < 3; e++) {
            uint32_t a = s->indices[3 * t + e], b = s->indices[3 * t + (e + 1) % 3];
            /* quantised positions identify shared points across materials */
            uint32_t qa = 0, qb = 0;
            for (int k = 0; k < 3; k++) {
                qa = qa * 1024u + (uint32_t)lrintf((s->positions[3 * a + k] + 1) * 500);
                qb = qb * 1024u + (uint32_t)lrintf((s->positions[3 * b + k] + 1) * 500);
            }
            keys[3 * t + e] = qa < qb ? (uint64_t)qa << 32 | qb : (uint64_t)qb << 32 | qa;
        }
    bool ok = true;
    uint64_t distinct = 0;
    for (uint32_t i = 0; i < ne; i++) {
        int count = 0;
        bool first = true;
        for (uint32_t j = 0; j < ne; j++)
            if (keys[j] == keys[i]) {
                count++;
                first = first && j >= i;
            }
        ok = ok && count == 2;
        distinct += first;
    }
    free(keys);
    *edges = distinct;
    return ok;
}

int main(void)
{
    prt_error err;
    prt_scene s;
    octahedron_build(&s, false);
    CHECK(prt_scene_subdivide(&s, 0, &err) && s.triangle_count == 8 && s.vertex_count == 10, "L = 0 is a no-op");
    double area0 = total_area(&s);
    prt_scene_free(&s);

    for (int levels = 1; levels <= 3; levels++) {
        octahedron_build(&s, false);
        uint32_t parents = s.triangle_count;
        double parent_n[8][3];
        for (uint32_t t = 0; t < parents; t++)
            tri_normal(&s, t, parent_n[t]);
        bool ok = prt_scene_subdivide(&s, levels, &err);
        CHECK(ok, "L = %d: %s", levels, ok ? "" : err.message);
        if (!ok) {
            prt_scene_free(&s);
            continue;
        }
        uint32_t f = 8u << (2 * levels);
        CHECK(s.triangle_count == f, "L = %d: %u triangles, expected %u", levels, s.triangle_count, f);
        uint64_t edges;
        CHECK(closed(&s, &edges), "L = %d: the surface stays closed", levels);
        /* points by position: V = 2 + F / 2 on the closed surface; the
         * equator's points are stored twice (once per material) */
        uint32_t equator = 4u << levels;
        CHECK(s.vertex_count == 2 + f / 2 + equator, "L = %d: %u vertices, expected %u", levels, s.vertex_count,
              2 + f / 2 + equator);
        CHECK((int64_t)(2 + f / 2) - (int64_t)edges + f == 2, "L = %d: Euler characteristic 2", levels);
        CHECK(fabs(total_area(&s) - area0) <= 1e-6 * area0, "L = %d: area %.9f vs %.9f", levels, total_area(&s),
              area0);
        /* Children are stored 4^L consecutively per parent. */
        uint32_t per = 1u << (2 * levels);
        double worst_plane = 0, worst_unit = 0;
        bool winding = true, materials = true;
        for (uint32_t t = 0; t < s.triangle_count; t++) {
            const double *pn = parent_n[t / per];
            double n[3], len = sqrt(pn[0] * pn[0] + pn[1] * pn[1] + pn[2] * pn[2]);
            tri_normal(&s, t, n);
            winding = winding && n[0] * pn[0] + n[1] * pn[1] + n[2] * pn[2] > 0;
            uint32_t parent_material = t / per < 4 ? 0 : 1;
            for (int k = 0; k < 3; k++) {
                uint32_t v = s.indices[3 * t + k];
                materials = materials && s.vertex_material[v] == parent_material;
                /* on the parent's plane: n.p = n.p0, the plane of the face
                 * through octahedron vertex octa[octa_tris[parent][0]] */
                const float *p0 = octa[octa_tris[t / per][0]];
                double d = 0;
                for (int a = 0; a < 3; a++)
                    d += pn[a] / len * (s.positions[3 * v + a] - p0[a]);
                worst_plane = fmax(worst_plane, fabs(d));
                const float *nv = &s.normals[3 * v];
                worst_unit = fmax(worst_unit, fabs(sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]) - 1));
            }
        }
        CHECK(winding, "L = %d: children keep their parent's winding", levels);
        CHECK(materials, "L = %d: children's vertices carry their parent's material", levels);
        CHECK(worst_plane <= 1e-6, "L = %d: vertices off their face's plane by %.3g", levels, worst_plane);
        CHECK(worst_unit <= 1e-6, "L = %d: normals off unit length by %.3g", levels, worst_unit);
        if (levels == 1) {
            /* Vertex 10 is the first midpoint: edge (0, 2) of triangle 0. */
            const uint32_t a = 0, b = 2, m = 10;
            bool mid = true;
            for (int k = 0; k < 2; k++)
                mid = mid && s.uvs[2 * m + k] == 0.5f * (s.uvs[2 * a + k] + s.uvs[2 * b + k]);
            for (int k = 0; k < 4; k++)
                mid = mid && s.colors[4 * m + k] == 0.5f * (s.colors[4 * a + k] + s.colors[4 * b + k]);
            double n[3] = {0.5, 0.5, 0}, l = sqrt(0.5);
            for (int k = 0; k < 3; k++)
                mid = mid && fabs(s.normals[3 * m + k] - n[k] / l) < 1e-6 &&
                      s.positions[3 * m + k] == 0.5f * (s.positions[3 * a + k] + s.positions[3 * b + k]);
            CHECK(mid, "the first midpoint's position, uv, colour and normal");
        }
        prt_scene_free(&s);
    }
    return prt_test_end("test_subdivide");
}
