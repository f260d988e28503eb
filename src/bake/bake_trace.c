/* Pass 0: every bake point casts its S rays once, for the unshadowed and
 * shadowed transfer (diffuse vectors and glossy matrices) and, for
 * interreflection, the direct part every bounce adds to. With
 * interreflection it records the reflecting hits of each chunk of points
 * (prt_bake_chunk_hits) within the hit budget, for the bounce passes; a
 * chunk past the budget is traced again there. Also the ray casts every
 * pass uses (closest hit with the hit record, occlusion). */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "bake/bake_internal.h"

/* ---- Rays ---------------------------------------------------------------- */

void prt_bake_ray_init(struct RTCRay *r, const float o[3], const float d[3])
{
    r->org_x = o[0];
    r->org_y = o[1];
    r->org_z = o[2];
    r->tnear = 0.0f;
    r->dir_x = d[0];
    r->dir_y = d[1];
    r->dir_z = d[2];
    r->time = 0.0f;
    r->tfar = INFINITY;
    r->mask = 0xFFFFFFFFu;
    r->id = 0;
    r->flags = 0;
}

/* The answer of prt_bake_trace_hit for a ray of direction d that hit
 * triangle prim at Embree's barycentrics (u, v), with Embree's geometric
 * normal ng of the triangle (its own cross product of the edges: reading the
 * triangle's corners again was 4-6% of an interreflected bake, cache misses
 * at random triangles). */
static int classify_hit(const prt_bake_ctx *c, const float d[3], const float ng[3], uint32_t prim, float u,
                        float v, prt_bake_hit *rec)
{
    bool back = ng[0] * d[0] + ng[1] * d[1] + ng[2] * d[2] > 0;
    if (back && !c->tri_double[prim])
        return 2;
    /* fminf(fmaxf(u, 0), 1) without libm's calls (they were not inlined):
     * the same value, a NaN included (0); a zero's sign rounds away below. */
    u = u > 0.0f ? u : 0.0f;
    u = u < 1.0f ? u : 1.0f;
    v = v > 0.0f ? v : 0.0f;
    v = v < 1.0f ? v : 1.0f;
    rec->prim = prim | (back ? PRT_BAKE_BACK_BIT : 0);
    rec->b1 = (uint16_t)(u * 65535.0f + 0.5f);
    rec->b2 = (uint16_t)(v * 65535.0f + 0.5f);
    return 1;
}

/* Closest hit, returning 0, 1 or 2 (bake_internal.h). */
int prt_bake_trace_hit(prt_bake_ctx *c, const float o[3], const float d[3], prt_bake_hit *rec)
{
    struct RTCIntersectContext ictx;
    rtcInitIntersectContext(&ictx);
    struct RTCRayHit rh;
    prt_bake_ray_init(&rh.ray, o, d);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(c->dev.scene, &ictx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return 0;
    const float ng[3] = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
    return classify_hit(c, d, ng, rh.hit.primID, rh.hit.u, rh.hit.v, rec);
}

bool prt_bake_trace_occluded(prt_bake_ctx *c, const float o[3], const float d[3])
{
    struct RTCIntersectContext ictx;
    rtcInitIntersectContext(&ictx);
    struct RTCRay r;
    prt_bake_ray_init(&r, o, d);
    rtcOccluded1(c->dev.scene, &ictx, &r);
    return r.tfar < 0.0f;
}

/* ---- Packets ------------------------------------------------------------- */

/* One packet of W rays (RTCRayW / RTCRayHitW, rtcOccludedW / rtcIntersectW):
 * rays r0 .. r0 + m - 1 of the batch in lanes 0 .. m - 1, the other lanes
 * invalid (copies of ray r0). A full packet's directions are copied as
 * whole rows, the constant fields filled by loops the compiler vectorises
 * (the lane-by-lane gather was most of this setup's time, perf). */
#define PACKET_SETUP(q, W)                                                          \
    int valid[W] __attribute__((aligned(4 * W)));                                   \
    for (int l = 0; l < W; l++) {                                                   \
        valid[l] = l < m ? -1 : 0;                                                  \
        q.org_x[l] = o[0];                                                          \
        q.org_y[l] = o[1];                                                          \
        q.org_z[l] = o[2];                                                          \
        q.tnear[l] = 0.0f;                                                          \
        q.time[l] = 0.0f;                                                           \
        q.tfar[l] = INFINITY;                                                       \
        q.mask[l] = 0xFFFFFFFFu;                                                    \
        q.id[l] = 0;                                                                \
        q.flags[l] = 0;                                                             \
    }                                                                               \
    if (m == W) {                                                                   \
        memcpy(q.dir_x, x + r0, sizeof q.dir_x);                                    \
        memcpy(q.dir_y, y + r0, sizeof q.dir_y);                                    \
        memcpy(q.dir_z, z + r0, sizeof q.dir_z);                                    \
    } else                                                                          \
        for (int l = 0; l < W; l++) {                                               \
            const int r = r0 + (l < m ? l : 0);                                     \
            q.dir_x[l] = x[r];                                                      \
            q.dir_y[l] = y[r];                                                      \
            q.dir_z[l] = z[r];                                                      \
        }

#define OCCLUDED_PACKET(W)                                                                              \
    static void occluded##W(prt_bake_ctx *c, struct RTCIntersectContext *ictx, const float o[3], int r0, \
                            int m, const float *x, const float *y, const float *z, uint8_t *blocked)     \
    {                                                                                                    \
        struct RTCRay##W q __attribute__((aligned(4 * W)));                                             \
        PACKET_SETUP(q, W)                                                                               \
        rtcOccluded##W(valid, c->dev.scene, ictx, &q);                                                   \
        for (int l = 0; l < m; l++)                                                                      \
            blocked[r0 + l] = q.tfar[l] < 0.0f;                                                          \
    }

#define HIT_PACKET(W)                                                                                       \
    static void hit##W(prt_bake_ctx *c, struct RTCIntersectContext *ictx, const float o[3], int r0, int m,  \
                       const float *x, const float *y, const float *z, uint8_t *h, prt_bake_hit *rec)      \
    {                                                                                                       \
        struct RTCRayHit##W q __attribute__((aligned(4 * W)));                                             \
        PACKET_SETUP(q.ray, W)                                                                              \
        for (int l = 0; l < W; l++) {                                                                       \
            q.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;                                                      \
            q.hit.primID[l] = RTC_INVALID_GEOMETRY_ID;                                                      \
        }                                                                                                   \
        rtcIntersect##W(valid, c->dev.scene, ictx, &q);                                                     \
        for (int l = 0; l < m; l++) {                                                                       \
            const int r = r0 + l;                                                                           \
            const float d[3] = {x[r], y[r], z[r]};                                                          \
            const float ng[3] = {q.hit.Ng_x[l], q.hit.Ng_y[l], q.hit.Ng_z[l]};                              \
            h[r] = q.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID                                               \
                       ? 0                                                                                  \
                       : (uint8_t)classify_hit(c, d, ng, q.hit.primID[l], q.hit.u[l], q.hit.v[l], &rec[r]);\
        }                                                                                                   \
    }

OCCLUDED_PACKET(4)
OCCLUDED_PACKET(8)
OCCLUDED_PACKET(16)
HIT_PACKET(4)
HIT_PACKET(8)
HIT_PACKET(16)

void prt_bake_occluded_batch(prt_bake_ctx *c, const float o[3], int n, const float *x, const float *y,
                             const float *z, uint8_t *blocked)
{
    const int w = c->dev.packet;
    struct RTCIntersectContext ictx;
    rtcInitIntersectContext(&ictx);
    if (w == 1) { /* the one-ray loop, the ray set up once */
        struct RTCRay ray;
        const float up[3] = {0.0f, 0.0f, 1.0f}; /* every direction is set below */
        prt_bake_ray_init(&ray, o, up);
        for (int r = 0; r < n; r++) {
            ray.dir_x = x[r];
            ray.dir_y = y[r];
            ray.dir_z = z[r];
            ray.tfar = INFINITY;
            rtcOccluded1(c->dev.scene, &ictx, &ray);
            blocked[r] = ray.tfar < 0.0f;
        }
        return;
    }
    for (int r0 = 0; r0 < n; r0 += w) {
        const int m = n - r0 < w ? n - r0 : w;
        if (w == 16)
            occluded16(c, &ictx, o, r0, m, x, y, z, blocked);
        else if (w == 8)
            occluded8(c, &ictx, o, r0, m, x, y, z, blocked);
        else
            occluded4(c, &ictx, o, r0, m, x, y, z, blocked);
    }
}

void prt_bake_hit_batch(prt_bake_ctx *c, const float o[3], int n, const float *x, const float *y, const float *z,
                        uint8_t *h, prt_bake_hit *rec)
{
    const int w = c->dev.packet;
    if (w == 1) {
        for (int r = 0; r < n; r++) {
            const float d[3] = {x[r], y[r], z[r]};
            h[r] = (uint8_t)prt_bake_trace_hit(c, o, d, &rec[r]);
        }
        return;
    }
    struct RTCIntersectContext ictx;
    rtcInitIntersectContext(&ictx);
    for (int r0 = 0; r0 < n; r0 += w) {
        const int m = n - r0 < w ? n - r0 : w;
        if (w == 16)
            hit16(c, &ictx, o, r0, m, x, y, z, h, rec);
        else if (w == 8)
            hit8(c, &ictx, o, r0, m, x, y, z, h, rec);
        else
            hit4(c, &ictx, o, r0, m, x, y, z, h, rec);
    }
}

/* ---- Pass 0 -------------------------------------------------------------- */

/* The output matrices are written once and read after the bake: streaming
 * stores skip the read of each cold line. This copy stays 3-4% of a glossy
 * bake on the development VM (perf): what is left are the first-touch page
 * faults and TLB misses of the output. */
static inline void store_float(float *dst, float v)
{
#if defined(__SSE2__)
    int bits;
    memcpy(&bits, &v, sizeof bits);
    _mm_stream_si32((int *)dst, bits);
#else
    *dst = v;
#endif
}

static void store_glossy(const prt_bake_ctx *c, const float *acc, float scale, float *out)
{
    const int n2 = c->n2, n2p = c->n2p;
    for (int j = 0; j < n2; j++)
        for (int k = 0; k < n2; k++)
            store_float(out + j * n2 + k, scale * (k >= j ? acc[j * n2p + k] : acc[k * n2p + j]));
}

/* The directions of samples s0 .. s0 + n - 1 of frame f, their weights. */
typedef struct ray_batch {
    int n;
    float x[PRT_BAKE_BATCH], y[PRT_BAKE_BATCH], z[PRT_BAKE_BATCH], w[PRT_BAKE_BATCH];
} ray_batch;

static void batch_dirs(const prt_bake_frame *f, const prt_bake_samples *tab, int s0, int n, ray_batch *b)
{
    b->n = n;
    prt_bake_frame_dirs(f, tab, s0, n, b->x, b->y, b->z, b->w);
}

/* A point's unblocked rays not yet summed: a batch's are carried over to
 * the next until PRT_BAKE_BATCH are there, so that the SH values and glossy
 * sums run on full batches (a batch's unblocked rays are rarely a multiple
 * of 8; its last group of SH lanes was partly idle and stored lane by lane).
 * The sums add the rays in the same order whatever the batches, so the
 * bits are the same (bake_kernels.c). Their SH rows are rows of ts->y2. */
typedef struct open_rays {
    int n;
    float x[2 * PRT_BAKE_BATCH], y[2 * PRT_BAKE_BATCH], z[2 * PRT_BAKE_BATCH], w[2 * PRT_BAKE_BATCH];
} open_rays;

/* The shadowed sums of the first n rays of o (their SH rows in ts->y2 with
 * the unshadowed sums, else evaluated here); the rest move to the front. */
static void sum_open(const prt_bake_ctx *c, prt_bake_thread *ts, open_rays *o, int n, bool want_u, bool glossy)
{
    const int n2p = c->n2p;
    if (!want_u) /* blocked rays need no SH values */
        prt_bake_sh_eval_batch(&c->sh, n, o->x, o->y, o->z, ts->y2, n2p);
    prt_bake_accumulate(ts->acc_s, n2p, ts->y2, o->w, n);
    if (glossy)
        prt_bake_rank_upper(ts->gm_s, c->n2, n2p, ts->y2, n);
    const int rest = o->n - n;
    memmove(o->x, o->x + n, sizeof(float) * rest);
    memmove(o->y, o->y + n, sizeof(float) * rest);
    memmove(o->z, o->z + n, sizeof(float) * rest);
    memmove(o->w, o->w + n, sizeof(float) * rest);
    if (want_u)
        memmove(ts->y2, ts->y2 + (size_t)n * n2p, sizeof(float) * rest * n2p);
    o->n = rest;
}

/* The unshadowed sums of batch b (SH values in ts->y). */
static void accumulate_unshadowed(const prt_bake_ctx *c, prt_bake_thread *ts, const ray_batch *b, bool glossy)
{
    prt_bake_accumulate(ts->acc_u, c->n2p, ts->y, b->w, b->n);
    if (glossy)
        prt_bake_rank_upper(ts->gm_u, c->n2, c->n2p, ts->y, b->n);
}

/* The unshadowed sums of moved point p from its vertex's own origin and
 * normal (kept in c->buried.moved by prt_bake_find_buried). */
static void unshadowed_at_vertex(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t p, bool glossy)
{
    const float *home = prt_bake_buried_home(c, p);
    prt_bake_frame f;
    int uniform = p < c->V && c->glossy_slot[p] >= 0;
    prt_bake_frame_init(&f, home, home + 3, c->seed, p, uniform);
    ray_batch b;
    for (int s0 = 0; s0 < c->S; s0 += PRT_BAKE_BATCH) {
        batch_dirs(&f, &c->tab, s0, c->S - s0 < PRT_BAKE_BATCH ? c->S - s0 : PRT_BAKE_BATCH, &b);
        prt_bake_sh_eval_batch(&c->sh, b.n, b.x, b.y, b.z, ts->y, c->n2p);
        accumulate_unshadowed(c, ts, &b, glossy);
    }
}

/* Records hit rec of sample s in the chunk being traced. */
static void record_hit(prt_bake_thread *ts, uint64_t *mask, int s, const prt_bake_hit *rec)
{
    if (ts->tmp_failed)
        return;
    if (ts->tmp_n == ts->tmp_cap) {
        size_t cap = ts->tmp_cap ? 2 * ts->tmp_cap : 4096;
        prt_bake_hit *nr = realloc(ts->tmp_recs, cap * sizeof(prt_bake_hit));
        if (!nr) {
            ts->tmp_failed = 1; /* this chunk's bounces re-trace */
            return;
        }
        ts->tmp_recs = nr;
        ts->tmp_cap = cap;
    }
    ts->tmp_recs[ts->tmp_n++] = *rec;
    mask[s >> 6] |= 1ull << (s & 63);
}

static void trace_point(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t p, uint32_t li)
{
    const int n2 = c->n2, n2p = c->n2p, S = c->S;
    const bool record = c->want_i || c->want_g;
    uint64_t *mask = ts->tmp_mask + (size_t)li * c->hits.mask_words;
    memset(mask, 0, sizeof(uint64_t) * c->hits.mask_words);
    ts->tmp_start[li] = (uint32_t)ts->tmp_n;
    if (!c->active[p] || prt_bake_known(c, p) >= 0) {
        if (c->active[p])
            prt_bake_reuse_direct(c, p); /* an earlier bake's point: its rows, no hits */
        ts->tmp_start[li + 1] = (uint32_t)ts->tmp_n;
        return; /* no normal: zero transfer */
    }
    prt_bake_frame f;
    prt_bake_point_frame(c, p, &f);
    int32_t g = p < c->V ? c->glossy_slot[p] : -1;
    const int32_t gp = prt_bake_point_glossy(c, p); /* glossy-interreflected's slot */
    memset(ts->acc_u, 0, sizeof(float) * n2p);
    memset(ts->acc_s, 0, sizeof(float) * n2p);
    /* A moved buried point keeps its unshadowed transfer at the vertex
     * (it ignores geometry, and an unshadowed-only bake moves nothing). */
    const bool moved = c->buried.state[p] == 2, want_u = c->want_u && !moved;
    const bool glossy_u = g >= 0 && c->want_u;
    const bool glossy_s = (g >= 0 && (c->want_s || c->want_i)) || gp >= 0;
    if (glossy_u)
        memset(ts->gm_u, 0, sizeof(float) * n2 * n2p);
    if (glossy_s)
        memset(ts->gm_s, 0, sizeof(float) * n2 * n2p);
    if (moved && c->want_u)
        unshadowed_at_vertex(c, ts, p, glossy_u);
    uint64_t rays = 0;
    ray_batch b;
    open_rays open = {.n = 0};
    uint8_t h[PRT_BAKE_BATCH];
    prt_bake_hit recs[PRT_BAKE_BATCH];
    for (int s0 = 0; s0 < S; s0 += PRT_BAKE_BATCH) {
        batch_dirs(&f, &c->tab, s0, S - s0 < PRT_BAKE_BATCH ? S - s0 : PRT_BAKE_BATCH, &b);
        if (want_u) {
            prt_bake_sh_eval_batch(&c->sh, b.n, b.x, b.y, b.z, ts->y, n2p);
            accumulate_unshadowed(c, ts, &b, glossy_u);
        }
        if (!c->trace)
            continue;
        rays += (uint64_t)b.n;
        if (record)
            prt_bake_hit_batch(c, f.origin, b.n, b.x, b.y, b.z, h, recs);
        else
            prt_bake_occluded_batch(c, f.origin, b.n, b.x, b.y, b.z, h);
        for (int r = 0; r < b.n; r++) {
            if (record && h[r] == 1)
                record_hit(ts, mask, s0 + r, &recs[r]);
            if (h[r]) /* blocked */
                continue;
            if (want_u) /* its SH values are row r of ts->y */
                memcpy(ts->y2 + (size_t)open.n * n2p, ts->y + (size_t)r * n2p, sizeof(float) * n2p);
            open.x[open.n] = b.x[r];
            open.y[open.n] = b.y[r];
            open.z[open.n] = b.z[r];
            open.w[open.n++] = b.w[r];
        }
        if (open.n >= PRT_BAKE_BATCH)
            sum_open(c, ts, &open, PRT_BAKE_BATCH, want_u, glossy_s);
    }
    if (open.n)
        sum_open(c, ts, &open, open.n, want_u, glossy_s);
    ts->tmp_start[li + 1] = (uint32_t)ts->tmp_n;
    atomic_fetch_add_explicit(&c->rays, rays, memory_order_relaxed);

    const float inv = 1.0f / (float)S, ginv = (float)(2 * M_PI) / (float)S;
    if (p < c->V) {
        if (c->want_u)
            for (int i = 0; i < n2; i++)
                c->out_u->diffuse[(size_t)p * n2 + i] = ts->acc_u[i] * inv;
        if (c->want_s)
            for (int i = 0; i < n2; i++)
                c->out_s->diffuse[(size_t)p * n2 + i] = ts->acc_s[i] * inv;
        if (glossy_u)
            store_glossy(c, ts->gm_u, ginv, c->out_u->glossy + (size_t)g * n2 * n2);
        if (g >= 0 && c->want_s)
            store_glossy(c, ts->gm_s, ginv, c->out_s->glossy + (size_t)g * n2 * n2);
        if (g >= 0 && c->want_i) /* channel 0 holds the direct part until the last bounce */
            store_glossy(c, ts->gm_s, ginv, c->out_i->glossy + (size_t)g * 3 * n2 * n2);
    }
    if (p >= c->V && c->want_u) /* a back side's unshadowed row (no buried fill: it ignores geometry) */
        for (int i = 0; i < n2; i++)
            c->out_u->back_diffuse[(size_t)(p - c->V) * n2 + i] = ts->acc_u[i] * inv;
    if (c->tsh) /* every point's shadowed row, back sides included */
        for (int i = 0; i < n2; i++)
            c->tsh[(size_t)p * n2 + i] = ts->acc_s[i] * inv;
    if (gp >= 0)
        store_glossy(c, ts->gm_s, ginv, c->g_direct + (size_t)gp * n2 * n2);
}

void prt_bake_trace_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk)
{
    uint32_t first = chunk * PRT_BAKE_CHUNK;
    uint32_t end = first + PRT_BAKE_CHUNK < c->P ? first + PRT_BAKE_CHUNK : c->P;
    ts->tmp_n = 0;
    ts->tmp_failed = 0;
    /* The glossy rows this chunk writes (interreflected: all three
     * channels, the last bounce writes channels 1 and 2). */
    const size_t n2 = (size_t)c->n2;
    if (c->out_u) {
        prt_bake_populate_rows(c, first, end, c->out_u->diffuse, n2, PRT_BAKE_SLOT_VERTEX);
        prt_bake_populate_rows(c, first, end, c->out_u->glossy, n2 * n2, PRT_BAKE_SLOT_GLOSSY);
    }
    if (c->out_s) {
        prt_bake_populate_rows(c, first, end, c->out_s->diffuse, n2, PRT_BAKE_SLOT_VERTEX);
        prt_bake_populate_rows(c, first, end, c->out_s->glossy, n2 * n2, PRT_BAKE_SLOT_GLOSSY);
    }
    if (c->out_i)
        prt_bake_populate_rows(c, first, end, c->out_i->glossy, 3 * n2 * n2, PRT_BAKE_SLOT_GLOSSY);
    prt_bake_populate_rows(c, first, end, c->tsh, n2, PRT_BAKE_SLOT_POINT);
    prt_bake_populate_rows(c, first, end, c->g_direct, n2 * n2, PRT_BAKE_SLOT_POINT_GLOSSY);
    for (uint32_t p = first; p < end; p++)
        trace_point(c, ts, p, p - first);
#if defined(__SSE2__)
    _mm_sfence(); /* the streaming stores of store_glossy, before the chunk counts as done */
#endif
    if (!c->want_i && !c->want_g)
        return;
    prt_bake_chunk_hits *ch = &c->hits.chunks[chunk];
    size_t mask_bytes = sizeof(uint64_t) * PRT_BAKE_CHUNK * (size_t)c->hits.mask_words;
    size_t bytes = ts->tmp_n * sizeof(prt_bake_hit) + mask_bytes;
    if (ts->tmp_failed) {
        atomic_store(&c->hits.retraced, 1);
        return;
    }
    size_t before = atomic_fetch_add(&c->hits.bytes, bytes);
    if (before + bytes > c->hits.budget) {
        atomic_fetch_sub(&c->hits.bytes, bytes);
        atomic_store(&c->hits.retraced, 1);
        return;
    }
    ch->mask = malloc(mask_bytes);
    ch->recs = malloc(ts->tmp_n ? ts->tmp_n * sizeof(prt_bake_hit) : 1);
    if (!ch->mask || !ch->recs) {
        free(ch->mask);
        free(ch->recs);
        ch->mask = NULL;
        ch->recs = NULL;
        atomic_fetch_sub(&c->hits.bytes, bytes);
        atomic_store(&c->hits.retraced, 1);
        return;
    }
    prt_bake_populate(ch->mask, mask_bytes);
    memcpy(ch->mask, ts->tmp_mask, mask_bytes);
    if (ts->tmp_n) {
        prt_bake_populate(ch->recs, ts->tmp_n * sizeof(prt_bake_hit));
        memcpy(ch->recs, ts->tmp_recs, ts->tmp_n * sizeof(prt_bake_hit));
    }
    memcpy(ch->start, ts->tmp_start, sizeof ch->start);
}
