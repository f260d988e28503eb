/* Glossy-interreflected transfer (bake.h "Glossy interreflection"): the
 * light leaving a hit point q toward the gatherer is q's whole exit
 * radiance, its diffuse part (bake_bounce.c) plus its glossy part
 *   k_s sum_j f_j Y_j(R_q) c_j(q),  c(q) = M_q L,
 * with M_q q's transfer matrix of the previous bounce and R_q the reflection
 * of the gatherer's ray direction about q's normal: as a row of light
 * coefficients, sum_j f_j Y_j(R_q) M_q[j, :] per channel. M_q is
 * interpolated over the hit triangle from its corners' matrices (each
 * corner's row is formed, then weighted by the barycentrics, which is the
 * same linear interpolation), the normal from the corners' normals, as the
 * renderer shades the surface. Every glossy point, front and back side of
 * double-sided glossy materials, carries a matrix in every bounce. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_internal.h"
#include "sh/sh.h"

bool prt_bake_glossy_init(prt_bake_ctx *c, prt_error *err)
{
    if (!c->want_g)
        return true;
    const prt_scene *scene = c->scene;
    c->point_glossy = malloc(sizeof(int32_t) * (c->P ? c->P : 1));
    c->tri_glossy = malloc(sizeof(int32_t) * (scene->triangle_count ? scene->triangle_count : 1));
    c->phong_f = malloc(sizeof(float) * (size_t)c->order * (scene->material_count ? scene->material_count : 1));
    if (!c->point_glossy || !c->tri_glossy || !c->phong_f)
        return prt_fail(err, "bake: out of memory");
    uint32_t gp = c->G;
    for (uint32_t p = 0; p < c->P; p++)
        c->point_glossy[p] = -1;
    for (uint32_t v = 0; v < c->V; v++) {
        c->point_glossy[v] = c->glossy_slot[v];
        if (c->glossy_slot[v] >= 0 && c->back_point[v] >= 0)
            c->point_glossy[c->back_point[v]] = (int32_t)gp++;
    }
    c->GP = gp;
    for (uint32_t t = 0; t < scene->triangle_count; t++) {
        uint32_t i0 = scene->indices[3 * t];
        uint32_t mi = (i0 < c->V && scene->vertex_material) ? scene->vertex_material[i0] : 0;
        c->tri_glossy[t] =
            mi < scene->material_count && prt_material_is_glossy(&scene->materials[mi]) ? (int32_t)mi : -1;
    }
    for (uint32_t m = 0; m < scene->material_count; m++) {
        double f[PRT_BAKE_MAX_ORDER];
        prt_sh_kernel_phong(c->order, scene->materials[m].phong_s, f);
        for (int l = 0; l < c->order; l++)
            c->phong_f[(size_t)m * c->order + l] = (float)f[l];
    }
    return true;
}

void prt_bake_glossy_start(prt_bake_ctx *c)
{
    const size_t n2 = (size_t)c->n2, n2p = (size_t)c->n2p;
    for (uint32_t g = 0; g < c->GP; g++)
        for (int ch = 0; ch < 3; ch++)
            for (size_t j = 0; j < n2; j++)
                memcpy(c->g_prev + ((g * 3 + ch) * n2 + j) * n2p, c->g_direct + (g * n2 + j) * n2,
                       sizeof(float) * n2);
}

PRT_SIMD_CLONES void prt_bake_glossy_exit(const prt_bake_ctx *c, const prt_bake_hit *rec, const float d[3],
                                          float *eq)
{
    const uint32_t prim = rec->prim & ~PRT_BAKE_BACK_BIT;
    const int32_t mi = c->tri_glossy[prim];
    if (mi < 0)
        return;
    const bool back = rec->prim & PRT_BAKE_BACK_BIT;
    const uint32_t *tri = c->scene->indices + 3 * (size_t)prim;
    const float w1 = rec->b1 * (1.0f / 65535.0f), w2 = rec->b2 * (1.0f / 65535.0f);
    const float w[3] = {1.0f - w1 - w2, w1, w2};
    int32_t slot[3];
    float n[3] = {0, 0, 0};
    bool any = false;
    for (int corner = 0; corner < 3; corner++) {
        const uint32_t v = tri[corner];
        const int32_t pt = back ? c->back_point[v] : (int32_t)v;
        slot[corner] = pt >= 0 ? c->point_glossy[pt] : -1;
        any |= slot[corner] >= 0;
        if (pt >= 0)
            for (int k = 0; k < 3; k++)
                n[k] += w[corner] * c->normal[3 * (size_t)pt + k];
    }
    const float nl = prt_bake_len3(n);
    if (!any || !(nl > 0))
        return;
    /* R = d - 2 (n.d) n: the mirror direction of the ray about n (the same
     * for either side's normal). */
    const float nd = (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / (nl * nl);
    float r[3] = {d[0] - 2 * nd * n[0], d[1] - 2 * nd * n[1], d[2] - 2 * nd * n[2]};
    const float rl = prt_bake_len3(r);
    for (int k = 0; k < 3; k++)
        r[k] /= rl;
    float fy[PRT_BAKE_MAX_ORDER * PRT_BAKE_MAX_ORDER];
    prt_bake_sh_eval(&c->sh, r, fy);
    const float *f = c->phong_f + (size_t)mi * c->order;
    for (int l = 0; l < c->order; l++)
        for (int j = l * l; j < (l + 1) * (l + 1); j++)
            fy[j] *= f[l];
    const float *ks = c->scene->materials[mi].k_s;
    const int n2 = c->n2, nb = c->n2p / 8;
    for (int corner = 0; corner < 3; corner++) {
        if (slot[corner] < 0)
            continue;
        for (int ch = 0; ch < 3; ch++) {
            const float a = w[corner] * ks[ch];
            const v8f *m = (const v8f *)(c->g_prev + ((size_t)slot[corner] * 3 + ch) * n2 * c->n2p);
            v8f *o = (v8f *)(eq + (size_t)ch * c->n2p);
            for (int j = 0; j < n2; j++) {
                const float cj = a * fy[j];
                const v8f cv = {cj, cj, cj, cj, cj, cj, cj, cj};
                for (int kb = 0; kb < nb; kb++)
                    o[kb] += cv * m[(size_t)j * nb + kb];
            }
        }
    }
}
