/* The bundled default scene (`prt scene`, data/default.glb), built
 * procedurally so that it is reproducible and small (about 7k vertices, 14k
 * triangles) yet shows what PRT is for:
 *   - a ground plane, finely tessellated because transfer lives at vertices
 *     (shadows are only as sharp as the vertex spacing, 8 cm here);
 *   - a (2,3) torus knot standing on it: concave, self-shadowing, a glossy
 *     red dielectric (roughness 0.3, so k_s = 0.04 and Phong s = 61);
 *   - a thin blue plate (2 cm thick box) beside it: a thin part for ray-offset
 *     bugs, a cast shadow, and a coloured diffuse surface for interreflection.
 * Units are metres, +Y up, the camera's default view is from +Z. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/scene.h"

typedef struct builder {
    prt_scene *s;
    uint32_t vcap, tcap;
    bool oom;
} builder;

static bool reserve(builder *b, uint32_t nv, uint32_t nt)
{
    prt_scene *s = b->s;
    if (s->vertex_count + nv > b->vcap) {
        uint32_t cap = (s->vertex_count + nv) * 2;
        float *p = realloc(s->positions, (size_t)cap * 12), *n = p ? realloc(s->normals, (size_t)cap * 12) : NULL;
        if (p)
            s->positions = p;
        if (n)
            s->normals = n;
        uint32_t *m = n ? realloc(s->vertex_material, (size_t)cap * 4) : NULL;
        if (m)
            s->vertex_material = m;
        if (!m)
            return !(b->oom = true);
        b->vcap = cap;
    }
    if (s->triangle_count + nt > b->tcap) {
        uint32_t cap = (s->triangle_count + nt) * 2;
        uint32_t *ix = realloc(s->indices, (size_t)cap * 12);
        if (!ix)
            return !(b->oom = true);
        s->indices = ix;
        b->tcap = cap;
    }
    return true;
}

static uint32_t add_vertex(builder *b, const double p[3], const double n[3], uint32_t mat)
{
    prt_scene *s = b->s;
    uint32_t v = s->vertex_count++;
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; k++) {
        s->positions[3 * (size_t)v + k] = (float)p[k];
        s->normals[3 * (size_t)v + k] = (float)(n[k] / l);
    }
    s->vertex_material[v] = mat;
    return v;
}

static void add_triangle(builder *b, uint32_t a, uint32_t c, uint32_t d)
{
    uint32_t *t = b->s->indices + 3 * (size_t)b->s->triangle_count++;
    t[0] = a, t[1] = c, t[2] = d;
}

/* A flat quad centre + u * [-1, 1] + v * [-1, 1] split into nu x nv cells,
 * facing u x v. */
static void add_quad(builder *b, const double c[3], const double u[3], const double v[3], int nu, int nv,
                     uint32_t mat)
{
    if (!reserve(b, (uint32_t)((nu + 1) * (nv + 1)), (uint32_t)(2 * nu * nv)))
        return;
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    uint32_t first = b->s->vertex_count;
    for (int j = 0; j <= nv; j++)
        for (int i = 0; i <= nu; i++) {
            double a = 2.0 * i / nu - 1, e = 2.0 * j / nv - 1, p[3];
            for (int k = 0; k < 3; k++)
                p[k] = c[k] + a * u[k] + e * v[k];
            add_vertex(b, p, n, mat);
        }
    for (int j = 0; j < nv; j++)
        for (int i = 0; i < nu; i++) {
            uint32_t q = first + (uint32_t)(j * (nu + 1) + i), r = q + 1, s = q + (uint32_t)nu + 1, t = s + 1;
            add_triangle(b, q, r, t);
            add_triangle(b, q, t, s);
        }
}

/* A box of half extents h rotated by yaw about +Y, each face its own grid
 * (separate vertices: flat normals, sharp edges). */
static void add_box(builder *b, const double c[3], const double h[3], double yaw, int cells_per_m, uint32_t mat)
{
    double cy = cos(yaw), sy = sin(yaw);
    double ax[3][3] = {{cy, 0, -sy}, {0, 1, 0}, {sy, 0, cy}}; /* local x, y, z axes in world */
    for (int f = 0; f < 6; f++) {
        int k = f / 2;               /* face normal axis */
        double sign = f % 2 ? -1 : 1;
        int i = (k + 1) % 3, j = (k + 2) % 3;
        double fc[3], u[3], v[3];
        for (int m = 0; m < 3; m++) {
            fc[m] = c[m] + sign * h[k] * ax[k][m];
            u[m] = h[i] * ax[i][m] * sign; /* flip u on the negative face to keep u x v outward */
            v[m] = h[j] * ax[j][m];
        }
        int nu = (int)ceil(2 * h[i] * cells_per_m), nv = (int)ceil(2 * h[j] * cells_per_m);
        add_quad(b, fc, u, v, nu < 1 ? 1 : nu, nv < 1 ? 1 : nv, mat);
    }
}

/* The (p, q) torus knot's centre line, scaled. */
static void knot_point(double t, double scale, double out[3])
{
    const double p = 2, q = 3;
    double r = 2 + cos(q * t);
    out[0] = scale * r * cos(p * t);
    out[1] = scale * r * sin(p * t);
    out[2] = -scale * sin(q * t);
}

/* A tube of radius rt around the knot, segs x sides cells, wrapped in both
 * directions (no seam vertices). Normals are exact: surface point minus
 * centre line point. Frames are Frenet frames, periodic because the knot's
 * curvature never vanishes. */
static void add_knot(builder *b, const double centre[3], double scale, double rt, int segs, int sides, uint32_t mat)
{
    if (!reserve(b, (uint32_t)(segs * sides), (uint32_t)(2 * segs * sides)))
        return;
    uint32_t first = b->s->vertex_count;
    for (int i = 0; i < segs; i++) {
        double t = 2 * M_PI * i / segs, h = 1e-4, c[3], a[3], z[3];
        knot_point(t, scale, c);
        knot_point(t - h, scale, a);
        knot_point(t + h, scale, z);
        double tan[3], acc[3], nrm[3], bin[3];
        for (int k = 0; k < 3; k++) {
            tan[k] = z[k] - a[k];
            acc[k] = z[k] - 2 * c[k] + a[k];
        }
        double tl = sqrt(tan[0] * tan[0] + tan[1] * tan[1] + tan[2] * tan[2]);
        for (int k = 0; k < 3; k++)
            tan[k] /= tl;
        double d = acc[0] * tan[0] + acc[1] * tan[1] + acc[2] * tan[2];
        for (int k = 0; k < 3; k++)
            nrm[k] = acc[k] - d * tan[k];
        double nl = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        for (int k = 0; k < 3; k++)
            nrm[k] /= nl;
        bin[0] = tan[1] * nrm[2] - tan[2] * nrm[1];
        bin[1] = tan[2] * nrm[0] - tan[0] * nrm[2];
        bin[2] = tan[0] * nrm[1] - tan[1] * nrm[0];
        for (int j = 0; j < sides; j++) {
            double phi = 2 * M_PI * j / sides, dir[3], p[3];
            for (int k = 0; k < 3; k++) {
                dir[k] = cos(phi) * nrm[k] + sin(phi) * bin[k];
                p[k] = centre[k] + c[k] + rt * dir[k];
            }
            add_vertex(b, p, dir, mat);
        }
    }
    for (int i = 0; i < segs; i++)
        for (int j = 0; j < sides; j++) {
            int i1 = (i + 1) % segs, j1 = (j + 1) % sides;
            uint32_t q = first + (uint32_t)(i * sides + j), r = first + (uint32_t)(i1 * sides + j);
            uint32_t s = first + (uint32_t)(i * sides + j1), t = first + (uint32_t)(i1 * sides + j1);
            /* (tangent, around) order: counter-clockwise seen from outside */
            add_triangle(b, q, r, t);
            add_triangle(b, q, t, s);
        }
}

static void set_material(prt_material *m, const char *name, float r, float g, float bl, float metallic,
                         float roughness, float specular, bool double_sided)
{
    memset(m, 0, sizeof *m);
    snprintf(m->name, sizeof m->name, "%s", name);
    m->base_color[0] = r, m->base_color[1] = g, m->base_color[2] = bl, m->base_color[3] = 1;
    m->metallic = metallic;
    m->roughness = roughness;
    m->specular = specular;
    m->texture = -1;
    m->double_sided = double_sided;
    prt_material_derive(m);
}

bool prt_scene_build_default(prt_scene *scene, prt_error *err)
{
    memset(scene, 0, sizeof *scene);
    builder b = {.s = scene};
    scene->material_count = 3;
    scene->materials = calloc(3, sizeof *scene->materials);
    if (!scene->materials)
        return prt_fail(err, "default scene: out of memory");
    /* specular 0: pure Lambertian (no glossy transfer for the big ground). */
    set_material(&scene->materials[0], "ground", 0.8f, 0.8f, 0.8f, 0, 1, 0, false);
    set_material(&scene->materials[1], "glossy red knot", 0.8f, 0.12f, 0.08f, 0, 0.3f, 1, false);
    set_material(&scene->materials[2], "blue plate", 0.15f, 0.35f, 0.8f, 0, 0.9f, 0, false);

    /* Ground: 4 m x 4 m, 50 x 50 cells, facing +Y. */
    add_quad(&b, (double[3]){0, 0, 0}, (double[3]){0, 0, 2}, (double[3]){2, 0, 0}, 50, 50, 0);
    /* Knot: centre line radius up to 3 * 0.15 m in the XY plane, tube 7 cm. */
    add_knot(&b, (double[3]){0, 0.56, 0}, 0.15, 0.07, 240, 20, 1);
    /* Plate: 1.0 m wide, 0.8 m tall, 2 cm thick, behind and left, turned 35 degrees. */
    add_box(&b, (double[3]){-0.85, 0.4, -0.55}, (double[3]){0.5, 0.4, 0.01}, 35 * M_PI / 180, 16, 2);
    if (b.oom) {
        prt_scene_free(scene);
        return prt_fail(err, "default scene: out of memory");
    }
    prt_scene_update_bounds(scene);
    return true;
}
