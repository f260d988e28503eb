/* The transfer bake: pass 0 traces every bake point's rays once (unshadowed
 * and shadowed transfer, glossy matrices, hits for interreflection); each
 * bounce pass then gathers the previous bounce's exit transfer at the stored
 * hits; a last pass estimates the Monte Carlo standard error on a subset of
 * vertices. See bake.h for the model and the memory bound.
 *
 * Determinism: a bake point's result depends only on its index (its rays
 * come from a hash of (seed, index)) and is accumulated in sample order, so
 * the thread count and scheduling never change a bit of the output. A point
 * reused from an earlier bake (bake.h "Reuse", bake_reuse.c) is that bake's
 * result, copied.
 *
 * This file: prt_bake's order of passes, the context's set-up and the
 * outputs, and the bare-loop benchmark baseline (bake.h). The passes live
 * in bake_buried.c (probe, move, fill), bake_trace.c (pass 0),
 * bake_bounce.c and bake_variance.c; bake_passes.c runs them on the worker
 * threads; bake_internal.h holds the context. */
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "bake/bake.h"
#include "bake/bake_internal.h"
#include "core/parallel.h"
#include "core/timer.h"

int prt_bake_policy_count(const prt_bake_params *params)
{
    uint32_t p = params->policies & PRT_BAKE_POLICY_MASK;
    if (!p)
        return 1;
    return (p & 1) + ((p >> 1) & 1) + ((p >> 2) & 1) + ((p >> 3) & 1);
}

/* ---- Set-up -------------------------------------------------------------- */

static void ctx_free(prt_bake_ctx *c)
{
    if (c->ts) {
        for (int i = 0; i < c->threads; i++)
            prt_bake_thread_free(&c->ts[i]);
        free(c->ts);
    }
    if (c->hits.chunks) {
        for (uint32_t i = 0; i < c->hits.count; i++) {
            free(c->hits.chunks[i].mask);
            free(c->hits.chunks[i].recs);
        }
        free(c->hits.chunks);
    }
    prt_bake_device_destroy(&c->dev);
    prt_bake_samples_free(&c->tab);
    prt_bake_samples_free(&c->buried.probe_few);
    prt_bake_samples_free(&c->buried.probe);
    prt_bake_rings_free(&c->buried.rings);
    free(c->buried.state);
    free(c->buried.list);
    free(c->buried.moved);
    free(c->origin);
    free(c->normal);
    free(c->active);
    free(c->point_vertex);
    free(c->back_point);
    free(c->glossy_slot);
    free(c->tri_double);
    free(c->point_glossy);
    free(c->tri_glossy);
    free(c->phong_f);
    free(c->g_direct);
    free(c->g_prev);
    free(c->g_cur);
    free(c->albedo);
    free(c->tsh);
    free(c->e_prev);
    free(c->t_buf);
    free(c->var.point);
    free(c->var.glossy);
    free(c->var.out);
    free(c->bare.rays);
    free(c->known);
}

/* Validates the scene and params, builds the Embree scene, every bake
 * point's origin and normal (bake_points.c) and the threads' buffers. */
static bool ctx_init(prt_bake_ctx *c, const prt_scene *scene, const prt_bake_params *p, prt_error *err)
{
    memset(c, 0, sizeof *c);
    c->scene = scene;
    c->params = p;
    c->order = p->order ? p->order : PRT_BAKE_DEFAULT_ORDER;
    c->S = p->samples ? p->samples : PRT_BAKE_DEFAULT_SAMPLES;
    c->bounces = p->bounces ? p->bounces : PRT_BAKE_DEFAULT_BOUNCES;
    c->threads = p->threads > 0 ? p->threads : prt_parallel_default_threads();
    if (c->threads > PRT_PARALLEL_MAX_THREADS)
        c->threads = PRT_PARALLEL_MAX_THREADS;
    c->seed = p->seed;
    c->hits.budget = p->hit_memory ? p->hit_memory : PRT_BAKE_DEFAULT_HIT_MEMORY;
    uint32_t pol = p->policies & PRT_BAKE_POLICY_MASK;
    if (p->policies & ~PRT_BAKE_POLICY_MASK)
        return prt_fail(err, "bake: unknown policy bits 0x%x", p->policies);
    if (!pol)
        pol = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED);
    c->want_u = pol & PRT_BAKE_POLICY_BIT(PRT_POLICY_UNSHADOWED);
    c->want_s = pol & PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED);
    c->want_i = pol & PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED);
    c->want_g = pol & PRT_BAKE_POLICY_BIT(PRT_POLICY_GLOSSY_INTERREFLECTED);
    c->trace = c->want_s || c->want_i || c->want_g;
    if (c->order < PRT_BAKE_MIN_ORDER || c->order > PRT_BAKE_MAX_ORDER)
        return prt_fail(err, "bake: order %d is outside %d..%d", c->order, PRT_BAKE_MIN_ORDER,
                        PRT_BAKE_MAX_ORDER);
    if (c->S < 1 || c->S > PRT_BAKE_MAX_SAMPLES)
        return prt_fail(err, "bake: %d samples is outside 1..%d", c->S, PRT_BAKE_MAX_SAMPLES);
    if ((c->want_i || c->want_g) && (c->bounces < 1 || c->bounces > PRT_BAKE_MAX_BOUNCES))
        return prt_fail(err, "bake: %d bounces is outside 1..%d", c->bounces, PRT_BAKE_MAX_BOUNCES);
    if (!scene->positions || !scene->normals || !scene->indices || !scene->materials)
        return prt_fail(err, "bake: the scene lacks positions, normals, indices or materials");
    if (scene->triangle_count > 0x7FFFFFFFu)
        return prt_fail(err, "bake: too many triangles (%u)", scene->triangle_count);
    c->n2 = c->order * c->order;
    c->n2p = (c->n2 + 7) & ~7;
    c->hits.mask_words = (c->S + 63) / 64;
    c->V = scene->vertex_count;
    prt_bake_sh_init(&c->sh, c->order);

    if (!prt_bake_materials_init(c, err) || !prt_bake_glossy_init(c, err))
        return false;
    if (!prt_bake_device_create(&c->dev, scene, c->threads, err))
        return false;
    if (!prt_bake_samples_init(&c->tab, c->S, err))
        return false;
    if (c->trace && (!prt_bake_samples_init(&c->buried.probe_few, PRT_BAKE_PROBE_FEW, err) ||
                     !prt_bake_samples_init(&c->buried.probe, PRT_BAKE_PROBE_RAYS, err)))
        return false;
    if (!prt_bake_points_init(c, err))
        return false;

    c->ts = calloc((size_t)c->threads, sizeof(prt_bake_thread));
    if (!c->ts)
        return prt_fail(err, "bake: out of memory");
    for (int i = 0; i < c->threads; i++)
        if (!prt_bake_thread_init(c, &c->ts[i]))
            return prt_fail(err, "bake: out of memory for %d threads' buffers", c->threads);
    return true;
}

/* ---- Outputs ------------------------------------------------------------- */

/* Asks for transparent huge pages on the interreflected glossy output, the
 * largest array of the bake (270 MB for the bunny at order 5), first touched
 * by pass 0 and the last bounce: with 4 KiB pages its page faults and TLB
 * misses were ~4% of that bake (perf, development VM). A huge page is whole
 * on first touch, so only the 2 MiB regions that the bake writes in full get
 * the advice: none holding a row of a vertex that is not baked (no triangle
 * or no normal: its row stays zero and, with small pages, never resident).
 * Only a hint: the values are the same either way. */
#define HUGE_PAGE ((uintptr_t)2 << 20) /* the x86-64 and arm64 (4 KiB granule) PMD size */
static void advise_huge_pages(const prt_bake_ctx *c, float *data, size_t row_bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    const uintptr_t begin = (uintptr_t)data, end = begin + (size_t)c->G * row_bytes;
    const uintptr_t first = (begin + HUGE_PAGE - 1) / HUGE_PAGE, last = end / HUGE_PAGE; /* whole regions */
    if (!data || last <= first)
        return;
    uint8_t *partial = calloc(last - first, 1); /* region holds an unwritten row */
    if (!partial)
        return;
    for (uint32_t v = 0; v < c->V; v++) {
        if (c->glossy_slot[v] < 0 || c->active[v])
            continue;
        const uintptr_t r0 = begin + (size_t)c->glossy_slot[v] * row_bytes, r1 = r0 + row_bytes - 1;
        for (uintptr_t q = r0 / HUGE_PAGE; q <= r1 / HUGE_PAGE; q++)
            if (q >= first && q < last)
                partial[q - first] = 1;
    }
    for (uintptr_t q = first; q < last;) {
        uintptr_t e = q;
        while (e < last && !partial[e - first])
            e++;
        if (e > q)
            (void)madvise((void *)(q * HUGE_PAGE), (e - q) * HUGE_PAGE, MADV_HUGEPAGE);
        q = e + 1;
    }
    free(partial);
#else
    (void)c;
    (void)data;
    (void)row_bytes;
#endif
}

static bool transfer_alloc(prt_bake_ctx *c, prt_transfer *t, prt_policy policy)
{
    memset(t, 0, sizeof *t);
    t->policy = policy;
    t->bounces = prt_policy_interreflects(policy) ? c->bounces : 0;
    t->order = c->order;
    t->samples = c->S;
    t->seed = c->seed;
    t->channels = prt_policy_interreflects(policy) ? 3 : 1;
    t->vertex_count = c->V;
    size_t n2 = (size_t)c->n2;
    t->diffuse = calloc((size_t)c->V * t->channels * n2 + 1, sizeof(float));
    t->glossy_count = c->G;
    t->glossy_slot = malloc(sizeof(int32_t) * (c->V ? c->V : 1));
    t->glossy = c->G ? calloc((size_t)c->G * t->channels * n2 * n2, sizeof(float)) : NULL;
    if (t->glossy && t->channels == 3)
        advise_huge_pages(c, t->glossy, sizeof(float) * t->channels * n2 * n2);
    if (!t->diffuse || !t->glossy_slot || (c->G && !t->glossy)) {
        prt_transfer_free(t);
        return false;
    }
    memcpy(t->glossy_slot, c->glossy_slot, sizeof(int32_t) * c->V);
    return true;
}

/* ---- The bake ------------------------------------------------------------ */

/* The back sides' rows of out (transfer.h): every back point's transfer,
 * and with the glossy chain the matrices of the glossy ones. */
static bool store_back_sides(prt_bake_ctx *c, prt_transfer *out, bool glossy)
{
    const uint32_t B = c->P - c->V;
    if (!B)
        return true;
    const size_t n2 = (size_t)c->n2;
    const uint32_t GB = glossy ? c->GP - c->G : 0;
    out->back_count = B;
    out->back_glossy_count = GB;
    out->back_vertex = malloc(sizeof(uint32_t) * B);
    out->back_glossy_slot = malloc(sizeof(int32_t) * B);
    out->back_diffuse = malloc(sizeof(float) * B * 3 * n2);
    out->back_glossy = GB ? malloc(sizeof(float) * GB * 3 * n2 * n2) : NULL;
    if (!out->back_vertex || !out->back_glossy_slot || !out->back_diffuse || (GB && !out->back_glossy))
        return false;
    for (uint32_t b = 0; b < B; b++) {
        const uint32_t p = c->V + b;
        const int32_t gp = glossy ? prt_bake_point_glossy(c, p) : -1;
        out->back_vertex[b] = c->point_vertex[p];
        out->back_glossy_slot[b] = gp >= 0 ? gp - (int32_t)c->G : -1;
        memcpy(out->back_diffuse + (size_t)b * 3 * n2, c->t_cur + (size_t)p * 3 * n2, sizeof(float) * 3 * n2);
    }
    return true; /* the glossy matrices follow in store_glossy_chain */
}

/* The back sides' rows of an unshadowed or shadowed output (one channel):
 * their diffuse transfer, baked from the flipped normal in pass 0. Their
 * glossy term has no matrix of its own (their rays are cosine-weighted):
 * a glossy back face uses the front's. */
static bool single_back_sides(prt_bake_ctx *c, prt_transfer *out)
{
    const uint32_t B = c->P - c->V;
    out->back_count = B;
    out->back_glossy_count = 0;
    out->back_vertex = malloc(sizeof(uint32_t) * B);
    out->back_glossy_slot = malloc(sizeof(int32_t) * B);
    out->back_diffuse = calloc((size_t)B * c->n2, sizeof(float));
    if (!out->back_vertex || !out->back_glossy_slot || !out->back_diffuse)
        return false;
    for (uint32_t b = 0; b < B; b++) {
        out->back_vertex[b] = c->point_vertex[c->V + b];
        out->back_glossy_slot[b] = -1;
    }
    return true;
}

/* The glossy chain's matrices into out (front slots, then back sides), once
 * its error estimate has read g_prev: g_prev and g_direct are freed first,
 * so that the output is never held beside all three. */
static void store_glossy_chain(prt_bake_ctx *c, prt_transfer *out)
{
    const size_t n2 = (size_t)c->n2, n2p = (size_t)c->n2p;
    free(c->g_prev);
    free(c->g_direct);
    c->g_prev = c->g_direct = NULL;
    for (size_t g = 0; g < c->GP; g++) {
        float *dst = g < c->G ? out->glossy + g * 3 * n2 * n2 : out->back_glossy + (g - c->G) * 3 * n2 * n2;
        for (size_t r = 0; r < 3 * n2; r++)
            memcpy(dst + r * n2, c->g_cur + (g * 3 * n2 + r) * n2p, sizeof(float) * n2);
    }
}

/* The bounces of one interreflected policy into out (glossy: the glossy
 * chain of bake_glossy.c), from the direct transfer of pass 0; e_prev (and
 * g_prev) stay bounce B - 1 for the error estimate. */
static bool run_bounces(prt_bake_ctx *c, prt_transfer *out, bool glossy, uint32_t chunks, double *units,
                        double bounce_w)
{
    const size_t n2 = (size_t)c->n2, n2p = (size_t)c->n2p;
    char stage[64];
    c->pass.glossy = glossy;
    c->pass.out = out;
    c->t_cur = c->P == c->V ? out->diffuse : c->t_buf;
    prt_bake_exit_transfer(c, c->tsh, 1);
    if (glossy)
        prt_bake_glossy_start(c);
    for (int b = 1; b <= c->bounces; b++) {
        snprintf(stage, sizeof stage, "%sbounce %d/%d", glossy ? "glossy " : "", b, c->bounces);
        c->progress.stage = stage;
        c->pass.final_bounce = b == c->bounces;
        c->pass.bounce = b;
        prt_bake_run_pass(c, PRT_BAKE_PASS_BOUNCE, chunks, units, bounce_w * PRT_BAKE_CHUNK);
        if (!prt_bake_fill_buried_rows(c, c->t_cur, 3 * n2, NULL, true) || !prt_bake_record_bounce(c, b))
            return false;
        if (glossy && !prt_bake_fill_buried_rows(c, c->g_cur, 3 * n2 * n2p, c->point_glossy, true))
            return false;
        if (c->pass.final_bounce) {
            if (!glossy && !prt_bake_fill_buried_rows(c, out->glossy, 3 * n2 * n2, c->glossy_slot, false))
                return false;
            break;
        }
        prt_bake_exit_transfer(c, c->t_cur, 3);
        if (glossy) {
            float *t = c->g_prev;
            c->g_prev = c->g_cur;
            c->g_cur = t;
        }
    }
    if (c->t_cur != out->diffuse)
        memcpy(out->diffuse, c->t_cur, sizeof(float) * c->V * 3 * n2);
    return store_back_sides(c, out, glossy); /* the glossy matrices: store_glossy_chain */
}

/* dst (allocated as glossy-interreflected, no glossy slots) = src's values. */
static bool copy_chain(const prt_transfer *src, prt_transfer *dst)
{
    const size_t row = (size_t)src->channels * src->order * src->order;
    memcpy(dst->diffuse, src->diffuse, sizeof(float) * src->vertex_count * row);
    dst->diffuse_stderr = src->diffuse_stderr;
    dst->glossy_stderr = src->glossy_stderr;
    if (!src->back_count)
        return true;
    dst->back_count = src->back_count;
    dst->back_vertex = malloc(sizeof(uint32_t) * src->back_count);
    dst->back_glossy_slot = malloc(sizeof(int32_t) * src->back_count);
    dst->back_diffuse = malloc(sizeof(float) * src->back_count * row);
    if (!dst->back_vertex || !dst->back_glossy_slot || !dst->back_diffuse)
        return false;
    memcpy(dst->back_vertex, src->back_vertex, sizeof(uint32_t) * src->back_count);
    memcpy(dst->back_glossy_slot, src->back_glossy_slot, sizeof(int32_t) * src->back_count);
    memcpy(dst->back_diffuse, src->back_diffuse, sizeof(float) * src->back_count * row);
    return true;
}

/* The error estimate's pass for the policies of c->pass (bake_variance.c). */
static void run_variance(prt_bake_ctx *c, double *units)
{
    c->progress.stage = "error estimate";
    c->pass.per_chunk = 4;
    prt_bake_run_pass(c, PRT_BAKE_PASS_VARIANCE, (c->var.count + c->pass.per_chunk - 1) / c->pass.per_chunk,
                      units, c->pass.per_chunk);
    prt_bake_variance_finish(c);
}

bool prt_bake(const prt_scene *scene, const prt_bake_params *params, prt_transfer *out,
              prt_bake_stats *stats, prt_error *err)
{
    prt_bake_params defaults = {0};
    if (!params)
        params = &defaults;
    int nout = prt_bake_policy_count(params);
    for (int i = 0; i < nout; i++)
        memset(&out[i], 0, sizeof out[i]);
    if (stats)
        memset(stats, 0, sizeof *stats);
    double t0 = prt_now_seconds();
    prt_bake_ctx *c = calloc(1, sizeof *c);
    if (!c)
        return prt_fail(err, "bake: out of memory");
    bool ok = false;
    c->progress.stage = "set-up";
    if (!ctx_init(c, scene, params, err))
        goto done;
    c->progress.t0 = t0;
    double build = prt_now_seconds() - t0;

    int slot = 0;
    if (c->want_u) {
        c->out_u = &out[slot++];
        if (!transfer_alloc(c, c->out_u, PRT_POLICY_UNSHADOWED))
            goto oom;
    }
    if (c->want_s) {
        c->out_s = &out[slot++];
        if (!transfer_alloc(c, c->out_s, PRT_POLICY_SHADOWED))
            goto oom;
    }
    if (c->want_i) {
        c->out_i = &out[slot++];
        if (!transfer_alloc(c, c->out_i, PRT_POLICY_INTERREFLECTED))
            goto oom;
    }
    if (c->want_g) {
        c->out_g = &out[slot++];
        if (!transfer_alloc(c, c->out_g, PRT_POLICY_GLOSSY_INTERREFLECTED))
            goto oom;
        const size_t n2 = (size_t)c->n2, m = (size_t)c->GP * 3 * n2 * (size_t)c->n2p;
        c->g_direct = calloc((size_t)c->GP * n2 * n2 + 1, sizeof(float));
        c->g_prev = prt_bake_aligned_zalloc(sizeof(float) * m);
        c->g_cur = prt_bake_aligned_zalloc(sizeof(float) * m);
        if (!c->g_direct || !c->g_prev || !c->g_cur)
            goto oom;
    }
    if ((c->want_u || c->want_s) && c->P > c->V) {
        if (c->want_u && !single_back_sides(c, c->out_u))
            goto oom;
        if (c->want_s && !single_back_sides(c, c->out_s))
            goto oom;
    }
    if (c->want_s && c->P > c->V && !(c->want_i || c->want_g)) {
        c->tsh = calloc((size_t)c->P * (size_t)c->n2 + 1, sizeof(float)); /* the back sides' shadowed rows */
        if (!c->tsh)
            goto oom;
    }
    if (c->want_i || c->want_g) {
        size_t n2 = (size_t)c->n2;
        c->tsh = calloc((size_t)c->P * n2 + 1, sizeof(float));
        c->e_row = (3 * c->n2 + 7) & ~7;
        c->e_prev = prt_bake_aligned_zalloc(sizeof(float) * ((size_t)c->P * (size_t)c->e_row + 8));
        c->t_buf = c->P > c->V ? malloc(sizeof(float) * c->P * 3 * n2) : NULL; /* else the outputs' rows */
        c->hits.count = (c->P + PRT_BAKE_CHUNK - 1) / PRT_BAKE_CHUNK;
        c->hits.chunks = calloc(c->hits.count, sizeof(prt_bake_chunk_hits));
        if (!c->tsh || !c->e_prev || (c->P > c->V && !c->t_buf) || !c->hits.chunks)
            goto oom;
    }

    if (!prt_bake_reuse_init(c, err))
        goto done;
    if (!prt_bake_variance_init(c))
        goto oom;

    /* Progress units: one per bake point in pass 0 (S rays), a quarter per
     * point and bounce, one per error-estimate point. */
    uint32_t chunks = (c->P + PRT_BAKE_CHUNK - 1) / PRT_BAKE_CHUNK;
    double units = 0, bounce_w = 0.25;
    const int chains = c->want_i + (c->want_g && !(c->want_i && c->GP == 0));
    const int var_passes = (c->want_u || c->want_s || c->want_i) + (chains > c->want_i);
    c->progress.units_total = (double)c->P * (1 + bounce_w * c->bounces * chains) +
                              (double)c->var.count * var_passes;
    c->progress.stage = "trace";
    if (!prt_bake_find_buried(c, &units))
        goto oom;
    prt_bake_run_pass(c, PRT_BAKE_PASS_TRACE, chunks, &units, PRT_BAKE_CHUNK);
    {
        const size_t n2 = (size_t)c->n2;
        bool filled = !c->out_s ||
                      (prt_bake_fill_buried_rows(c, c->out_s->diffuse, n2, NULL, false) &&
                       prt_bake_fill_buried_rows(c, c->out_s->glossy, n2 * n2, c->glossy_slot, false));
        if (!filled || !prt_bake_fill_buried_rows(c, c->tsh, n2, NULL, true) ||
            !prt_bake_fill_buried_rows(c, c->g_direct, n2 * n2, c->point_glossy, true))
            goto oom;
        if (c->out_s && c->out_s->back_count) /* the back sides' shadowed rows, buried ones filled */
            memcpy(c->out_s->back_diffuse, c->tsh + (size_t)c->V * n2, sizeof(float) * c->out_s->back_count * n2);
    }
    /* Without glossy points both chains are the same: baked with
     * interreflected, glossy-interreflected is its copy. */
    const bool same = c->want_g && c->want_i && c->GP == 0;
    if (c->want_g && !same) {
        if (!run_bounces(c, c->out_g, true, chunks, &units, bounce_w))
            goto oom;
        run_variance(c, &units);
        store_glossy_chain(c, c->out_g);
    }
    c->pass.glossy = false;
    c->pass.out = c->out_i;
    if (c->want_i && !run_bounces(c, c->out_i, false, chunks, &units, bounce_w))
        goto oom;
    if (c->want_u || c->want_s || c->want_i)
        run_variance(c, &units);
    if (same && !copy_chain(c->out_i, c->out_g))
        goto oom;

    if (stats) {
        stats->rays = atomic_load(&c->rays);
        stats->seconds = prt_now_seconds() - t0;
        stats->build_seconds = build;
        stats->rays_per_second = stats->seconds > 0 ? stats->rays / stats->seconds : 0;
        stats->bake_points = c->P;
        stats->glossy_vertices = c->G;
        stats->hit_bytes = atomic_load(&c->hits.bytes);
        stats->retraced = atomic_load(&c->hits.retraced);
        stats->threads = c->threads;
        stats->buried_points = c->buried.count;
        stats->buried_moved = c->buried.moved_count;
        stats->loose_vertices = c->loose;
        for (uint32_t q = 0; c->known && q < c->P; q++)
            stats->reused_points += c->known[q] >= 0;
    }
    if (params->buried)
        memcpy(params->buried, c->buried.state, c->V); /* 0, 1 filled, 2 moved */
    if (!prt_bake_record_finish(c))
        goto oom;
    ok = true;
    goto done;
oom:
    prt_fail(err, "bake: out of memory for the transfer of %u vertices at order %d", c->V, c->order);
done:
    ctx_free(c);
    free(c);
    if (!ok) {
        for (int i = 0; i < nout; i++)
            prt_transfer_free(&out[i]);
        prt_bake_record_free(params->record);
    }
    return ok;
}

/* ---- Bare occlusion (benchmark baseline) --------------------------------- */

/* The baseline's pass: bare rtcOccluded1 calls on pre-generated rays. */
void prt_bake_bare_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk)
{
    (void)ts;
    uint64_t first = (uint64_t)chunk * c->pass.per_chunk;
    uint64_t end = first + c->pass.per_chunk < c->bare.count ? first + c->pass.per_chunk : c->bare.count;
    struct RTCIntersectContext ictx;
    rtcInitIntersectContext(&ictx);
    for (uint64_t i = first; i < end; i++)
        rtcOccluded1(c->dev.scene, &ictx, &c->bare.rays[i]);
}

bool prt_bake_bare_occlusion(const prt_scene *scene, const prt_bake_params *params, uint32_t rounds,
                             uint64_t *rays, double *seconds, double *cpu_seconds, prt_error *err)
{
    prt_bake_params p = *params;
    p.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED);
    p.progress = NULL;
    prt_bake_ctx *c = calloc(1, sizeof *c);
    if (!c)
        return prt_fail(err, "bake: out of memory");
    bool ok = false;
    if (!ctx_init(c, scene, &p, err))
        goto done;
    if (rounds < 1)
        rounds = 1;
    uint64_t most = 0; /* rays of the largest round */
    for (uint32_t k = 0; k < rounds; k++) {
        uint64_t n = 0;
        for (uint32_t v = k; v < c->V; v += rounds)
            n += c->active[v] ? (uint64_t)c->S : 0;
        most = n > most ? n : most;
    }
    c->bare.rays = malloc(sizeof(struct RTCRay) * (most ? most : 1));
    if (!c->bare.rays) {
        prt_fail(err, "bake: out of memory for %llu rays", (unsigned long long)most);
        goto done;
    }
    *rays = 0;
    *seconds = 0;
    *cpu_seconds = 0;
    for (uint32_t round = 0; round < rounds; round++) {
        uint64_t k = 0;
        for (uint32_t v = round; v < c->V; v += rounds) {
            if (!c->active[v])
                continue;
            prt_bake_frame f;
            prt_bake_point_frame(c, v, &f);
            float dir[3];
            for (int s = 0; s < c->S; s++) {
                prt_bake_frame_dir(&f, &c->tab, s, dir);
                prt_bake_ray_init(&c->bare.rays[k++], f.origin, dir);
            }
        }
        c->bare.count = k;
        c->pass.per_chunk = 4096;
        const uint32_t items = (uint32_t)((k + c->pass.per_chunk - 1) / c->pass.per_chunk);
        double units = 0;
        double t0 = prt_now_seconds();
        prt_bake_run_pass(c, PRT_BAKE_PASS_BARE, items, &units, 1);
        *seconds += prt_now_seconds() - t0;
        *rays += k;
        for (int i = 0; i < c->threads; i++)
            *cpu_seconds += c->ts[i].cpu_seconds;
    }
    ok = true;
done:
    ctx_free(c);
    free(c);
    return ok;
}
