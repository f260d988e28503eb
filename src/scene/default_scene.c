/* The bundled default scene (`prt scene`, data/default.glb), built
 * procedurally so that it is reproducible and small (about 8k vertices, 15k
 * triangles) yet shows what PRT is for:
 *   - a studio backdrop (floor curving up into a wall behind), finely
 *     tessellated because transfer lives at vertices (shadows are only as
 *     sharp as the vertex spacing, 6 cm here); the wall faces the default
 *     camera on +Z, so shadows and colour bleeding show;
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
        s->normals[3 * (size_t)v + k] = (float)(n[k] / l) + 0.0f; /* no -0 */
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

/* A studio backdrop ("cyclorama"): a floor from z = z_front back to z_cove,
 * a quarter-circle cove of radius rc rising into a vertical wall at
 * z = z_cove - rc up to y = top, half-width hw, spacing about h. Normals are
 * exact (up on the floor, towards the cove's axis, +Z on the wall), so the
 * default camera on +Z sees the wall face-on: shadows and colour bleeding
 * land where they show. */
static void add_backdrop(builder *b, double hw, double z_front, double z_cove, double rc, double top, double h,
                         uint32_t mat)
{
    int n1 = (int)ceil((z_front - z_cove) / h), n2 = (int)ceil(M_PI / 2 * rc / h), n3 = (int)ceil((top - rc) / h);
    int rows = n1 + n2 + n3 + 1, cols = (int)ceil(2 * hw / h) + 1;
    if (!reserve(b, (uint32_t)(rows * cols), (uint32_t)(2 * (rows - 1) * (cols - 1))))
        return;
    uint32_t first = b->s->vertex_count;
    for (int j = 0; j < rows; j++) {
        double y, z, ny, nz;
        if (j <= n1) {
            y = 0, z = z_front - (z_front - z_cove) * j / n1, ny = 1, nz = 0;
        } else if (j <= n1 + n2) {
            double th = M_PI / 2 * (j - n1) / n2;
            y = rc - rc * cos(th), z = z_cove - rc * sin(th), ny = cos(th), nz = sin(th);
        } else {
            y = rc + (top - rc) * (j - n1 - n2) / n3, z = z_cove - rc, ny = 0, nz = 1;
        }
        for (int i = 0; i < cols; i++) {
            double p[3] = {-hw + 2 * hw * i / (cols - 1), y, z}, n[3] = {0, ny, nz};
            add_vertex(b, p, n, mat);
        }
    }
    for (int j = 0; j + 1 < rows; j++)
        for (int i = 0; i + 1 < cols; i++) {
            /* +x then along the profile: counter-clockwise seen from the normal side */
            uint32_t q = first + (uint32_t)(j * cols + i), r = q + 1, s = q + (uint32_t)cols, t = s + 1;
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

static void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize3(double v[3])
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; k++)
        v[k] /= l;
}

static void knot_tangent(double t, double scale, double out[3])
{
    double a[3], z[3], h = 1e-5;
    knot_point(t - h, scale, a);
    knot_point(t + h, scale, z);
    for (int k = 0; k < 3; k++)
        out[k] = z[k] - a[k];
    normalize3(out);
}

/* A tube of radius rt around the knot, segs x sides cells, wrapped in both
 * directions (no seam vertices). Normals are exact: surface point minus
 * centre line point. The frames are rotation-minimising (double reflection,
 * Wang et al. 2008) with the closing twist spread evenly, so consecutive
 * rings line up and the quads stay nearly rectangular. */
static void add_knot(builder *b, const double centre[3], double scale, double rt, int segs, int sides, uint32_t mat)
{
    if (!reserve(b, (uint32_t)(segs * sides), (uint32_t)(2 * segs * sides)))
        return;
    double (*fr)[2][3] = malloc(sizeof *fr * (size_t)(segs + 1));
    if (!fr) {
        b->oom = true;
        return;
    }
    double t0[3], tn[3];
    knot_tangent(0, scale, t0);
    double ref[3] = {0, 0, 1}, d = t0[2]; /* any vector not along the tangent */
    for (int k = 0; k < 3; k++)
        fr[0][0][k] = ref[k] - d * t0[k];
    normalize3(fr[0][0]);
    cross3(t0, fr[0][0], fr[0][1]);
    double tprev[3] = {t0[0], t0[1], t0[2]};
    for (int i = 1; i <= segs; i++) {
        double ti = 2 * M_PI * i / segs, pa[3], pb[3], v1[3], r[3], tl[3], v2[3];
        knot_point(2 * M_PI * (i - 1) / segs, scale, pa);
        knot_point(ti, scale, pb);
        knot_tangent(ti, scale, tn);
        for (int k = 0; k < 3; k++)
            v1[k] = pb[k] - pa[k];
        double c1 = v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2];
        double dr = 2 * (v1[0] * fr[i - 1][0][0] + v1[1] * fr[i - 1][0][1] + v1[2] * fr[i - 1][0][2]) / c1;
        double dt = 2 * (v1[0] * tprev[0] + v1[1] * tprev[1] + v1[2] * tprev[2]) / c1;
        for (int k = 0; k < 3; k++) {
            r[k] = fr[i - 1][0][k] - dr * v1[k];
            tl[k] = tprev[k] - dt * v1[k];
            v2[k] = tn[k] - tl[k];
        }
        double c2 = v2[0] * v2[0] + v2[1] * v2[1] + v2[2] * v2[2];
        double d2 = c2 > 0 ? 2 * (v2[0] * r[0] + v2[1] * r[1] + v2[2] * r[2]) / c2 : 0;
        for (int k = 0; k < 3; k++)
            fr[i][0][k] = r[k] - d2 * v2[k];
        normalize3(fr[i][0]);
        cross3(tn, fr[i][0], fr[i][1]);
        memcpy(tprev, tn, sizeof tprev);
    }
    /* Twist left after a full loop: the angle from frame 0 to frame segs. */
    double twist = atan2(fr[segs][0][0] * fr[0][1][0] + fr[segs][0][1] * fr[0][1][1] + fr[segs][0][2] * fr[0][1][2],
                         fr[segs][0][0] * fr[0][0][0] + fr[segs][0][1] * fr[0][0][1] + fr[segs][0][2] * fr[0][0][2]);
    uint32_t first = b->s->vertex_count;
    for (int i = 0; i < segs; i++) {
        double c[3];
        knot_point(2 * M_PI * i / segs, scale, c);
        double undo = -twist * i / segs;
        for (int j = 0; j < sides; j++) {
            double phi = 2 * M_PI * j / sides + undo, dir[3], p[3];
            for (int k = 0; k < 3; k++) {
                dir[k] = cos(phi) * fr[i][0][k] + sin(phi) * fr[i][1][k];
                p[k] = centre[k] + c[k] + rt * dir[k];
            }
            add_vertex(b, p, dir, mat);
        }
    }
    free(fr);
    for (int i = 0; i < segs; i++)
        for (int j = 0; j < sides; j++) {
            int i1 = (i + 1) % segs, j1 = (j + 1) % sides;
            uint32_t q = first + (uint32_t)(i * sides + j), r = first + (uint32_t)(i1 * sides + j);
            uint32_t s = first + (uint32_t)(i * sides + j1), t = first + (uint32_t)(i1 * sides + j1);
            /* (around, tangent) order is counter-clockwise seen from
             * outside: in the right-handed frame (tangent, u, v), around x
             * tangent = v x tangent = u points away from the centre line. */
            add_triangle(b, q, t, r);
            add_triangle(b, q, s, t);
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
    /* specular 0: pure Lambertian (no glossy transfer for the big backdrop). */
    set_material(&scene->materials[0], "backdrop", 0.8f, 0.8f, 0.8f, 0, 1, 0, false);
    set_material(&scene->materials[1], "glossy red knot", 0.8f, 0.12f, 0.08f, 0, 0.3f, 1, false);
    set_material(&scene->materials[2], "blue plate", 0.15f, 0.35f, 0.8f, 0, 0.9f, 0, false);

    /* Backdrop: 2.4 m wide, floor 1.6 m deep, cove radius 0.5 m, wall up to 1.6 m, 6 cm cells. */
    add_backdrop(&b, 1.2, 1.0, -0.6, 0.5, 1.6, 0.06, 0);
    /* Knot: centre line radius up to 3 * 0.15 m in the XY plane, tube 7 cm. */
    add_knot(&b, (double[3]){0.1, 0.56, 0}, 0.15, 0.07, 240, 20, 1);
    /* Plate: 0.7 m wide, 0.8 m tall, 2 cm thick, left of the knot, its broad
     * face turned 45 degrees towards the knot and the camera, 1 cm above the
     * floor (no face coplanar with it). */
    add_box(&b, (double[3]){-0.8, 0.41, -0.1}, (double[3]){0.35, 0.4, 0.01}, 45 * M_PI / 180, 16, 2);
    if (b.oom) {
        prt_scene_free(scene);
        return prt_fail(err, "default scene: out of memory");
    }
    prt_scene_update_bounds(scene);
    return true;
}
