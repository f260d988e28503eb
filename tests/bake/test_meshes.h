/* Analytic test scenes for the bake tests, built by hand (no loader): quads,
 * boxes and UV spheres with chosen materials, normals and winding. Only the
 * bake tests include this. */
#ifndef PRT_TESTS_BAKE_TEST_MESHES_H
#define PRT_TESTS_BAKE_TEST_MESHES_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake.h"
#include "scene/scene.h"
#include "sh/sh.h"

typedef struct tm_caps {
    uint32_t vcap, tcap;
} tm_caps;
static tm_caps tm_cap;

static inline void tm_free(prt_scene *s)
{
    prt_scene_free(s);
    tm_cap.vcap = tm_cap.tcap = 0;
}

/* Starts an empty scene with `count` white diffuse single-sided materials. */
static inline void tm_begin(prt_scene *s, uint32_t count)
{
    memset(s, 0, sizeof *s);
    tm_cap.vcap = tm_cap.tcap = 0;
    s->material_count = count;
    s->materials = calloc(count, sizeof(prt_material));
    for (uint32_t i = 0; i < count; i++) {
        prt_material *m = &s->materials[i];
        m->base_color[0] = m->base_color[1] = m->base_color[2] = m->base_color[3] = 1;
        m->roughness = 1;
        m->texture = -1;
        m->rho_d[0] = m->rho_d[1] = m->rho_d[2] = 1;
    }
}

/* Albedo rho (grey), glossy weight ks (0: diffuse only), double-sidedness. */
static inline void tm_material(prt_scene *s, uint32_t i, float rho, float ks, int double_sided)
{
    prt_material *m = &s->materials[i];
    for (int k = 0; k < 3; k++) {
        m->rho_d[k] = rho;
        m->k_s[k] = ks;
    }
    m->phong_s = ks > 0 ? 10.0f : 0.0f;
    m->double_sided = double_sided;
}

static inline uint32_t tm_vertex(prt_scene *s, const double p[3], const double n[3], uint32_t mat)
{
    if (s->vertex_count == tm_cap.vcap) {
        tm_cap.vcap = tm_cap.vcap ? 2 * tm_cap.vcap : 256;
        s->positions = realloc(s->positions, sizeof(float) * 3 * tm_cap.vcap);
        s->normals = realloc(s->normals, sizeof(float) * 3 * tm_cap.vcap);
        s->vertex_material = realloc(s->vertex_material, sizeof(uint32_t) * tm_cap.vcap);
    }
    uint32_t v = s->vertex_count++;
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; k++) {
        s->positions[3 * v + k] = (float)p[k];
        s->normals[3 * v + k] = (float)(n[k] / l);
    }
    s->vertex_material[v] = mat;
    return v;
}

static inline void tm_tri(prt_scene *s, uint32_t a, uint32_t b, uint32_t c)
{
    if (s->triangle_count == tm_cap.tcap) {
        tm_cap.tcap = tm_cap.tcap ? 2 * tm_cap.tcap : 256;
        s->indices = realloc(s->indices, sizeof(uint32_t) * 3 * tm_cap.tcap);
    }
    uint32_t t = s->triangle_count++;
    s->indices[3 * t] = a;
    s->indices[3 * t + 1] = b;
    s->indices[3 * t + 2] = c;
}

/* A flat quad o + i u + j v (i, j in [0, 1]) split into n x n cells, front
 * face (counter-clockwise) toward u x v, vertex normals u x v. */
static inline void tm_quad(prt_scene *s, const double o[3], const double u[3], const double v[3], int n,
                    uint32_t mat)
{
    double nn[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    uint32_t base = s->vertex_count;
    for (int j = 0; j <= n; j++)
        for (int i = 0; i <= n; i++) {
            double p[3];
            for (int k = 0; k < 3; k++)
                p[k] = o[k] + u[k] * i / n + v[k] * j / n;
            tm_vertex(s, p, nn, mat);
        }
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            uint32_t a = base + j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            tm_tri(s, a, b, d);
            tm_tri(s, a, d, c);
        }
}

/* An axis-aligned box of half size h around c, flat faces (vertices not
 * shared between faces), n x n cells per face, normals and front faces
 * inward or outward. */
static inline void tm_box(prt_scene *s, const double c[3], double h, int inward, int n, uint32_t mat)
{
    for (int axis = 0; axis < 3; axis++)
        for (int side = -1; side <= 1; side += 2) {
            int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            double o[3], u[3] = {0, 0, 0}, v[3] = {0, 0, 0};
            o[axis] = c[axis] + side * h;
            o[a1] = c[a1] - h;
            o[a2] = c[a2] - h;
            u[a1] = 2 * h;
            v[a2] = 2 * h;
            /* u x v points along +axis; flip to get the wanted orientation. */
            int outward_is_plus = side > 0;
            int want_plus = inward ? !outward_is_plus : outward_is_plus;
            if (want_plus)
                tm_quad(s, o, u, v, n, mat);
            else
                tm_quad(s, o, v, u, n, mat);
        }
}

/* A UV sphere of radius r around c (nlat rings, nlon segments), smooth
 * normals outward or inward. Rings with polar angle below cap_deg are left
 * out (a hole about +y; 0 for a closed sphere). */
static inline void tm_sphere(prt_scene *s, const double c[3], double r, int inward, int nlat, int nlon,
                      double cap_deg, uint32_t mat)
{
    uint32_t base = s->vertex_count;
    double cap = cap_deg * M_PI / 180;
    int first = 0;
    /* Rings j = 0 .. nlat at polar angle theta_j from +y; the hole starts at the ring nearest cap. */
    if (cap > 0)
        first = (int)lround(cap / M_PI * nlat);
    for (int j = first; j <= nlat; j++) {
        double th = M_PI * j / nlat;
        for (int i = 0; i <= nlon; i++) {
            double ph = 2 * M_PI * i / nlon;
            double d[3] = {sin(th) * cos(ph), cos(th), sin(th) * sin(ph)};
            double p[3] = {c[0] + r * d[0], c[1] + r * d[1], c[2] + r * d[2]};
            double nn[3] = {inward ? -d[0] : d[0], inward ? -d[1] : d[1], inward ? -d[2] : d[2]};
            tm_vertex(s, p, nn, mat);
        }
    }
    int rings = nlat - first;
    for (int j = 0; j < rings; j++)
        for (int i = 0; i < nlon; i++) {
            uint32_t a = base + j * (nlon + 1) + i, b = a + 1, cc = a + nlon + 1, d = cc + 1;
            /* (a, b, d) and (a, d, cc) face outward with this parametrisation. */
            if (!inward) {
                tm_tri(s, a, d, cc);
                tm_tri(s, a, b, d);
            } else {
                tm_tri(s, a, cc, d);
                tm_tri(s, a, d, b);
            }
        }
}

/* p <- p * scale + offset. */
static inline void tm_transform(prt_scene *s, double scale, const double offset[3])
{
    for (uint32_t v = 0; v < s->vertex_count; v++)
        for (int k = 0; k < 3; k++)
            s->positions[3 * v + k] = (float)(s->positions[3 * v + k] * scale + offset[k]);
}

static inline void tm_bounds(prt_scene *s) { prt_scene_update_bounds(s); }

/* Exit radiance of channel ch at vertex v under a constant environment of
 * radiance 1 (L_00 = 2 sqrt(pi)): rho_d sum T_i L_i. */
static inline double tm_furnace_exit(const prt_scene *s, const prt_transfer *t, uint32_t v, int ch)
{
    int n2 = t->order * t->order;
    double rho = s->materials[s->vertex_material[v]].rho_d[ch];
    return rho * t->diffuse[((size_t)v * t->channels + (t->channels == 3 ? ch : 0)) * n2] *
           2 * sqrt(M_PI);
}

/* The vertex whose position is nearest p. */
static inline uint32_t tm_nearest(const prt_scene *s, const double p[3])
{
    uint32_t best = 0;
    double bd = INFINITY;
    for (uint32_t v = 0; v < s->vertex_count; v++) {
        double d = 0;
        for (int k = 0; k < 3; k++)
            d += (s->positions[3 * v + k] - p[k]) * (s->positions[3 * v + k] - p[k]);
        if (d < bd) {
            bd = d;
            best = v;
        }
    }
    return best;
}

/* The scene of test_bake_scale: a tilted plane (49 vertices), a closed box
 * (96) and a cup (a box without its top, whose top face's 16 vertices stay
 * as vertices of no triangle), scaled by `scale` and moved by off; with
 * `back`, the rounded positions are moved back exactly (in double). */
static inline void tm_scale_scene(prt_scene *s, double scale, const double off[3], bool back)
{
    tm_begin(s, 1);
    tm_material(s, 0, 0.7f, 0, 0);
    /* Tilted plane about the origin, normal (0.3, 0.9, 0.3) / |.|. */
    double o[3] = {-1, 0.0, -1}, u[3] = {0, -2.0 / 3.0 * 0, 2}, v[3] = {2, 0, 0};
    u[1] = -0.3 * 2 / 0.9; /* along z, tilted so that u x v ~ (0.3, 0.9, 0.3) */
    v[1] = -0.3 * 2 / 0.9;
    o[1] = 0.3 * 2 / 0.9;
    tm_quad(s, o, u, v, 6, 0);
    double box[3] = {0, -6, -6}, cup[3] = {0, -8, 6};
    tm_box(s, box, 1.0, 1, 3, 0);
    uint32_t cup_first_tri = s->triangle_count;
    tm_box(s, cup, 1.0, 1, 3, 0);
    /* Drop the cup's +y face (the 4th face: axis 1, side +1). */
    uint32_t per_face = 2 * 3 * 3, top = cup_first_tri + 3 * per_face;
    memmove(s->indices + 3 * top, s->indices + 3 * (top + per_face),
            sizeof(uint32_t) * 3 * (s->triangle_count - top - per_face));
    s->triangle_count -= per_face;
    tm_transform(s, scale, off);
    if (back) /* the rounded shape, moved back exactly */
        for (uint32_t i = 0; i < s->vertex_count; i++)
            for (int k = 0; k < 3; k++)
                s->positions[3 * i + k] = (float)((double)s->positions[3 * i + k] - off[k]);
    tm_bounds(s);
}

static inline double tri_area3(const float *p, const uint32_t *c)
{
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = (double)p[3 * c[1] + k] - p[3 * c[0] + k];
        e2[k] = (double)p[3 * c[2] + k] - p[3 * c[0] + k];
    }
    double x = e1[1] * e2[2] - e1[2] * e2[1], y = e1[2] * e2[0] - e1[0] * e2[2], z = e1[0] * e2[1] - e1[1] * e2[0];
    return 0.5 * sqrt(x * x + y * y + z * z);
}

/* Closedness and area of a mesh, for the tests of refinement and dense
 * samples: an edge is a pair of positions (-0 = +0). */
typedef struct pos_edge {
    float a[3], b[3];
} pos_edge;

static inline int cmp_pos_edge(const void *x, const void *y)
{
    return memcmp(x, y, sizeof(pos_edge));
}

/* Every edge of a non-degenerate triangle, as a pair of positions, is
 * shared by exactly two such triangles. Returns the edges used once or
 * more than twice. */
static inline long unshared_edges(const prt_scene *s)
{
    pos_edge *e = calloc(3 * (size_t)s->triangle_count + 1, sizeof *e);
    size_t n = 0;
    for (uint32_t t = 0; t < s->triangle_count; t++) {
        const uint32_t *c = &s->indices[3 * t];
        if (!(tri_area3(s->positions, c) > 1e-12))
            continue;
        for (int k = 0; k < 3; k++) {
            const float *p = &s->positions[3 * c[k]], *q = &s->positions[3 * c[(k + 1) % 3]];
            bool swap = memcmp(p, q, 12) > 0;
            memcpy(e[n].a, swap ? q : p, 12);
            memcpy(e[n].b, swap ? p : q, 12);
            for (int j = 0; j < 3; j++) { /* -0 = +0 for memcmp */
                e[n].a[j] += 0.0f;
                e[n].b[j] += 0.0f;
            }
            n++;
        }
    }
    qsort(e, n, sizeof *e, cmp_pos_edge);
    long bad = 0;
    for (size_t i = 0; i < n;) {
        size_t j = i;
        while (j < n && cmp_pos_edge(&e[i], &e[j]) == 0)
            j++;
        bad += j - i != 2;
        i = j;
    }
    free(e);
    return bad;
}

static inline double total_area(const prt_scene *s)
{
    double a = 0;
    for (uint32_t t = 0; t < s->triangle_count; t++)
        a += tri_area3(s->positions, &s->indices[3 * t]);
    return a;
}

#endif
