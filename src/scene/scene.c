/* Scene helpers in plain C: material derivation (CONVENTIONS.md "Shading
 * model"), bounds, freeing, normal generation and repair. */
#include "scene/scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void prt_material_derive(prt_material *m)
{
    float metallic = m->metallic, spec = m->specular;
    for (int c = 0; c < 3; c++) {
        float base = m->base_color[c];
        m->k_s[c] = 0.04f * spec * (1 - metallic) + base * metallic;
        m->rho_d[c] = base * (1 - metallic) * (1 - 0.04f * spec);
    }
    /* alpha = roughness^2; s = 1 / (2 alpha^2) - 1/2, i.e. 1 / (2 r^4) - 1/2.
     * Roughness 0 would give an infinite exponent: clamp alpha so s stays
     * finite (s = 5e7 is a mirror at any SH order). */
    double alpha = (double)m->roughness * m->roughness;
    if (alpha < 1e-4)
        alpha = 1e-4;
    double s = 1.0 / (2 * alpha * alpha) - 0.5;
    m->phong_s = (float)(s > 0 ? s : 0);
}

bool prt_material_is_glossy(const prt_material *m)
{
    return m->k_s[0] > 0 || m->k_s[1] > 0 || m->k_s[2] > 0;
}

void prt_scene_update_bounds(prt_scene *scene)
{
    for (int k = 0; k < 3; k++) {
        scene->bounds_min[k] = scene->vertex_count ? INFINITY : 0;
        scene->bounds_max[k] = scene->vertex_count ? -INFINITY : 0;
    }
    for (uint32_t v = 0; v < scene->vertex_count; v++)
        for (int k = 0; k < 3; k++) {
            float x = scene->positions[3 * (size_t)v + k];
            if (x < scene->bounds_min[k])
                scene->bounds_min[k] = x;
            if (x > scene->bounds_max[k])
                scene->bounds_max[k] = x;
        }
}

void prt_scene_free(prt_scene *scene)
{
    if (!scene)
        return;
    free(scene->positions);
    free(scene->normals);
    free(scene->uvs);
    free(scene->colors);
    free(scene->indices);
    free(scene->vertex_material);
    free(scene->materials);
    if (scene->textures)
        for (uint32_t t = 0; t < scene->texture_count; t++)
            free(scene->textures[t].rgba);
    free(scene->textures);
    memset(scene, 0, sizeof *scene);
}

static void sub3(const float *a, const float *b, double out[3])
{
    for (int k = 0; k < 3; k++)
        out[k] = (double)a[k] - b[k];
}

static double len3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

void prt_mesh_generate_normals(const float *positions, uint32_t vertex_count,
                               const uint32_t *indices, uint32_t triangle_count,
                               float *normals)
{
    double *acc = calloc((size_t)vertex_count * 3 + 1, sizeof *acc);
    if (!acc) {
        memset(normals, 0, (size_t)vertex_count * 3 * sizeof *normals);
        return;
    }
    for (uint32_t t = 0; t < triangle_count; t++) {
        const uint32_t *tri = indices + 3 * (size_t)t;
        double e[3][3], fn[3];
        for (int k = 0; k < 3; k++)
            sub3(positions + 3 * (size_t)tri[(k + 1) % 3], positions + 3 * (size_t)tri[k], e[k]);
        fn[0] = e[0][1] * e[1][2] - e[0][2] * e[1][1];
        fn[1] = e[0][2] * e[1][0] - e[0][0] * e[1][2];
        fn[2] = e[0][0] * e[1][1] - e[0][1] * e[1][0];
        double fl = len3(fn);
        if (!(fl > 0) || !isfinite(fl))
            continue; /* degenerate: no direction to contribute */
        /* Angle weighting: independent of how a face is split into triangles. */
        for (int k = 0; k < 3; k++) {
            const double *a = e[k], *b = e[(k + 2) % 3]; /* edges leaving / entering vertex k */
            double la = len3(a), lb = len3(b);
            if (!(la > 0) || !(lb > 0))
                continue;
            double c = -(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (la * lb);
            double angle = acos(c < -1 ? -1 : c > 1 ? 1 : c);
            for (int j = 0; j < 3; j++)
                acc[3 * (size_t)tri[k] + j] += angle * fn[j] / fl;
        }
    }
    for (uint32_t v = 0; v < vertex_count; v++) {
        double *n = acc + 3 * (size_t)v;
        double l = len3(n);
        for (int j = 0; j < 3; j++)
            normals[3 * (size_t)v + j] = l > 0 && isfinite(l) ? (float)(n[j] / l) : 0.0f;
    }
    free(acc);
}

uint32_t prt_mesh_repair_normals(const float *positions, uint32_t vertex_count,
                                 const uint32_t *indices, uint32_t triangle_count,
                                 float *normals)
{
    uint32_t bad = 0;
    for (uint32_t v = 0; v < vertex_count; v++) {
        float *n = normals + 3 * (size_t)v;
        double l = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        if (l > 1e-20 && isfinite(l)) {
            if (fabs(l - 1) > 1e-6) /* keep already-unit normals bit for bit */
                for (int j = 0; j < 3; j++)
                    n[j] = (float)(n[j] / l);
        } else {
            n[0] = n[1] = n[2] = NAN; /* mark for replacement */
            bad++;
        }
    }
    if (!bad)
        return 0;
    float *gen = malloc((size_t)vertex_count * 3 * sizeof *gen + 1);
    if (gen)
        prt_mesh_generate_normals(positions, vertex_count, indices, triangle_count, gen);
    for (uint32_t v = 0; v < vertex_count; v++) {
        float *n = normals + 3 * (size_t)v;
        if (!isnan(n[0]))
            continue;
        const float *g = gen ? gen + 3 * (size_t)v : NULL;
        if (g && (g[0] != 0 || g[1] != 0 || g[2] != 0))
            memcpy(n, g, 3 * sizeof *n);
        else {
            n[0] = 0;
            n[1] = 1;
            n[2] = 0;
        }
    }
    free(gen);
    return bad;
}
