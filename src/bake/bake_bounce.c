/* The bounce passes of interreflected transfer: bounce b gathers, at each
 * reflecting hit of a point's rays (stored by pass 0, or traced again), the
 * exit transfer of bounce b - 1 (e_prev: albedo x transfer, interpolated
 * over the hit triangle) and adds it to the direct part; the last bounce
 * also fills the glossy matrices. */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_internal.h"

/* ---- Exit transfer at hits ---------------------------------------------- */

/* interpolate_exit of e_one rows: channel ch of a corner is albedo[ch] x
 * its transfer, the same product exit_transfer would have stored (the same
 * bits), from a row a third the size: the corners' rows are the cold reads
 * of the first bounce. */
static inline __attribute__((always_inline)) void interpolate_one(const float *const e[3], int n2, int n2p,
                                                                  v8f a, v8f b, v8f d, float *eq)
{
    typedef int v8i __attribute__((vector_size(32)));
    const int nb = n2p / 8;
    const v8i lane = {0, 1, 2, 3, 4, 5, 6, 7};
    const v8i tail = lane < (n2 - 8 * (nb - 1)); /* the last block's lanes past n2 hold the albedo */
    v8f al[3][3];
    for (int corner = 0; corner < 3; corner++)
        for (int ch = 0; ch < 3; ch++) {
            const float x = e[corner][n2 + ch];
            al[corner][ch] = (v8f){x, x, x, x, x, x, x, x};
        }
    for (int k = 0; k < nb; k++) {
        v8f t0, t1, t2;
        memcpy(&t0, e[0] + 8 * k, sizeof t0);
        memcpy(&t1, e[1] + 8 * k, sizeof t1);
        memcpy(&t2, e[2] + 8 * k, sizeof t2);
        for (int ch = 0; ch < 3; ch++) {
            const v8f e0 = al[0][ch] * t0, e1 = al[1][ch] * t1, e2 = al[2][ch] * t2;
            v8f r = a * e0 + b * e1 + d * e2;
            if (k == nb - 1)
                r = (v8f)((v8i)r & tail);
            ((v8f *)(eq + (size_t)ch * n2p))[k] = r;
        }
    }
}

/* eq[c][k] (3 rows of n2p) = exit transfer of the previous bounce at a hit.
 * e_prev rows are the 3 x n2 values of a point back to back, padded to 8
 * (e_row floats: 80 at order 5 against 96 for three padded channels, one
 * cache line less per cold corner row); a channel is read by unaligned
 * loads, the lanes past n2 (the next channel's) cleared in eq. */
PRT_SIMD_CLONES void prt_bake_interpolate_exit(const prt_bake_ctx *c, const prt_bake_hit *rec, float *eq)
{
    uint32_t prim = rec->prim & ~PRT_BAKE_BACK_BIT;
    bool back = rec->prim & PRT_BAKE_BACK_BIT;
    const uint32_t *tri = c->scene->indices + 3 * (size_t)prim;
    float w1 = rec->b1 * (1.0f / 65535.0f), w2 = rec->b2 * (1.0f / 65535.0f), w0 = 1.0f - w1 - w2;
    const int n2 = c->n2, nb = c->n2p / 8;
    const float *e[3];
    for (int corner = 0; corner < 3; corner++) {
        uint32_t v = tri[corner];
        uint32_t pt = back ? (uint32_t)c->back_point[v] : v;
        e[corner] = c->e_prev + (size_t)pt * c->e_row;
    }
    v8f a = {w0, w0, w0, w0, w0, w0, w0, w0}, b = {w1, w1, w1, w1, w1, w1, w1, w1};
    v8f d = {w2, w2, w2, w2, w2, w2, w2, w2};
    if (c->e_one) {
        interpolate_one(e, n2, c->n2p, a, b, d, eq);
        return;
    }
    typedef int v8i __attribute__((vector_size(32)));
    const v8i lane = {0, 1, 2, 3, 4, 5, 6, 7};
    const v8i tail = lane < (n2 - 8 * (nb - 1)); /* lanes of the last block inside the channel */
    for (int ch = 0; ch < 3; ch++) {
        v8f *out = (v8f *)(eq + (size_t)ch * c->n2p);
        const size_t o = (size_t)ch * n2;
        for (int k = 0; k < nb; k++) {
            v8f e0, e1, e2;
            memcpy(&e0, e[0] + o + 8 * k, sizeof e0);
            memcpy(&e1, e[1] + o + 8 * k, sizeof e1);
            memcpy(&e2, e[2] + o + 8 * k, sizeof e2);
            v8f r = a * e0 + b * e1 + d * e2;
            if (k == nb - 1)
                r = (v8f)((v8i)r & tail);
            out[k] = r;
        }
    }
}

/* Asks the caches for the corner rows prt_bake_interpolate_exit will read
 * at hit rec: the hits land anywhere on the mesh, so the rows are cold. The
 * rows' addresses need the triangle's corner indices, themselves a cache
 * miss (a fifth of the interpolation's samples, perf): prefetch_corners
 * fetches those further ahead, so that prefetch_exit finds them. */
static void prefetch_corners(const prt_bake_ctx *c, const prt_bake_hit *rec)
{
    const uint32_t *tri = c->scene->indices + 3 * (size_t)(rec->prim & ~PRT_BAKE_BACK_BIT);
    __builtin_prefetch(tri);
    __builtin_prefetch(tri + 2);
}

static void prefetch_exit(const prt_bake_ctx *c, const prt_bake_hit *rec)
{
    const uint32_t prim = rec->prim & ~PRT_BAKE_BACK_BIT;
    const bool back = rec->prim & PRT_BAKE_BACK_BIT;
    const uint32_t *tri = c->scene->indices + 3 * (size_t)prim;
    const size_t row = (size_t)c->e_row;
    for (int corner = 0; corner < 3; corner++) {
        const uint32_t v = tri[corner];
        const uint32_t pt = back ? (uint32_t)c->back_point[v] : v;
        const char *e = (const char *)(c->e_prev + (size_t)pt * row);
        for (size_t b = 0; b < row * sizeof(float); b += 64)
            __builtin_prefetch(e + b);
    }
}

/* ---- Exit transfer ------------------------------------------------------- */

/* e_prev, the light each point sends on, from its transfer t (bake_internal.h). */
void prt_bake_exit_transfer(prt_bake_ctx *c, const float *t, int channels)
{
    const size_t n2 = (size_t)c->n2;
    c->e_one = channels == 1;
    c->e_row = c->e_one ? (c->n2 + 3 + 7) & ~7 : (3 * c->n2 + 7) & ~7;
    const size_t row = (size_t)c->e_row;
    if (c->e_one) {
        for (uint32_t p = 0; p < c->P; p++) {
            float *e = c->e_prev + p * row;
            memcpy(e, t + p * n2, sizeof(float) * n2);
            memcpy(e + n2, c->albedo + 3 * (size_t)c->point_vertex[p], sizeof(float) * 3);
            memset(e + n2 + 3, 0, sizeof(float) * (row - n2 - 3));
        }
        return;
    }
    const size_t point_stride = (size_t)channels * n2, channel_stride = channels == 3 ? n2 : 0;
    for (uint32_t p = 0; p < c->P; p++) {
        const float *a = c->albedo + 3 * (size_t)c->point_vertex[p];
        const float *tp = t + p * point_stride;
        for (int ch = 0; ch < 3; ch++)
            for (size_t i = 0; i < n2; i++)
                c->e_prev[p * row + ch * n2 + i] = a[ch] * tp[ch * channel_stride + i];
    }
}

/* ---- Bounce passes ------------------------------------------------------- */

/* The reflecting hits of point p (*hits; their sample indices in ts->ps):
 * from storage (read in place), or traced again (into ts->ph). */
static uint32_t point_hits(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t p, const prt_bake_frame *f,
                           const prt_bake_hit **hits)
{
    const prt_bake_chunk_hits *ch = &c->hits.chunks[p / PRT_BAKE_CHUNK];
    uint32_t li = p % PRT_BAKE_CHUNK, n = 0;
    if (ch->mask) {
        const uint64_t *mask = ch->mask + (size_t)li * c->hits.mask_words;
        *hits = ch->recs + ch->start[li];
        for (int w = 0; w < c->hits.mask_words; w++) {
            uint64_t bits = mask[w];
            while (bits) {
                int b = __builtin_ctzll(bits);
                bits &= bits - 1;
                ts->ps[n++] = (uint32_t)(w * 64 + b);
            }
        }
        return n;
    }
    *hits = ts->ph;
    /* Traced as pass 0 traces them (the same packets: the same answers). */
    float x[PRT_BAKE_BATCH], y[PRT_BAKE_BATCH], z[PRT_BAKE_BATCH], w[PRT_BAKE_BATCH];
    uint8_t h[PRT_BAKE_BATCH];
    prt_bake_hit rec[PRT_BAKE_BATCH];
    for (int s0 = 0; s0 < c->S; s0 += PRT_BAKE_BATCH) {
        const int nb = c->S - s0 < PRT_BAKE_BATCH ? c->S - s0 : PRT_BAKE_BATCH;
        prt_bake_frame_dirs(f, &c->tab, s0, nb, x, y, z, w);
        prt_bake_hit_batch(c, f->origin, nb, x, y, z, h, rec);
        for (int r = 0; r < nb; r++)
            if (h[r] == 1) {
                ts->ps[n] = (uint32_t)(s0 + r);
                ts->ph[n] = rec[r];
                n++;
            }
    }
    atomic_fetch_add_explicit(&c->rays, (uint64_t)c->S, memory_order_relaxed);
    return n;
}

/* dst[k] = src[k] + s g[k], k < n (dst may be src), eight at a time: the
 * scalar loop's products and sums (GCC left it scalar: the rows may alias). */
static void add_scaled_row(float *dst, const float *src, float s, const float *g, int n)
{
    const v8f sv = {s, s, s, s, s, s, s, s};
    int k = 0;
    for (; k + 8 <= n; k += 8) {
        v8f a, b;
        memcpy(&a, src + k, sizeof a);
        memcpy(&b, g + k, sizeof b);
        a = a + sv * b;
        memcpy(dst + k, &a, sizeof a);
    }
    for (; k < n; k++)
        dst[k] = src[k] + s * g[k];
}

static void bounce_point(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t p)
{
    const int n2 = c->n2, n2p = c->n2p, S = c->S;
    float *tc = c->t_cur + (size_t)p * 3 * n2;
    const float *tsh = c->tsh + (size_t)p * n2;
    for (int ch = 0; ch < 3; ch++)
        memcpy(tc + ch * n2, tsh, sizeof(float) * n2);
    if (!c->active[p])
        return;
    if (prt_bake_known(c, p) >= 0) { /* an earlier bake's point: its transfer after this bounce */
        prt_bake_reuse_bounce(c, p, c->pass.bounce, tc);
        return;
    }
    prt_bake_frame f;
    prt_bake_point_frame(c, p, &f);
    int32_t g = p < c->V ? c->glossy_slot[p] : -1;
    /* Glossy-interreflected: every glossy point's matrix in every bounce (the
     * next bounce's hits reflect it), and the directions of all hits (their
     * reflection about the hit's normal). */
    const int32_t gp = c->pass.glossy ? prt_bake_point_glossy(c, p) : -1;
    const bool glossy = c->pass.glossy ? gp >= 0 : c->pass.final_bounce && g >= 0;
    /* Directions for the glossy chain's exit light and a uniform point's
     * glossy sums; a uniform point's weight alone needs only cos(theta). */
    const bool need_dir = c->pass.glossy || (glossy && f.uniform);
    const prt_bake_hit *ph;
    uint32_t n = point_hits(c, ts, p, &f, &ph);
    memset(ts->acc_i, 0, sizeof(float) * 3 * n2p);
    if (glossy)
        memset(ts->gm_i, 0, sizeof(float) * 3 * n2 * n2p);
    /* In batches: the hits' exit transfer (rows of 3 * n2p in ts->eq) and,
     * for the glossy sums, their directions' SH values (ts->y). */
    const int es = 3 * n2p;
    float w[PRT_BAKE_BATCH], x[PRT_BAKE_BATCH], y[PRT_BAKE_BATCH], z[PRT_BAKE_BATCH];
    /* Hits prefetched ahead: rows, corner indices. Against 4 and none, the
     * bounces' CPU time fell 20-40% (bunny, order 5, S = 512, three
     * alternating runs on the shared development VM; 6/16 and 16/32 between). */
    enum { AHEAD = 8, AHEAD_TRI = 24 };
    for (uint32_t h = 0; h < AHEAD_TRI && h < n; h++)
        prefetch_corners(c, &ph[h]);
    for (uint32_t h = 0; h < AHEAD && h < n; h++)
        prefetch_exit(c, &ph[h]);
    for (uint32_t h0 = 0; h0 < n; h0 += PRT_BAKE_BATCH) {
        const int nb = n - h0 < PRT_BAKE_BATCH ? (int)(n - h0) : PRT_BAKE_BATCH;
        for (int r = 0; r < nb; r++) {
            if (h0 + r + AHEAD_TRI < n)
                prefetch_corners(c, &ph[h0 + r + AHEAD_TRI]);
            if (h0 + r + AHEAD < n)
                prefetch_exit(c, &ph[h0 + r + AHEAD]);
            prt_bake_interpolate_exit(c, &ph[h0 + r], ts->eq + (size_t)r * es);
            w[r] = 1.0f;
            if (!need_dir && f.uniform)
                w[r] = 2.0f * prt_bake_frame_cos(&f, &c->tab, (int)ts->ps[h0 + r]);
            else if (need_dir) {
                float dir[3];
                const float cz = prt_bake_frame_dir(&f, &c->tab, (int)ts->ps[h0 + r], dir);
                if (f.uniform)
                    w[r] = 2.0f * cz;
                x[r] = dir[0];
                y[r] = dir[1];
                z[r] = dir[2];
                if (c->pass.glossy)
                    prt_bake_glossy_exit(c, &ph[h0 + r], dir, ts->eq + (size_t)r * es);
            }
        }
        if (glossy && f.uniform) {
            prt_bake_sh_eval_batch(&c->sh, nb, x, y, z, ts->y, n2p);
            for (int ch = 0; ch < 3; ch++)
                prt_bake_rank_full(ts->gm_i + (size_t)ch * n2 * n2p, n2, n2p, ts->y, n2p, ts->eq + ch * n2p, es,
                                   nb);
        }
        prt_bake_accumulate(ts->acc_i, es, ts->eq, w, nb);
    }
    const float inv = 1.0f / (float)S;
    for (int ch = 0; ch < 3; ch++)
        for (int i = 0; i < n2; i++)
            tc[ch * n2 + i] += ts->acc_i[ch * n2p + i] * inv;
    if (glossy && c->pass.glossy) {
        float *m = c->g_cur + (size_t)gp * 3 * n2 * n2p;
        const float *m0 = c->g_direct + (size_t)gp * n2 * n2;
        const float ginv = (float)(2 * M_PI) / (float)S;
        for (int ch = 0; ch < 3; ch++)
            for (int j = 0; j < n2; j++)
                add_scaled_row(m + (ch * n2 + j) * n2p, m0 + j * n2, ginv, ts->gm_i + ((size_t)ch * n2 + j) * n2p, n2);
    } else if (glossy) {
        float *m = c->pass.out->glossy + (size_t)g * 3 * n2 * n2;
        const float ginv = (float)(2 * M_PI) / (float)S;
        for (int ch = 2; ch >= 0; ch--) /* channel 0 holds the direct part: read it last */
            for (int j = 0; j < n2; j++)
                add_scaled_row(m + (ch * n2 + j) * n2, m + j * n2, ginv, ts->gm_i + ((size_t)ch * n2 + j) * n2p, n2);
    }
}

void prt_bake_bounce_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk)
{
    uint32_t first = chunk * PRT_BAKE_CHUNK;
    uint32_t end = first + PRT_BAKE_CHUNK < c->P ? first + PRT_BAKE_CHUNK : c->P;
    /* bounce_point writes every point's row of t_cur */
    prt_bake_populate(c->t_cur + (size_t)first * 3 * c->n2, sizeof(float) * (end - first) * 3 * c->n2);
    for (uint32_t p = first; p < end; p++)
        bounce_point(c, ts, p);
}
