/* Bake points: the vertices, plus the back side of every vertex of a
 * double-sided material (every policy: the camera may see either side), each with a unit normal and
 * a ray origin just off the surface (bake.h: eps (n + t) towards the
 * best-aligned adjacent triangle). Vertices of no triangle are left out
 * (zero transfer); a vertex without a usable normal takes its adjacent
 * face's. Also the per-vertex material data the passes read (glossy slot,
 * albedo) and the frame of each point's rays. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_internal.h"

bool prt_bake_materials_init(prt_bake_ctx *c, prt_error *err)
{
    const prt_scene *scene = c->scene;
    const uint32_t V = c->V;
    c->glossy_slot = malloc(sizeof(int32_t) * (V ? V : 1));
    c->albedo = malloc(sizeof(float) * 3 * (V ? V : 1));
    c->back_point = malloc(sizeof(int32_t) * (V ? V : 1));
    c->tri_double = malloc(scene->triangle_count ? scene->triangle_count : 1);
    if (!c->glossy_slot || !c->albedo || !c->back_point || !c->tri_double)
        return prt_fail(err, "bake: out of memory");
    uint32_t doubles = 0;
    for (uint32_t v = 0; v < V; v++) {
        uint32_t mi = scene->vertex_material ? scene->vertex_material[v] : 0;
        if (mi >= scene->material_count)
            return prt_fail(err, "bake: vertex %u has material %u of %u", v, mi, scene->material_count);
        const prt_material *m = &scene->materials[mi];
        c->glossy_slot[v] = prt_material_is_glossy(m) ? (int32_t)c->G++ : -1;
        const float *tex = NULL;
        if (m->texture >= 0) {
            if ((uint32_t)m->texture >= scene->texture_count)
                return prt_fail(err, "bake: material %u uses texture %d of %u", mi, m->texture,
                                scene->texture_count);
            tex = scene->textures[m->texture].average;
        }
        for (int k = 0; k < 3; k++)
            c->albedo[3 * v + k] = m->rho_d[k] * (scene->colors ? scene->colors[4 * v + k] : 1.0f) *
                                   (tex ? tex[k] : 1.0f);
        c->back_point[v] = m->double_sided ? (int32_t)(V + doubles++) : -1;
    }
    for (uint32_t t = 0; t < scene->triangle_count; t++) {
        uint32_t i0 = scene->indices[3 * t];
        uint32_t mi = (i0 < V && scene->vertex_material) ? scene->vertex_material[i0] : 0;
        c->tri_double[t] = mi < scene->material_count && scene->materials[mi].double_sided;
    }
    c->P = V + doubles;
    return true;
}

bool prt_bake_points_init(prt_bake_ctx *c, prt_error *err)
{
    const prt_scene *scene = c->scene;
    const uint32_t V = c->V;
    const uint32_t P = c->P;
    /* Per vertex: normal, best-aligned adjacent triangle, shortest edge. */
    c->origin = malloc(sizeof(float) * 3 * P);
    c->normal = malloc(sizeof(float) * 3 * P);
    c->active = calloc(P, 1);
    c->buried.state = calloc(P, 1);
    c->point_vertex = malloc(sizeof(uint32_t) * P);
    float *best = malloc(sizeof(float) * V);
    float *towards = calloc(3 * (size_t)V, sizeof(float));
    float *edge = malloc(sizeof(float) * V);
    float *fallback = calloc(3 * (size_t)V, sizeof(float));
    if (!c->origin || !c->normal || !c->active || !c->buried.state || !c->point_vertex || !best || !towards ||
        !edge || !fallback) {
        free(best);
        free(towards);
        free(edge);
        free(fallback);
        return prt_fail(err, "bake: out of memory for %u bake points", P);
    }
    const float *pos = c->dev.positions;
    for (uint32_t v = 0; v < V; v++) {
        const float *n = scene->normals + 3 * v;
        float l = prt_bake_len3(n);
        bool ok = isfinite(l) && l > 0.5f && l < 2.0f;
        for (int k = 0; k < 3; k++)
            c->normal[3 * v + k] = ok ? n[k] / l : 0.0f;
        c->active[v] = ok;
        best[v] = -2.0f;
        edge[v] = INFINITY;
    }
    for (uint32_t t = 0; t < scene->triangle_count; t++) {
        const uint32_t *tri = scene->indices + 3 * t;
        const float *a = pos + 3 * tri[0], *b = pos + 3 * tri[1], *q = pos + 3 * tri[2];
        float e1[3], e2[3], fn[3], cen[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = b[k] - a[k];
            e2[k] = q[k] - a[k];
            cen[k] = (a[k] + b[k] + q[k]) / 3.0f;
        }
        fn[0] = e1[1] * e2[2] - e1[2] * e2[1];
        fn[1] = e1[2] * e2[0] - e1[0] * e2[2];
        fn[2] = e1[0] * e2[1] - e1[1] * e2[0];
        float fl = prt_bake_len3(fn);
        if (!(fl > 0))
            continue;
        for (int k = 0; k < 3; k++)
            fn[k] /= fl;
        for (int corner = 0; corner < 3; corner++) {
            uint32_t v = tri[corner];
            const float *pv = pos + 3 * v, *pn = pos + 3 * tri[(corner + 1) % 3];
            float d[3] = {pn[0] - pv[0], pn[1] - pv[1], pn[2] - pv[2]};
            float el = prt_bake_len3(d);
            if (el > 0 && el < edge[v])
                edge[v] = el;
            const float *nv = c->normal + 3 * v;
            float score = c->active[v] ? fabsf(fn[0] * nv[0] + fn[1] * nv[1] + fn[2] * nv[2]) : 0.0f;
            if (score > best[v]) {
                best[v] = score;
                float to[3] = {cen[0] - pv[0], cen[1] - pv[1], cen[2] - pv[2]};
                float tl = prt_bake_len3(to);
                for (int k = 0; k < 3; k++) {
                    towards[3 * v + k] = tl > 0 ? to[k] / tl : 0.0f;
                    fallback[3 * v + k] = fn[k];
                }
            }
        }
    }
    /* A vertex of no triangle is no part of the surface and never drawn: it has no side
     * to offset its rays to, and its origin may lie on other faces (a box's corner shared
     * by two walls, every ray tying between them at t = 0, resolved differently by each
     * Embree kernel). Not baked: zero transfer. (A vertex of zero-area triangles only is
     * still baked, from its own normal.) */
    uint8_t *used = calloc(V ? V : 1, 1);
    if (!used) {
        free(best);
        free(towards);
        free(edge);
        free(fallback);
        return prt_fail(err, "bake: out of memory for %u bake points", P);
    }
    for (size_t i = 0; i < 3 * (size_t)scene->triangle_count; i++)
        used[scene->indices[i]] = 1;
    for (uint32_t v = 0; v < V; v++) {
        if (!used[v] && c->active[v]) {
            c->active[v] = 0;
            c->loose++;
        }
        if (!c->active[v] && best[v] > -2.0f) {
            /* No usable vertex normal: the adjacent face's (the loader repairs normals; this only
             * guards hand-built scenes). */
            for (int k = 0; k < 3; k++)
                c->normal[3 * v + k] = fallback[3 * v + k];
            c->active[v] = 1;
        }
        const float *pv = pos + 3 * v;
        float mag = fmaxf(fabsf(pv[0]), fmaxf(fabsf(pv[1]), fabsf(pv[2])));
        float eps = 1e-5f * c->dev.extent;
        if (isfinite(edge[v]))
            eps = fminf(eps, 1e-2f * edge[v]);
        eps += 32.0f * 1.1920929e-7f * mag;
        c->point_vertex[v] = v;
        for (int k = 0; k < 3; k++)
            c->origin[3 * v + k] = pv[k] + eps * (c->normal[3 * v + k] + towards[3 * v + k]);
        int32_t bp = c->back_point[v];
        if (bp >= 0) {
            c->point_vertex[bp] = v;
            c->active[bp] = c->active[v];
            for (int k = 0; k < 3; k++) {
                c->normal[3 * bp + k] = -c->normal[3 * v + k];
                c->origin[3 * bp + k] = pv[k] + eps * (-c->normal[3 * v + k] + towards[3 * v + k]);
            }
        }
    }
    free(used);
    free(best);
    free(towards);
    free(edge);
    free(fallback);
    return true;
}

void prt_bake_point_frame(const prt_bake_ctx *c, uint32_t p, prt_bake_frame *f)
{
    /* Glossy points sample uniformly (their matrices have no cosine factor):
     * the vertices of glossy materials, and with glossy-interreflected the
     * back sides of double-sided ones too. */
    int uniform = (p < c->V && c->glossy_slot[p] >= 0) || prt_bake_point_glossy(c, p) >= 0;
    prt_bake_frame_init(f, c->origin + 3 * (size_t)p, c->normal + 3 * (size_t)p, c->seed, p, uniform);
}
