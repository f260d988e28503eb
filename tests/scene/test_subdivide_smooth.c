/* prt_scene_subdivide_smooth on a closed octahedron whose normals point
 * away from its centre (the unit sphere's), the equator stored twice (two
 * materials), against the flat subdivision of the same mesh:
 *  - the same connectivity, uvs, colours and materials as the flat one;
 *  - the first midpoint, edge (+x, +y): (0.625, 0.625, 0) (by hand: d =
 *    (-1, 1, 0), d . n_a = -1, d . n_b = 1, so the flat (1/2, 1/2, 0) moves by
 *    alpha / 4 (n_b + n_a) = (1/8, 1/8, 0));
 *  - watertight with exact equality: the two copies of every equator point
 *    have bit-identical positions, so each edge appears exactly twice by
 *    exact position;
 *  - what it is for: the angle between a triangle's plane and its corners'
 *    shading normals shrinks with each level (its largest and its mean
 *    value), where the flat subdivision keeps the largest (0.955 rad); at
 *    L = 3 the mean is below half the flat one's (measured 0.22 against
 *    0.54 rad: this normal field, 90 degrees between neighbours, is far from
 *    any surface's, so the smooth one does not reach 0);
 *  - every normal unit length, bounds the positions'; a plane (all normals the face's) stays flat
 *    (1e-6);
 *  - a hard edge (the lower half's equator copies with other normals) stays
 *    flat: those points equal the flat subdivision's exactly, and the mesh
 *    stays watertight. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "scene/scene.h"
#include "octahedron.h"
#include "test.h"

/* Every edge exactly twice, edges keyed by the exact bits of their ends. */
static bool watertight(const prt_scene *s)
{
    uint32_t ne = 3 * s->triangle_count;
    float (*key)[6] = malloc(sizeof *key * ne);
    for (uint32_t t = 0; t < s->triangle_count; t++)
        for (int e = 0; e < 3; e++) {
            const float *a = s->positions + 3 * s->indices[3 * t + e];
            const float *b = s->positions + 3 * s->indices[3 * t + (e + 1) % 3];
            bool swap = memcmp(a, b, 12) > 0;
            memcpy(key[3 * t + e], swap ? b : a, 12);
            memcpy(key[3 * t + e] + 3, swap ? a : b, 12);
        }
    bool ok = true;
    for (uint32_t i = 0; i < ne && ok; i++) {
        int count = 0;
        for (uint32_t j = 0; j < ne; j++)
            count += memcmp(key[i], key[j], sizeof key[i]) == 0;
        ok = count == 2;
    }
    free(key);
    return ok;
}

/* The largest angle (radians) between a triangle's plane normal and the
 * shading normals of its corners; *mean: its mean over the corners. */
static double worst_facet_angle(const prt_scene *s, double *mean)
{
    double worst = 0, sum = 0;
    for (uint32_t t = 0; t < s->triangle_count; t++) {
        const uint32_t *c = s->indices + 3 * t;
        double n[3];
        tri_normal(s, t, n);
        double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int i = 0; i < 3; i++) {
            const float *sn = s->normals + 3 * c[i];
            double d = (n[0] * sn[0] + n[1] * sn[1] + n[2] * sn[2]) / l;
            worst = fmax(worst, acos(fmin(1, fmax(-1, d))));
            sum += acos(fmin(1, fmax(-1, d)));
        }
    }
    *mean = sum / (3.0 * s->triangle_count);
    return worst;
}

int main(void)
{
    prt_error err;
    prt_scene s, f;
    octahedron_build(&s, false);
    CHECK(prt_scene_subdivide_smooth(&s, 0, &err) && s.vertex_count == 10 && s.triangle_count == 8,
          "L = 0 is a no-op");
    double mean0, angle_smooth = worst_facet_angle(&s, &mean0), angle_flat = angle_smooth;
    prt_scene_free(&s);
    for (int levels = 1; levels <= 3; levels++) {
        octahedron_build(&s, false);
        octahedron_build(&f, false);
        bool ok = prt_scene_subdivide_smooth(&s, levels, &err) && prt_scene_subdivide(&f, levels, &err);
        CHECK(ok, "L = %d: %s", levels, ok ? "" : err.message);
        if (!ok) {
            prt_scene_free(&s);
            prt_scene_free(&f);
            continue;
        }
        bool same = s.vertex_count == f.vertex_count && s.triangle_count == f.triangle_count &&
                    memcmp(s.indices, f.indices, sizeof(uint32_t) * 3 * s.triangle_count) == 0 &&
                    memcmp(s.uvs, f.uvs, sizeof(float) * 2 * s.vertex_count) == 0 &&
                    memcmp(s.colors, f.colors, sizeof(float) * 4 * s.vertex_count) == 0 &&
                    memcmp(s.vertex_material, f.vertex_material, sizeof(uint32_t) * s.vertex_count) == 0;
        CHECK(same, "L = %d: connectivity, uvs, colours and materials as the flat subdivision's", levels);
        if (levels == 1) {
            const float *m = s.positions + 3 * 10; /* the first midpoint: edge (0, 2) = (+x, +y) */
            CHECK(m[0] == 0.625f && m[1] == 0.625f && m[2] == 0,
                  "first midpoint at (%.7f, %.7f, %.7f), expected (0.625, 0.625, 0)", m[0], m[1], m[2]);
        }
        CHECK(watertight(&s), "L = %d: every edge shared exactly (bit-identical positions)", levels);
        double worst_unit = 0;
        for (uint32_t v = 0; v < s.vertex_count; v++) {
            const float *n = s.normals + 3 * v;
            worst_unit = fmax(worst_unit, fabs(sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) - 1));
        }
        CHECK(worst_unit <= 1e-6, "L = %d: normals off unit length by %.3g", levels, worst_unit);
        bool bounds = true;
        for (int k = 0; k < 3; k++) {
            float lo = INFINITY, hi = -INFINITY;
            for (uint32_t v = 0; v < s.vertex_count; v++) {
                lo = fminf(lo, s.positions[3 * v + k]);
                hi = fmaxf(hi, s.positions[3 * v + k]);
            }
            bounds = bounds && s.bounds_min[k] == lo && s.bounds_max[k] == hi;
        }
        CHECK(bounds, "L = %d: bounds are the positions'", levels);
        double ms, mf, as = worst_facet_angle(&s, &ms), af = worst_facet_angle(&f, &mf);
        printf("L = %d: largest facet-to-normal angle %.4f rad smooth, %.4f flat; mean %.4f, %.4f\n", levels, as,
               af, ms, mf);
        CHECK(as < angle_smooth && ms < mean0, "L = %d: smooth: the angle %.4f (mean %.4f) did not shrink (%.4f, %.4f "
              "before)", levels, as, ms, angle_smooth, mean0);
        if (levels == 3)
            CHECK(ms <= 0.5 * mf, "L = 3: smooth: mean angle %.4f, not below half the flat %.4f", ms, mf);
        CHECK(af >= 0.99 * angle_flat, "L = %d: flat: the angle %.4f shrank (%.4f before)", levels, af, angle_flat);
        angle_smooth = as;
        mean0 = ms;
        angle_flat = af;
        prt_scene_free(&s);
        prt_scene_free(&f);
    }

    /* A hard edge at the equator: its points stay where the flat one puts them. */
    octahedron_build(&s, true);
    octahedron_build(&f, true);
    bool ok = prt_scene_subdivide_smooth(&s, 2, &err) && prt_scene_subdivide(&f, 2, &err);
    CHECK(ok, "hard edge: %s", ok ? "" : err.message);
    if (ok) {
        CHECK(watertight(&s), "hard edge: watertight");
        uint32_t on_equator = 0, flat_there = 0, moved_elsewhere = 0;
        for (uint32_t v = 10; v < s.vertex_count; v++) {
            bool eq = f.positions[3 * v + 2] == 0;
            bool same = memcmp(s.positions + 3 * v, f.positions + 3 * v, 12) == 0;
            on_equator += eq;
            flat_there += eq && same;
            moved_elsewhere += !eq && !same;
        }
        CHECK(on_equator == 2 * 4 * 3 && flat_there == on_equator,
              "hard edge: %u of %u equator points flat (expected 24 of 24)", flat_there, on_equator);
        CHECK(moved_elsewhere > 0, "hard edge: the other points still move");
    }
    prt_scene_free(&s);
    prt_scene_free(&f);

    /* A plane: every normal the face's, nothing moves. */
    octahedron_build(&s, false);
    for (uint32_t v = 0; v < s.vertex_count; v++) {
        s.positions[3 * v + 2] = 0; /* squash onto z = 0 (the octahedron's caps coincide: still a mesh) */
        s.normals[3 * v + 0] = s.normals[3 * v + 1] = 0;
        s.normals[3 * v + 2] = 1;
    }
    octahedron_build(&f, false);
    memcpy(f.positions, s.positions, sizeof(float) * 3 * 10);
    memcpy(f.normals, s.normals, sizeof(float) * 3 * 10);
    ok = prt_scene_subdivide_smooth(&s, 2, &err) && prt_scene_subdivide(&f, 2, &err);
    CHECK(ok, "plane: %s", ok ? "" : err.message);
    double worst = 0;
    for (uint32_t v = 0; ok && v < s.vertex_count * 3; v++)
        worst = fmax(worst, fabs(s.positions[v] - f.positions[v]));
    CHECK(worst <= 1e-6, "plane: moved by %.3g", worst);
    prt_scene_free(&s);
    prt_scene_free(&f);
    return prt_test_end("test_subdivide_smooth");
}
