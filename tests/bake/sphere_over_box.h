/* The least-squares tests' analytic scene (test_bake_fit, test_bake_dense): a
 * unit sphere over a box, whose top y = 0 has the shadowed exit radiance
 * a (1 - r^2 h / D^3) in closed form (a = 0.8, r = 1, h = 2). */
#ifndef PRT_TESTS_BAKE_SPHERE_OVER_BOX_H
#define PRT_TESTS_BAKE_SPHERE_OVER_BOX_H

#include <math.h>

#include "test.h"
#include "test_meshes.h"

/* A closed scene: a sphere (radius 1, centre height 2) over a box whose top
 * face is the plane y = 0. */
static inline void sphere_over_box(prt_scene *s, int cells)
{
    tm_begin(s, 2);
    tm_material(s, 0, 0.8f, 0, 0);
    tm_material(s, 1, 0.3f, 0, 0);
    double bc[3] = {0, -5, 0};
    tm_box(s, bc, 5, 0, cells, 0);
    double c[3] = {0, 2, 0};
    tm_sphere(s, c, 1, 0, 12, 24, 0, 1);
    /* Close the sphere's seam exactly: sin(2 pi) leaves -2e-16, not 0. */
    for (size_t k = 0; k < 3 * (size_t)s->vertex_count; k++)
        if (fabsf(s->positions[k]) < 1e-6f)
            s->positions[k] = 0;
    tm_bounds(s);
}

/* Shadowed exit radiance under a constant environment 1 at plane point q
 * (y = 0), from the transfer interpolated in the box-top triangle holding
 * q; NAN where none does. */
static inline double interpolated_exit(const prt_scene *s, const prt_transfer *t, double x, double z)
{
    int n2 = t->order * t->order;
    for (uint32_t f = 0; f < s->triangle_count; f++) {
        const uint32_t *c = &s->indices[3 * f];
        const float *p0 = &s->positions[3 * c[0]], *p1 = &s->positions[3 * c[1]], *p2 = &s->positions[3 * c[2]];
        if (p0[1] != 0 || p1[1] != 0 || p2[1] != 0 || s->vertex_material[c[0]] != 0)
            continue;
        double d = (p1[0] - p0[0]) * (p2[2] - p0[2]) - (p2[0] - p0[0]) * (p1[2] - p0[2]);
        if (d == 0)
            continue;
        double u = ((x - p0[0]) * (p2[2] - p0[2]) - (p2[0] - p0[0]) * (z - p0[2])) / d;
        double v = ((p1[0] - p0[0]) * (z - p0[2]) - (x - p0[0]) * (p1[2] - p0[2])) / d;
        if (u < -1e-9 || v < -1e-9 || u + v > 1 + 1e-9)
            continue;
        double w[3] = {1 - u - v, u, v}, e = 0;
        for (int k = 0; k < 3; k++)
            e += w[k] * t->diffuse[(size_t)c[k] * n2];
        return 0.8 * e * 2 * sqrt(M_PI);
    }
    return NAN;
}

/* RMS error of the shadowed exit radiance on a 41 x 41 grid of plane points
 * within |x|, |z| <= 4 (the shadow and its edge), against the analytic value. */
static inline double plane_rms(const prt_scene *s, const prt_transfer *t)
{
    double sum = 0;
    int n = 0;
    for (int i = 0; i <= 40; i++)
        for (int j = 0; j <= 40; j++) {
            double x = -4 + 0.2 * i + 0.0123, z = -4 + 0.2 * j + 0.0071; /* off the vertices */
            double D2 = x * x + 4 + z * z, want = 0.8 * (1 - 2 / (D2 * sqrt(D2)));
            double got = interpolated_exit(s, t, x, z);
            if (isnan(got))
                continue;
            sum += (got - want) * (got - want);
            n++;
        }
    CHECK(n == 41 * 41, "every grid point lies on the plane (%d)", n);
    return sqrt(sum / (n ? n : 1));
}

#endif
