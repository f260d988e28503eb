/* Scenes built in code for the reference tests: spheres, planes, bowls and
 * boxes with known analytic answers. Everything is appended to one
 * prt_scene; each part gets its own material (returned index). */
#ifndef PRT_TESTS_REF_SCENES_H
#define PRT_TESTS_REF_SCENES_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image/image.h"
#include "reference/reference.h"
#include "scene/scene.h"

static inline void ref_scene_free(prt_scene *s)
{
    free(s->positions);
    free(s->normals);
    free(s->uvs);
    free(s->colors);
    free(s->indices);
    free(s->vertex_material);
    free(s->materials);
    for (uint32_t i = 0; i < s->texture_count; i++)
        free(s->textures[i].rgba);
    free(s->textures);
    memset(s, 0, sizeof *s);
}

/* A material with the derived factors set directly (no glTF factors). */
static inline uint32_t ref_scene_material(prt_scene *s, double rho, double ks, double phong_s,
                                          int double_sided)
{
    s->materials = realloc(s->materials, (s->material_count + 1) * sizeof *s->materials);
    prt_material *m = &s->materials[s->material_count];
    memset(m, 0, sizeof *m);
    snprintf(m->name, sizeof m->name, "m%u", s->material_count);
    for (int c = 0; c < 3; c++) {
        m->rho_d[c] = (float)rho;
        m->k_s[c] = (float)ks;
        m->base_color[c] = 1;
    }
    m->base_color[3] = 1;
    m->phong_s = (float)phong_s;
    m->texture = -1;
    m->double_sided = double_sided;
    return s->material_count++;
}

static inline uint32_t ref_scene_vertex(prt_scene *s, const double p[3], const double n[3],
                                        uint32_t material)
{
    uint32_t v = s->vertex_count++;
    if ((v & (v - 1)) == 0) { /* capacity doubles at powers of two: linear time */
        size_t cap = v ? 2 * (size_t)v : 1;
        s->positions = realloc(s->positions, cap * 3 * sizeof(float));
        s->normals = realloc(s->normals, cap * 3 * sizeof(float));
        s->vertex_material = realloc(s->vertex_material, cap * sizeof(uint32_t));
    }
    for (int i = 0; i < 3; i++) {
        s->positions[3 * v + i] = (float)p[i];
        s->normals[3 * v + i] = (float)n[i];
    }
    s->vertex_material[v] = material;
    return v;
}

static inline void ref_scene_triangle(prt_scene *s, uint32_t a, uint32_t b, uint32_t c)
{
    uint32_t t = s->triangle_count++;
    if ((t & (t - 1)) == 0)
        s->indices = realloc(s->indices, (t ? 2 * (size_t)t : 1) * 3 * sizeof(uint32_t));
    s->indices[3 * t] = a;
    s->indices[3 * t + 1] = b;
    s->indices[3 * t + 2] = c;
}

/* A flat triangle with its own vertices and the facet normal. */
static inline void ref_scene_flat_triangle(prt_scene *s, const double a[3], const double b[3],
                                           const double c[3], uint32_t material)
{
    double e1[3], e2[3], n[3];
    for (int i = 0; i < 3; i++) {
        e1[i] = b[i] - a[i];
        e2[i] = c[i] - a[i];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int i = 0; i < 3; i++)
        n[i] /= l;
    uint32_t va = ref_scene_vertex(s, a, n, material), vb = ref_scene_vertex(s, b, n, material),
             vc = ref_scene_vertex(s, c, n, material);
    ref_scene_triangle(s, va, vb, vc);
}

/* Point on a sphere at polar angle theta from +Y and azimuth phi. */
static inline void ref_sphere_point(const double c[3], double r, double theta, double phi,
                                    double out[3])
{
    out[0] = c[0] + r * sin(theta) * cos(phi);
    out[1] = c[1] + r * cos(theta);
    out[2] = c[2] + r * sin(theta) * sin(phi);
}

/* A UV sphere, faces outward (inward = 1 flips winding and normals), polar
 * angles theta0 .. theta1 (0 .. pi for a whole sphere; a bowl is part of
 * one). smooth: shared vertices with the exact sphere normal; else flat
 * facets with facet normals. */
static inline void ref_scene_sphere_part(prt_scene *s, const double c[3], double r, int nu,
                                         int nv, double theta0, double theta1, int inward,
                                         int smooth, uint32_t material)
{
    for (int j = 0; j < nv; j++)
        for (int i = 0; i < nu; i++) {
            double t0 = theta0 + (theta1 - theta0) * j / nv;
            double t1 = theta0 + (theta1 - theta0) * (j + 1) / nv;
            double p0 = 2 * M_PI * i / nu, p1 = 2 * M_PI * (i + 1) / nu;
            double q[4][3];
            ref_sphere_point(c, r, t0, p0, q[0]);
            ref_sphere_point(c, r, t1, p0, q[1]);
            ref_sphere_point(c, r, t1, p1, q[2]);
            ref_sphere_point(c, r, t0, p1, q[3]);
            /* Outward CCW: (q0, q3, q2) and (q0, q2, q1) as seen from outside. */
            int tris[2][3] = {{0, 3, 2}, {0, 2, 1}};
            for (int k = 0; k < 2; k++) {
                const double *a = q[tris[k][0]], *b = q[tris[k][1]], *d = q[tris[k][2]];
                if (inward) {
                    const double *t = b;
                    b = d;
                    d = t;
                }
                /* Skip the degenerate triangles at the poles. */
                double e1[3], e2[3], n[3];
                for (int m = 0; m < 3; m++) {
                    e1[m] = b[m] - a[m];
                    e2[m] = d[m] - a[m];
                }
                n[0] = e1[1] * e2[2] - e1[2] * e2[1];
                n[1] = e1[2] * e2[0] - e1[0] * e2[2];
                n[2] = e1[0] * e2[1] - e1[1] * e2[0];
                if (n[0] * n[0] + n[1] * n[1] + n[2] * n[2] < 1e-30 * r * r * r * r)
                    continue;
                if (!smooth) {
                    ref_scene_flat_triangle(s, a, b, d, material);
                    continue;
                }
                const double *pts[3] = {a, b, d};
                uint32_t vi[3];
                for (int m = 0; m < 3; m++) {
                    double nn[3];
                    for (int x = 0; x < 3; x++)
                        nn[x] = (pts[m][x] - c[x]) / r * (inward ? -1 : 1);
                    vi[m] = ref_scene_vertex(s, pts[m], nn, material);
                }
                ref_scene_triangle(s, vi[0], vi[1], vi[2]);
            }
        }
}

static inline void ref_scene_sphere(prt_scene *s, const double c[3], double r, int nu, int nv,
                                    int smooth, uint32_t material)
{
    ref_scene_sphere_part(s, c, r, nu, nv, 0, M_PI, 0, smooth, material);
}

/* A square in the plane y = y0, centred at (cx, cz), facing +Y. */
static inline void ref_scene_floor(prt_scene *s, double cx, double y0, double cz, double half,
                                   uint32_t material)
{
    double a[3] = {cx - half, y0, cz - half}, b[3] = {cx - half, y0, cz + half};
    double c[3] = {cx + half, y0, cz + half}, d[3] = {cx + half, y0, cz - half};
    ref_scene_flat_triangle(s, a, b, c, material);
    ref_scene_flat_triangle(s, a, c, d, material);
}

/* A closed axis-aligned box [lo, hi] whose faces point inward; corners are
 * shared exactly between faces (watertight). */
static inline void ref_scene_box_inward(prt_scene *s, const double lo[3], const double hi[3],
                                        uint32_t material)
{
    double p[8][3];
    for (int k = 0; k < 8; k++) {
        p[k][0] = (k & 1) ? hi[0] : lo[0];
        p[k][1] = (k & 2) ? hi[1] : lo[1];
        p[k][2] = (k & 4) ? hi[2] : lo[2];
    }
    /* Outward CCW quads, reversed below for inward faces. */
    static const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                    {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (int f = 0; f < 6; f++) {
        const int *q = quads[f];
        ref_scene_flat_triangle(s, p[q[0]], p[q[2]], p[q[1]], material);
        ref_scene_flat_triangle(s, p[q[0]], p[q[3]], p[q[2]], material);
    }
}

/* A constant 3-channel environment of size w x h. */
static inline prt_image ref_constant_env(int w, int h, double value)
{
    prt_image img;
    prt_image_create(&img, w, h, 3, NULL);
    for (long k = 0; k < (long)w * h * 3; k++)
        img.pixels[k] = (float)value;
    return img;
}

/* Transforms every position p -> offset + scale * p (normals unchanged). */
static inline void ref_scene_transform(prt_scene *s, double scale, const double offset[3])
{
    for (uint32_t v = 0; v < s->vertex_count; v++)
        for (int i = 0; i < 3; i++)
            s->positions[3 * v + i] = (float)(offset[i] + scale * s->positions[3 * v + i]);
}

/* A glossy sphere (rho 0.8, k_s 0.2, Phong 30; radius 0.8 at y = 1) over a
 * Lambertian floor (rho 0.5, double-sided, half-size 3): the scene of the
 * determinism and per-ISA tests. */
static inline void ref_scene_sphere_over_floor(prt_scene *s)
{
    uint32_t ms = ref_scene_material(s, 0.8, 0.2, 30, 0);
    uint32_t mp = ref_scene_material(s, 0.5, 0, 0, 1);
    double c[3] = {0, 1, 0};
    ref_scene_sphere(s, c, 0.8, 16, 8, 1, ms);
    ref_scene_floor(s, 0, 0, 0, 3, mp);
}

#endif
