/* Midpoint subdivision of the scene's mesh (scene.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "scene/scene.h"
#include "scene/subdivide_internal.h"

/* Edge (a, b), a < b, -> its midpoint vertex: open addressing on a table of
 * a power-of-two size at least twice the edge count. */
typedef struct edge_map {
    uint64_t *keys; /* (a << 32 | b) + 1; 0 = empty */
    uint32_t *values;
    uint64_t mask;
} edge_map;

static uint64_t hash_key(uint64_t k)
{
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    return k;
}

/* Returns the slot of edge (a, b): found (*hit) or where it goes. */
static uint64_t edge_slot(const edge_map *m, uint32_t a, uint32_t b, bool *hit)
{
    uint64_t key = ((uint64_t)(a < b ? a : b) << 32 | (a < b ? b : a)) + 1;
    for (uint64_t i = hash_key(key) & m->mask;; i = (i + 1) & m->mask) {
        if (m->keys[i] == key || m->keys[i] == 0) {
            *hit = m->keys[i] == key;
            m->keys[i] = key;
            return i;
        }
    }
}

static void mix(float *arr, int n, uint32_t out, uint32_t a, uint32_t b)
{
    for (int k = 0; k < n; k++)
        arr[(size_t)n * out + k] = 0.5f * (arr[(size_t)n * a + k] + arr[(size_t)n * b + k]);
}

static bool grow(void **p, size_t bytes)
{
    void *q = realloc(*p, bytes);
    if (!q)
        return false;
    *p = q;
    return true;
}

bool prt_scene_subdivide_once(prt_scene *s, uint32_t **parents, prt_error *err)
{
    uint64_t nt = s->triangle_count, edges_max = 3 * nt;
    if (4 * nt > UINT32_MAX / 3 || s->vertex_count + edges_max > UINT32_MAX)
        return prt_fail(err, "subdivision: %llu triangles would exceed the mesh's 32-bit indices",
                        (unsigned long long)(4 * nt));
    uint64_t size = 16;
    while (size < 2 * edges_max)
        size *= 2;
    edge_map m = {calloc(size, sizeof *m.keys), malloc(size * sizeof *m.values), size - 1};
    uint32_t nv_max = (uint32_t)(s->vertex_count + edges_max);
    uint32_t *tris = malloc(sizeof *tris * 12 * nt);
    uint32_t *par = parents ? malloc(sizeof *par * 2 * (edges_max ? edges_max : 1)) : NULL;
    bool ok = m.keys && m.values && tris && (!parents || par) &&
              grow((void **)&s->positions, sizeof(float) * 3 * nv_max) &&
              grow((void **)&s->normals, sizeof(float) * 3 * nv_max) &&
              (!s->uvs || grow((void **)&s->uvs, sizeof(float) * 2 * nv_max)) &&
              (!s->colors || grow((void **)&s->colors, sizeof(float) * 4 * nv_max)) &&
              grow((void **)&s->vertex_material, sizeof(uint32_t) * nv_max);
    if (!ok) {
        free(m.keys);
        free(m.values);
        free(tris);
        free(par);
        return prt_fail(err, "out of memory subdividing %llu triangles", (unsigned long long)nt);
    }
    uint32_t nv = s->vertex_count;
    for (uint64_t t = 0; t < nt; t++) {
        const uint32_t *c = &s->indices[3 * t];
        uint32_t mid[3];
        for (int e = 0; e < 3; e++) {
            uint32_t a = c[e], b = c[(e + 1) % 3];
            bool hit;
            uint64_t slot = edge_slot(&m, a, b, &hit);
            if (!hit) {
                m.values[slot] = nv;
                mix(s->positions, 3, nv, a, b);
                mix(s->normals, 3, nv, a, b);
                float *n = &s->normals[3 * (size_t)nv];
                /* The direction the renderer interpolates at the midpoint. */
                float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                for (int k = 0; k < 3 && len > 0; k++)
                    n[k] /= len;
                if (s->uvs)
                    mix(s->uvs, 2, nv, a, b);
                if (s->colors)
                    mix(s->colors, 4, nv, a, b);
                s->vertex_material[nv] = s->vertex_material[a]; /* one material per vertex */
                if (par) {
                    par[2 * (nv - s->vertex_count)] = a;
                    par[2 * (nv - s->vertex_count) + 1] = b;
                }
                nv++;
            }
            mid[e] = m.values[slot];
        }
        /* Corners keep their winding: (c0 m01 m20), (m01 c1 m12), (m20 m12 c2), (m01 m12 m20). */
        const uint32_t q[12] = {c[0], mid[0], mid[2], mid[0], c[1], mid[1], mid[2], mid[1], c[2],
                                mid[0], mid[1], mid[2]};
        memcpy(&tris[12 * t], q, sizeof q);
    }
    free(m.keys);
    free(m.values);
    free(s->indices);
    s->indices = tris;
    s->vertex_count = nv;
    s->triangle_count = (uint32_t)(4 * nt);
    if (parents)
        *parents = par;
    return true;
}

bool prt_scene_subdivide(prt_scene *s, int levels, prt_error *err)
{
    for (int i = 0; i < levels; i++)
        if (!prt_scene_subdivide_once(s, NULL, err))
            return false;
    return true;
}
