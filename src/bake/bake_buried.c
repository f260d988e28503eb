/* Bake points buried inside closed geometry (bake.h "Buried points",
 * bake_internal.h).
 *
 * Interpenetrating parts (a spout pushed into a body, a handle's ends) leave
 * vertices inside another closed object: their rays all end on its inside,
 * so their transfer is dark, and every triangle that crosses the other
 * object's surface interpolates that darkness over its visible part. Before
 * pass 0 the probe pass finds them with probe rays, and the move pass moves
 * each to the nearest visible point of its edges (walking this file's
 * one-rings), where pass 0 bakes it. What has no visible neighbour to move
 * towards is filled after each pass: ring by ring, each such point takes
 * the mean of the neighbours already trusted (the dilation lightmap bakers
 * apply to texels inside geometry). */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_internal.h"

/* ---- Probe and move (the passes before pass 0) --------------------------- */

/* Back faces of single-sided materials hit by the rays of table `tab` from f. */
static int probe_backs(prt_bake_ctx *c, const prt_bake_frame *f, const prt_bake_samples *tab)
{
    int backs = 0;
    float dir[3];
    for (int k = 0; k < tab->count; k++) {
        prt_bake_frame_dir(f, tab, k, dir);
        prt_bake_hit rec;
        backs += prt_bake_trace_hit(c, f->origin, dir, &rec) == 2;
    }
    atomic_fetch_add_explicit(&c->rays, (uint64_t)tab->count, memory_order_relaxed);
    return backs;
}

/* Whether (origin, unit normal) lies inside closed geometry: a few rays
 * first, all PRT_BAKE_PROBE_RAYS where a third of those end on back faces
 * (`full`; the bisection of move_point, deciding only near a junction where
 * the answer flips from all to none, takes the few). */
static bool probe_buried(prt_bake_ctx *c, const float origin[3], const float n[3], uint32_t point, bool full)
{
    prt_bake_frame f;
    prt_bake_frame_init(&f, origin, n, c->seed ^ 0x9E3779B9u, point, 1);
    int few = probe_backs(c, &f, &c->buried.probe_few);
    if (!full)
        return 2 * few > PRT_BAKE_PROBE_FEW;
    if (3 * few < PRT_BAKE_PROBE_FEW)
        return false;
    return 2 * probe_backs(c, &f, &c->buried.probe) > PRT_BAKE_PROBE_RAYS;
}

void prt_bake_probe_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk)
{
    (void)ts;
    uint32_t first = chunk * PRT_BAKE_CHUNK;
    uint32_t end = first + PRT_BAKE_CHUNK < c->P ? first + PRT_BAKE_CHUNK : c->P;
    for (uint32_t p = first; p < end; p++) {
        const int32_t q = prt_bake_known(c, p);
        if (q >= 0) /* an earlier bake's point: its state as found there */
            c->buried.state[p] = c->reuse->record->state[q];
        else
            c->buried.state[p] = c->active[p] &&
                                 probe_buried(c, c->origin + 3 * (size_t)p, c->normal + 3 * (size_t)p, p, true);
    }
}

/* Searches the edges from buried point p to its visible neighbours for the
 * nearest point outside (bisection on the probe test, origins and normals
 * interpolated like the surface); out: origin, normal, 1 if found. */
static void move_point(prt_bake_ctx *c, uint32_t p, float out[7])
{
    const uint32_t v = c->point_vertex[p];
    const bool back = p >= c->V;
    const float *o0 = c->origin + 3 * (size_t)p, *n0 = c->normal + 3 * (size_t)p;
    float best = INFINITY;
    out[6] = 0;
    for (uint32_t e = c->buried.rings.start[v]; e < c->buried.rings.start[v + 1]; e++) {
        uint32_t u = c->buried.rings.next[e];
        bool seen = false;
        for (uint32_t e2 = c->buried.rings.start[v]; e2 < e && !seen; e2++)
            seen = c->buried.rings.next[e2] == u;
        int32_t q = back ? c->back_point[u] : (int32_t)u;
        if (seen || q < 0 || c->buried.state[q] || !c->active[q])
            continue;
        const float *o1 = c->origin + 3 * (size_t)q, *n1 = c->normal + 3 * (size_t)q;
        float lo = 0, hi = 1, o[3], n[3], ho[3], hn[3];
        memcpy(ho, o1, sizeof ho);
        memcpy(hn, n1, sizeof hn);
        for (int it = 0; it < PRT_BAKE_MOVE_STEPS; it++) {
            float t = 0.5f * (lo + hi);
            for (int k = 0; k < 3; k++) {
                o[k] = o0[k] + t * (o1[k] - o0[k]);
                n[k] = n0[k] + t * (n1[k] - n0[k]);
            }
            float l = prt_bake_len3(n);
            if (!(l > 1e-3f)) { /* opposite normals: no surface direction here */
                hi = t;
                continue;
            }
            for (int k = 0; k < 3; k++)
                n[k] /= l;
            if (probe_buried(c, o, n, p, false)) {
                lo = t;
            } else {
                hi = t;
                memcpy(ho, o, sizeof ho);
                memcpy(hn, n, sizeof hn);
            }
        }
        float d[3] = {ho[0] - o0[0], ho[1] - o0[1], ho[2] - o0[2]};
        float dist = prt_bake_len3(d);
        if (dist < best) {
            best = dist;
            memcpy(out, ho, sizeof ho);
            memcpy(out + 3, hn, sizeof hn);
            out[6] = 1;
        }
    }
}

void prt_bake_move_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk)
{
    (void)ts;
    uint32_t first = chunk * c->pass.per_chunk;
    uint32_t end = first + c->pass.per_chunk < c->buried.listed ? first + c->pass.per_chunk : c->buried.listed;
    for (uint32_t i = first; i < end; i++)
        move_point(c, c->buried.list[i], c->buried.moved + 7 * (size_t)i);
}

/* Before pass 0: probes every point, then moves each buried one (c->buried.moved
 * keeps the vertex's own origin and normal). */
bool prt_bake_find_buried(prt_bake_ctx *c, double *units)
{
    if (!c->trace)
        return true;
    const char *stage = c->progress.stage;
    c->progress.stage = "probe";
    prt_bake_run_pass(c, PRT_BAKE_PASS_PROBE, (c->P + PRT_BAKE_CHUNK - 1) / PRT_BAKE_CHUNK, units, 0);
    bool any = false;
    for (uint32_t p = 0; p < c->P && !any; p++)
        any = c->buried.state[p];
    c->progress.stage = stage;
    if (!any)
        return true; /* the usual case: no rings needed */
    if (!prt_bake_rings_build(&c->buried.rings, c->scene))
        return false;
    /* A vertex of no triangle is no part of any surface: nothing to move or fill. */
    /* Points known from an earlier bake keep their state (2: moved there,
     * its rows trusted) and are not moved again: only the others are listed. */
    for (uint32_t p = 0; p < c->P; p++) {
        uint32_t v = c->point_vertex[p];
        if (c->buried.rings.start[v + 1] == c->buried.rings.start[v])
            c->buried.state[p] = 0;
        if (!c->buried.state[p])
            continue;
        c->buried.count++;
        if (prt_bake_known(c, p) >= 0)
            c->buried.moved_count += c->buried.state[p] == 2;
        else
            c->buried.listed++;
    }
    if (!c->buried.listed)
        return true;
    c->buried.list = malloc(sizeof(uint32_t) * c->buried.listed);
    c->buried.moved = malloc(sizeof(float) * 7 * c->buried.listed);
    if (!c->buried.list || !c->buried.moved)
        return false;
    for (uint32_t p = 0, i = 0; p < c->P; p++)
        if (c->buried.state[p] && prt_bake_known(c, p) < 0)
            c->buried.list[i++] = p;
    c->progress.stage = "move buried";
    c->pass.per_chunk = 1;
    prt_bake_run_pass(c, PRT_BAKE_PASS_MOVE, c->buried.listed, units, 0);
    c->progress.stage = stage;
    for (uint32_t i = 0; i < c->buried.listed; i++) {
        float *m = c->buried.moved + 7 * (size_t)i;
        uint32_t p = c->buried.list[i];
        if (!(m[6] > 0))
            continue;
        for (int k = 0; k < 3; k++) { /* swap: c->buried.moved keeps the vertex's own */
            float o = c->origin[3 * (size_t)p + k], n = c->normal[3 * (size_t)p + k];
            c->origin[3 * (size_t)p + k] = m[k];
            c->normal[3 * (size_t)p + k] = m[3 + k];
            m[k] = o;
            m[3 + k] = n;
        }
        c->buried.state[p] = 2; /* moved: baked where it is seen from now on */
        c->buried.moved_count++;
    }
    return true;
}

static int by_point(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

const float *prt_bake_buried_home(const prt_bake_ctx *c, uint32_t p)
{
    const uint32_t *at = bsearch(&p, c->buried.list, c->buried.listed, sizeof p, by_point);
    return c->buried.moved + 7 * (size_t)(at - c->buried.list);
}

/* ---- One-rings and filling ----------------------------------------------- */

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

/* The rows of buried points in one array of the context (bake_internal.h). */
bool prt_bake_fill_buried_rows(prt_bake_ctx *c, float *data, size_t len, const int32_t *row,
                               bool both_sides)
{
    if (c->buried.count == c->buried.moved_count || !data)
        return true;
    if (!prt_bake_fill_buried(&c->buried.rings, c->buried.state, NULL, row, data, len))
        return false;
    return !both_sides || c->P == c->V ||
           prt_bake_fill_buried(&c->buried.rings, c->buried.state, c->back_point, row, data, len);
}
