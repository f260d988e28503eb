/* Bake points buried inside closed geometry: the mesh side (bake_internal.h,
 * bake.h "Buried points").
 *
 * Interpenetrating parts (a spout pushed into a body, a handle's ends) leave
 * vertices inside another closed object: their rays all end on its inside,
 * so their transfer is dark, and every triangle that crosses the other
 * object's surface interpolates that darkness over its visible part. bake.c
 * finds them with probe rays and bakes each at the nearest visible point of
 * its edges, walking this file's one-rings. What has no visible neighbour to
 * move towards is filled here: ring by ring, each such point takes the mean
 * of the neighbours already trusted (the dilation lightmap bakers apply to
 * texels inside geometry). */
#include <stdlib.h>
#include <string.h>

#include "bake/bake_internal.h"

bool prt_bake_rings_build(prt_bake_rings *r, const prt_scene *scene)
{
    memset(r, 0, sizeof *r);
    const uint32_t V = scene->vertex_count, T = scene->triangle_count;
    r->vertex_count = V;
    r->start = calloc((size_t)V + 1, sizeof(uint32_t));
    r->next = malloc(sizeof(uint32_t) * 6 * (size_t)(T ? T : 1));
    if (!r->start || !r->next) {
        prt_bake_rings_free(r);
        return false;
    }
    /* Each triangle links each corner to the other two (duplicates from
     * shared edges stay: they weigh a neighbour by its shared triangles). */
    for (uint32_t t = 0; t < T; t++)
        for (int k = 0; k < 3; k++)
            r->start[scene->indices[3 * (size_t)t + k] + 1] += 2;
    for (uint32_t v = 0; v < V; v++)
        r->start[v + 1] += r->start[v];
    uint32_t *fill = malloc(sizeof(uint32_t) * (V ? V : 1));
    if (!fill) {
        prt_bake_rings_free(r);
        return false;
    }
    memcpy(fill, r->start, sizeof(uint32_t) * V);
    for (uint32_t t = 0; t < T; t++) {
        const uint32_t *tri = scene->indices + 3 * (size_t)t;
        for (int k = 0; k < 3; k++) {
            uint32_t v = tri[k];
            r->next[fill[v]++] = tri[(k + 1) % 3];
            r->next[fill[v]++] = tri[(k + 2) % 3];
        }
    }
    free(fill);
    return true;
}

void prt_bake_rings_free(prt_bake_rings *r)
{
    free(r->start);
    free(r->next);
    memset(r, 0, sizeof *r);
}

bool prt_bake_fill_buried(const prt_bake_rings *r, const uint8_t *buried, const int32_t *side,
                          const int32_t *row, float *data, size_t len)
{
    const uint32_t V = r->vertex_count;
    /* known[v]: vertex v's point on this side has a trusted row (2: filled in
     * the current ring, trusted from the next one, so the order of the
     * vertices never matters). */
    uint8_t *known = malloc(V ? V : 1);
    uint32_t *pending = malloc(sizeof(uint32_t) * (V ? V : 1));
    if (!known || !pending) {
        free(known);
        free(pending);
        return false;
    }
    uint32_t npending = 0;
    for (uint32_t v = 0; v < V; v++) {
        int32_t p = side ? side[v] : (int32_t)v;
        int32_t rw = p < 0 ? -1 : row ? row[p] : p;
        known[v] = rw >= 0 && buried[p] != 1;
        if (rw >= 0 && buried[p] == 1)
            pending[npending++] = v;
    }
    while (npending) {
        uint32_t left = 0;
        for (uint32_t i = 0; i < npending; i++) {
            uint32_t v = pending[i];
            int32_t p = side ? side[v] : (int32_t)v;
            float *dst = data + (size_t)(row ? row[p] : p) * len;
            uint32_t count = 0;
            for (uint32_t e = r->start[v]; e < r->start[v + 1]; e++) {
                uint32_t q = r->next[e];
                if (known[q] != 1)
                    continue;
                int32_t pq = side ? side[q] : (int32_t)q;
                const float *src = data + (size_t)(row ? row[pq] : pq) * len;
                if (count == 0)
                    memcpy(dst, src, sizeof(float) * len);
                else
                    for (size_t k = 0; k < len; k++)
                        dst[k] += src[k];
                count++;
            }
            if (count) {
                float inv = 1.0f / (float)count;
                for (size_t k = 0; k < len; k++)
                    dst[k] *= inv;
                known[v] = 2;
            } else {
                pending[left++] = v;
            }
        }
        if (left == npending)
            break; /* a buried part with no visible neighbour: left as baked */
        for (uint32_t v = 0; v < V; v++)
            if (known[v] == 2)
                known[v] = 1;
        npending = left;
    }
    free(known);
    free(pending);
    return true;
}
