/* The transfer bake: pass 0 traces every bake point's rays once (unshadowed
 * and shadowed transfer, glossy matrices, hits for interreflection); each
 * bounce pass then gathers the previous bounce's exit transfer at the stored
 * hits; a last pass estimates the Monte Carlo standard error on a subset of
 * vertices. See bake.h for the model and the memory bound.
 *
 * Determinism: a bake point's result depends only on its index (its rays
 * come from a hash of (seed, index)) and is accumulated in sample order, so
 * the thread count and scheduling never change a bit of the output. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bake/bake.h"
#include "bake/bake_internal.h"
#include "core/timer.h"

#define CHUNK 64                 /* bake points per work item */
#define VAR_DIFFUSE_POINTS 512   /* vertices in the diffuse error estimate */
#define VAR_GLOSSY_POINTS 128    /* glossy vertices in the glossy error estimate */
#define BACK_BIT 0x80000000u

/* may_alias: the kernels read and write float arrays through this type. */
typedef float v8f __attribute__((vector_size(32), may_alias));

/* Kernels compiled for AVX2 + FMA too, picked at load time where the CPU has
 * them (GCC/clang function multi-versioning). */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__SANITIZE_ADDRESS__) && !defined(PRT_NO_SIMD_CLONES)
#define PRT_SIMD_CLONES __attribute__((target_clones("avx2,fma", "default")))
#else
#define PRT_SIMD_CLONES
#endif


/* A stored hit: triangle (BACK_BIT: the back face of a double-sided
 * material) and barycentrics (u, v) of Embree, quantised to 16 bits. */
typedef struct hit_rec {
    uint32_t prim;
    uint16_t b1, b2;
} hit_rec;

typedef struct chunk_hits {
    uint64_t *mask;   /* CHUNK * mask_words bits: sample s of point i hit; NULL = re-trace */
    hit_rec *recs;    /* in point, then sample order */
    uint32_t start[CHUNK + 1];
} chunk_hits;

enum { PASS_PROBE, PASS_MOVE, PASS_TRACE, PASS_BOUNCE, PASS_VARIANCE, PASS_BARE };

typedef struct thread_state {
    float *y;                 /* n2p SH values (zero padded) */
    float *acc_u, *acc_s;     /* n2p diffuse sums */
    float *acc_i;             /* 3 * n2p */
    float *eq;                /* 3 * n2p interpolated exit transfer */
    float *gm_u, *gm_s;       /* n2 x n2p glossy sums (upper triangle) */
    float *gm_i;              /* 3 x n2 x n2p */
    hit_rec *tmp_recs;        /* the chunk being traced */
    size_t tmp_cap, tmp_n;
    int tmp_failed;
    uint64_t *tmp_mask;       /* CHUNK * mask_words */
    uint32_t tmp_start[CHUNK + 1];
    hit_rec *ph;              /* one point's hits (S) */
    uint32_t *ps;             /* their sample indices */
    double *vd;               /* variance sums: 2 x (1 + 1 + 3) x n2 */
    double *vg;               /* 2 x (1 + 1 + 3) x n2 x n2 */
    double cpu_seconds;       /* thread CPU time of the last pass */
} thread_state;

typedef struct bake_ctx {
    const prt_scene *scene;
    prt_bake_device dev;
    prt_bake_samples tab;
    prt_bake_sh sh;
    int order, n2, n2p, S, bounces, threads;
    uint32_t seed;
    bool want_u, want_s, want_i, trace;
    uint32_t V, P, G;
    float *origin, *normal;     /* 3 per point */
    uint8_t *active;            /* point has a valid normal and a triangle */
    uint32_t loose;             /* vertices of no triangle (not baked) */
    uint32_t *point_vertex;     /* P */
    int32_t *back_point;        /* V: -1 or the back-side point */
    int32_t *glossy_slot;       /* V */
    uint8_t *tri_double;        /* per triangle: material double-sided */
    uint8_t *buried;            /* P: inside closed geometry (bake_buried.c) */
    uint32_t buried_count, moved_count;
    uint32_t *buried_list;      /* the buried points, in order */
    float *moved;               /* per buried point: origin, normal, moved flag (7 floats) */
    prt_bake_samples probe_few; /* PRT_BAKE_PROBE_FEW directions */
    prt_bake_samples probe;     /* PRT_BAKE_PROBE_RAYS directions */
    prt_bake_rings rings;       /* vertex one-rings, once some point is buried */
    float *albedo;              /* 3 per vertex */
    prt_transfer *out_u, *out_s, *out_i;
    float *tsh;                 /* P * n2, interreflected only */
    float *e_prev, *t_cur;      /* P * 3 * n2 */
    int mask_words;
    chunk_hits *chunks;
    uint32_t nchunks;
    size_t hit_budget;
    atomic_size_t hit_bytes;
    atomic_int retraced;
    /* pass control */
    int pass;
    bool final_bounce;
    uint32_t items, per_chunk;
    atomic_uint next_chunk;
    atomic_ullong rays;
    atomic_ullong units;
    atomic_int workers_done;
    thread_state *ts;
    /* variance subset */
    uint32_t nvar;
    uint32_t *var_point;
    uint8_t *var_glossy;
    double *var_out;            /* nvar x 6: diffuse u, s, i; glossy u, s, i */
    /* bare occlusion */
    struct RTCRay *bare_rays;
    uint64_t bare_count;
    /* progress */
    double t0, units_total;
    const prt_bake_params *params;
    const char *stage;
} bake_ctx;

int prt_bake_policy_count(const prt_bake_params *params)
{
    uint32_t p = params->policies & PRT_BAKE_ALL_POLICIES;
    if (!p)
        return 1;
    return (p & 1) + ((p >> 1) & 1) + ((p >> 2) & 1);
}

static void *aligned_zalloc(size_t bytes)
{
    bytes = (bytes + 63) & ~(size_t)63;
    void *p = aligned_alloc(64, bytes ? bytes : 64);
    if (p)
        memset(p, 0, bytes);
    return p;
}

/* ---- Setup ----------------------------------------------------------------- */

static void thread_state_free(thread_state *t)
{
    free(t->y);
    free(t->acc_u);
    free(t->acc_s);
    free(t->acc_i);
    free(t->eq);
    free(t->gm_u);
    free(t->gm_s);
    free(t->gm_i);
    free(t->tmp_recs);
    free(t->tmp_mask);
    free(t->ph);
    free(t->ps);
    free(t->vd);
    free(t->vg);
    memset(t, 0, sizeof *t);
}

static bool thread_state_init(bake_ctx *c, thread_state *t)
{
    memset(t, 0, sizeof *t);
    size_t n2p = (size_t)c->n2p, n2 = (size_t)c->n2;
    t->y = aligned_zalloc(sizeof(float) * n2p);
    t->acc_u = aligned_zalloc(sizeof(float) * n2p);
    t->acc_s = aligned_zalloc(sizeof(float) * n2p);
    t->acc_i = aligned_zalloc(sizeof(float) * 3 * n2p);
    t->eq = aligned_zalloc(sizeof(float) * 3 * n2p);
    bool glossy = c->G > 0;
    t->gm_u = glossy ? aligned_zalloc(sizeof(float) * n2 * n2p) : NULL;
    t->gm_s = glossy ? aligned_zalloc(sizeof(float) * n2 * n2p) : NULL;
    t->gm_i = glossy ? aligned_zalloc(sizeof(float) * 3 * n2 * n2p) : NULL;
    t->tmp_mask = malloc(sizeof(uint64_t) * CHUNK * (size_t)c->mask_words);
    t->ph = malloc(sizeof(hit_rec) * (size_t)c->S);
    t->ps = malloc(sizeof(uint32_t) * (size_t)c->S);
    t->vd = calloc(2 * 5 * n2, sizeof(double));
    t->vg = glossy ? calloc(2 * 5 * n2 * n2, sizeof(double)) : NULL;
    if (!t->y || !t->acc_u || !t->acc_s || !t->acc_i || !t->eq || !t->tmp_mask || !t->ph || !t->ps ||
        !t->vd || (glossy && (!t->gm_u || !t->gm_s || !t->gm_i || !t->vg))) {
        thread_state_free(t);
        return false;
    }
    return true;
}

static void ctx_free(bake_ctx *c)
{
    if (c->ts) {
        for (int i = 0; i < c->threads; i++)
            thread_state_free(&c->ts[i]);
        free(c->ts);
    }
    if (c->chunks) {
        for (uint32_t i = 0; i < c->nchunks; i++) {
            free(c->chunks[i].mask);
            free(c->chunks[i].recs);
        }
        free(c->chunks);
    }
    prt_bake_device_destroy(&c->dev);
    prt_bake_samples_free(&c->tab);
    prt_bake_samples_free(&c->probe_few);
    prt_bake_samples_free(&c->probe);
    prt_bake_rings_free(&c->rings);
    free(c->buried);
    free(c->buried_list);
    free(c->moved);
    free(c->origin);
    free(c->normal);
    free(c->active);
    free(c->point_vertex);
    free(c->back_point);
    free(c->glossy_slot);
    free(c->tri_double);
    free(c->albedo);
    free(c->tsh);
    free(c->e_prev);
    free(c->t_cur);
    free(c->var_point);
    free(c->var_glossy);
    free(c->var_out);
    free(c->bare_rays);
}

static int online_cpus(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)(n > 256 ? 256 : n) : 1;
}

static float len3(const float v[3]) { return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* Validates the scene and params, builds the Embree scene and every bake
 * point's origin and normal. */
static bool ctx_init(bake_ctx *c, const prt_scene *scene, const prt_bake_params *p, prt_error *err)
{
    memset(c, 0, sizeof *c);
    c->scene = scene;
    c->params = p;
    c->order = p->order ? p->order : PRT_BAKE_DEFAULT_ORDER;
    c->S = p->samples ? p->samples : PRT_BAKE_DEFAULT_SAMPLES;
    c->bounces = p->bounces ? p->bounces : PRT_BAKE_DEFAULT_BOUNCES;
    c->threads = p->threads > 0 ? p->threads : online_cpus();
    if (c->threads > 256)
        c->threads = 256;
    c->seed = p->seed;
    c->hit_budget = p->hit_memory ? p->hit_memory : PRT_BAKE_DEFAULT_HIT_MEMORY;
    uint32_t pol = p->policies & PRT_BAKE_ALL_POLICIES;
    if (p->policies & ~PRT_BAKE_ALL_POLICIES)
        return prt_fail(err, "bake: unknown policy bits 0x%x", p->policies);
    if (!pol)
        pol = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED);
    c->want_u = pol & PRT_BAKE_POLICY_BIT(PRT_POLICY_UNSHADOWED);
    c->want_s = pol & PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED);
    c->want_i = pol & PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED);
    c->trace = c->want_s || c->want_i;
    if (c->order < PRT_BAKE_MIN_ORDER || c->order > PRT_BAKE_MAX_ORDER)
        return prt_fail(err, "bake: order %d is outside %d..%d", c->order, PRT_BAKE_MIN_ORDER,
                        PRT_BAKE_MAX_ORDER);
    if (c->S < 1 || c->S > PRT_BAKE_MAX_SAMPLES)
        return prt_fail(err, "bake: %d samples is outside 1..%d", c->S, PRT_BAKE_MAX_SAMPLES);
    if (c->want_i && (c->bounces < 1 || c->bounces > PRT_BAKE_MAX_BOUNCES))
        return prt_fail(err, "bake: %d bounces is outside 1..%d", c->bounces, PRT_BAKE_MAX_BOUNCES);
    if (!scene->positions || !scene->normals || !scene->indices || !scene->materials)
        return prt_fail(err, "bake: the scene lacks positions, normals, indices or materials");
    if (scene->triangle_count > 0x7FFFFFFFu)
        return prt_fail(err, "bake: too many triangles (%u)", scene->triangle_count);
    c->n2 = c->order * c->order;
    c->n2p = (c->n2 + 7) & ~7;
    c->mask_words = (c->S + 63) / 64;
    c->V = scene->vertex_count;
    prt_bake_sh_init(&c->sh, c->order);

    /* Materials: glossy slots, albedo, double-sidedness. */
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
        c->back_point[v] = (c->want_i && m->double_sided) ? (int32_t)(V + doubles++) : -1;
    }
    for (uint32_t t = 0; t < scene->triangle_count; t++) {
        uint32_t i0 = scene->indices[3 * t];
        uint32_t mi = (i0 < V && scene->vertex_material) ? scene->vertex_material[i0] : 0;
        c->tri_double[t] = mi < scene->material_count && scene->materials[mi].double_sided;
    }
    c->P = V + doubles;

    if (!prt_bake_device_create(&c->dev, scene, c->threads, err))
        return false;
    if (!prt_bake_samples_init(&c->tab, c->S, err))
        return false;
    if (c->trace && (!prt_bake_samples_init(&c->probe_few, PRT_BAKE_PROBE_FEW, err) ||
                     !prt_bake_samples_init(&c->probe, PRT_BAKE_PROBE_RAYS, err)))
        return false;

    /* Bake points: normal, best-aligned adjacent triangle, shortest edge. */
    const uint32_t P = c->P;
    c->origin = malloc(sizeof(float) * 3 * P);
    c->normal = malloc(sizeof(float) * 3 * P);
    c->active = calloc(P, 1);
    c->buried = calloc(P, 1);
    c->point_vertex = malloc(sizeof(uint32_t) * P);
    float *best = malloc(sizeof(float) * V);
    float *towards = calloc(3 * (size_t)V, sizeof(float));
    float *edge = malloc(sizeof(float) * V);
    float *fallback = calloc(3 * (size_t)V, sizeof(float));
    if (!c->origin || !c->normal || !c->active || !c->buried || !c->point_vertex || !best || !towards ||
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
        float l = len3(n);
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
        float fl = len3(fn);
        if (!(fl > 0))
            continue;
        for (int k = 0; k < 3; k++)
            fn[k] /= fl;
        for (int corner = 0; corner < 3; corner++) {
            uint32_t v = tri[corner];
            const float *pv = pos + 3 * v, *pn = pos + 3 * tri[(corner + 1) % 3];
            float d[3] = {pn[0] - pv[0], pn[1] - pv[1], pn[2] - pv[2]};
            float el = len3(d);
            if (el > 0 && el < edge[v])
                edge[v] = el;
            const float *nv = c->normal + 3 * v;
            float score = c->active[v] ? fabsf(fn[0] * nv[0] + fn[1] * nv[1] + fn[2] * nv[2]) : 0.0f;
            if (score > best[v]) {
                best[v] = score;
                float to[3] = {cen[0] - pv[0], cen[1] - pv[1], cen[2] - pv[2]};
                float tl = len3(to);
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

    c->ts = calloc((size_t)c->threads, sizeof(thread_state));
    if (!c->ts)
        return prt_fail(err, "bake: out of memory");
    for (int i = 0; i < c->threads; i++)
        if (!thread_state_init(c, &c->ts[i]))
            return prt_fail(err, "bake: out of memory for %d threads' buffers", c->threads);
    return true;
}

/* ---- Kernels ----------------------------------------------------------------- */

/* m (rows of n2p floats, 32-byte aligned) += y y^T on and above the diagonal,
 * in blocks of 8 columns. */
PRT_SIMD_CLONES static void rank1_upper(float *m, int n2, int n2p, const float *y)
{
    for (int j = 0; j < n2; j++) {
        v8f yj = {y[j], y[j], y[j], y[j], y[j], y[j], y[j], y[j]};
        v8f *row = (v8f *)(m + (size_t)j * n2p);
        const v8f *yv = (const v8f *)y;
        for (int kb = j >> 3; kb < (n2p >> 3); kb++)
            row[kb] += yj * yv[kb];
    }
}

/* m (n2 rows of n2p) += a e^T for a full matrix. */
PRT_SIMD_CLONES static void rank1_full(float *m, int n2, int n2p, const float *a, const float *e)
{
    const v8f *ev = (const v8f *)e;
    for (int j = 0; j < n2; j++) {
        v8f aj = {a[j], a[j], a[j], a[j], a[j], a[j], a[j], a[j]};
        v8f *row = (v8f *)(m + (size_t)j * n2p);
        for (int kb = 0; kb < (n2p >> 3); kb++)
            row[kb] += aj * ev[kb];
    }
}

static void ray_init(struct RTCRay *r, const float o[3], const float d[3])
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

/* Traces with closest hit; returns 0 for an escaped ray, 1 for a hit that
 * reflects (rec filled), 2 for a blocked ray that reflects nothing (back
 * face of a single-sided material). */
static int trace_hit(bake_ctx *c, const float o[3], const float d[3], hit_rec *rec)
{
    struct RTCIntersectContext ictx;
    rtcInitIntersectContext(&ictx);
    struct RTCRayHit rh;
    ray_init(&rh.ray, o, d);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(c->dev.scene, &ictx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
        return 0;
    uint32_t prim = rh.hit.primID;
    const uint32_t *tri = c->scene->indices + 3 * (size_t)prim;
    const float *pos = c->dev.positions;
    const float *a = pos + 3 * tri[0], *b = pos + 3 * tri[1], *q = pos + 3 * tri[2];
    float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    float e2[3] = {q[0] - a[0], q[1] - a[1], q[2] - a[2]};
    float ng[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                   e1[0] * e2[1] - e1[1] * e2[0]};
    bool back = ng[0] * d[0] + ng[1] * d[1] + ng[2] * d[2] > 0;
    if (back && !c->tri_double[prim])
        return 2;
    float u = fminf(fmaxf(rh.hit.u, 0.0f), 1.0f), v = fminf(fmaxf(rh.hit.v, 0.0f), 1.0f);
    rec->prim = prim | (back ? BACK_BIT : 0);
    rec->b1 = (uint16_t)(u * 65535.0f + 0.5f);
    rec->b2 = (uint16_t)(v * 65535.0f + 0.5f);
    return 1;
}

static bool trace_occluded(bake_ctx *c, const float o[3], const float d[3])
{
    struct RTCIntersectContext ictx;
    rtcInitIntersectContext(&ictx);
    struct RTCRay r;
    ray_init(&r, o, d);
    rtcOccluded1(c->dev.scene, &ictx, &r);
    return r.tfar < 0.0f;
}

/* eq[c][k] (3 rows of n2p) = exit transfer of the previous bounce at a hit
 * (e_prev rows are n2p long, zero padded). */
PRT_SIMD_CLONES static void interpolate_exit(const bake_ctx *c, const hit_rec *rec, float *eq)
{
    uint32_t prim = rec->prim & ~BACK_BIT;
    bool back = rec->prim & BACK_BIT;
    const uint32_t *tri = c->scene->indices + 3 * (size_t)prim;
    float w1 = rec->b1 * (1.0f / 65535.0f), w2 = rec->b2 * (1.0f / 65535.0f), w0 = 1.0f - w1 - w2;
    const int nb = 3 * c->n2p / 8;
    const v8f *e[3];
    for (int corner = 0; corner < 3; corner++) {
        uint32_t v = tri[corner];
        uint32_t pt = back ? (uint32_t)c->back_point[v] : v;
        e[corner] = (const v8f *)(c->e_prev + (size_t)pt * 3 * c->n2p);
    }
    v8f a = {w0, w0, w0, w0, w0, w0, w0, w0}, b = {w1, w1, w1, w1, w1, w1, w1, w1};
    v8f d = {w2, w2, w2, w2, w2, w2, w2, w2};
    v8f *out = (v8f *)eq;
    for (int k = 0; k < nb; k++)
        out[k] = a * e[0][k] + b * e[1][k] + d * e[2][k];
}

static void point_frame(const bake_ctx *c, uint32_t p, prt_bake_frame *f)
{
    int uniform = p < c->V && c->glossy_slot[p] >= 0;
    prt_bake_frame_init(f, c->origin + 3 * (size_t)p, c->normal + 3 * (size_t)p, c->seed, p, uniform);
}

/* ---- Buried points: probe and move (bake_buried.c) ---------------------------- */

/* Back faces of single-sided materials hit by the rays of table `tab` from f. */
static int probe_backs(bake_ctx *c, const prt_bake_frame *f, const prt_bake_samples *tab)
{
    int backs = 0;
    float dir[3];
    for (int k = 0; k < tab->count; k++) {
        prt_bake_frame_dir(f, tab, k, dir);
        hit_rec rec;
        backs += trace_hit(c, f->origin, dir, &rec) == 2;
    }
    atomic_fetch_add_explicit(&c->rays, (uint64_t)tab->count, memory_order_relaxed);
    return backs;
}

/* Whether (origin, unit normal) lies inside closed geometry: a few rays
 * first, all PRT_BAKE_PROBE_RAYS where a third of those end on back faces
 * (`full`; the bisection of move_point, deciding only near a junction where
 * the answer flips from all to none, takes the few). */
static bool probe_buried(bake_ctx *c, const float origin[3], const float n[3], uint32_t point, bool full)
{
    prt_bake_frame f;
    prt_bake_frame_init(&f, origin, n, c->seed ^ 0x9E3779B9u, point, 1);
    int few = probe_backs(c, &f, &c->probe_few);
    if (!full)
        return 2 * few > PRT_BAKE_PROBE_FEW;
    if (3 * few < PRT_BAKE_PROBE_FEW)
        return false;
    return 2 * probe_backs(c, &f, &c->probe) > PRT_BAKE_PROBE_RAYS;
}

static void probe_chunk(bake_ctx *c, thread_state *ts, uint32_t chunk)
{
    (void)ts;
    uint32_t first = chunk * CHUNK, end = first + CHUNK < c->P ? first + CHUNK : c->P;
    for (uint32_t p = first; p < end; p++)
        c->buried[p] = c->active[p] &&
                       probe_buried(c, c->origin + 3 * (size_t)p, c->normal + 3 * (size_t)p, p, true);
}

/* Searches the edges from buried point p to its visible neighbours for the
 * nearest point outside (bisection on the probe test, origins and normals
 * interpolated like the surface); out: origin, normal, 1 if found. */
static void move_point(bake_ctx *c, uint32_t p, float out[7])
{
    const uint32_t v = c->point_vertex[p];
    const bool back = p >= c->V;
    const float *o0 = c->origin + 3 * (size_t)p, *n0 = c->normal + 3 * (size_t)p;
    float best = INFINITY;
    out[6] = 0;
    for (uint32_t e = c->rings.start[v]; e < c->rings.start[v + 1]; e++) {
        uint32_t u = c->rings.next[e];
        bool seen = false;
        for (uint32_t e2 = c->rings.start[v]; e2 < e && !seen; e2++)
            seen = c->rings.next[e2] == u;
        int32_t q = back ? c->back_point[u] : (int32_t)u;
        if (seen || q < 0 || c->buried[q] || !c->active[q])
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
            float l = len3(n);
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
        float dist = len3(d);
        if (dist < best) {
            best = dist;
            memcpy(out, ho, sizeof ho);
            memcpy(out + 3, hn, sizeof hn);
            out[6] = 1;
        }
    }
}

static void move_chunk(bake_ctx *c, thread_state *ts, uint32_t chunk)
{
    (void)ts;
    uint32_t first = chunk * c->per_chunk;
    uint32_t end = first + c->per_chunk < c->buried_count ? first + c->per_chunk : c->buried_count;
    for (uint32_t i = first; i < end; i++)
        move_point(c, c->buried_list[i], c->moved + 7 * (size_t)i);
}

/* ---- Pass 0: trace --------------------------------------------------------- */

static void store_glossy(const bake_ctx *c, const float *acc, float scale, float *out)
{
    const int n2 = c->n2, n2p = c->n2p;
    for (int j = 0; j < n2; j++)
        for (int k = 0; k < n2; k++)
            out[j * n2 + k] = scale * (k >= j ? acc[j * n2p + k] : acc[k * n2p + j]);
}

static void accumulate_unshadowed(const bake_ctx *c, thread_state *ts, float w, bool glossy)
{
    for (int i = 0; i < c->n2; i++)
        ts->acc_u[i] += w * ts->y[i];
    if (glossy)
        rank1_upper(ts->gm_u, c->n2, c->n2p, ts->y);
}

static int by_point(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

/* The unshadowed sums of moved point p from its vertex's own origin and
 * normal (kept in c->moved by find_buried). */
static void unshadowed_at_vertex(bake_ctx *c, thread_state *ts, uint32_t p, bool glossy)
{
    const uint32_t *at = bsearch(&p, c->buried_list, c->buried_count, sizeof p, by_point);
    const float *home = c->moved + 7 * (size_t)(at - c->buried_list);
    prt_bake_frame f;
    int uniform = p < c->V && c->glossy_slot[p] >= 0;
    prt_bake_frame_init(&f, home, home + 3, c->seed, p, uniform);
    float dir[3];
    for (int s = 0; s < c->S; s++) {
        float z = prt_bake_frame_dir(&f, &c->tab, s, dir);
        prt_bake_sh_eval(&c->sh, dir, ts->y);
        accumulate_unshadowed(c, ts, f.uniform ? 2.0f * z : 1.0f, glossy);
    }
}

static void trace_point(bake_ctx *c, thread_state *ts, uint32_t p, uint32_t li)
{
    const int n2 = c->n2, n2p = c->n2p, S = c->S;
    const bool record = c->want_i;
    uint64_t *mask = ts->tmp_mask + (size_t)li * c->mask_words;
    memset(mask, 0, sizeof(uint64_t) * c->mask_words);
    ts->tmp_start[li] = (uint32_t)ts->tmp_n;
    if (!c->active[p]) {
        ts->tmp_start[li + 1] = (uint32_t)ts->tmp_n;
        return; /* no normal: zero transfer */
    }
    prt_bake_frame f;
    point_frame(c, p, &f);
    int32_t g = p < c->V ? c->glossy_slot[p] : -1;
    memset(ts->acc_u, 0, sizeof(float) * n2p);
    memset(ts->acc_s, 0, sizeof(float) * n2p);
    if (g >= 0) {
        memset(ts->gm_u, 0, sizeof(float) * n2 * n2p);
        memset(ts->gm_s, 0, sizeof(float) * n2 * n2p);
    }
    /* A moved buried point keeps its unshadowed transfer at the vertex
     * (it ignores geometry, and an unshadowed-only bake moves nothing). */
    const bool moved = c->buried[p] == 2, want_u = c->want_u && !moved;
    const bool glossy_u = g >= 0 && c->want_u;
    const bool glossy_s = g >= 0 && (c->want_s || c->want_i);
    if (moved && c->want_u)
        unshadowed_at_vertex(c, ts, p, glossy_u);
    uint64_t rays = 0;
    float dir[3];
    for (int s = 0; s < S; s++) {
        float z = prt_bake_frame_dir(&f, &c->tab, s, dir);
        float w = f.uniform ? 2.0f * z : 1.0f;
        if (want_u) {
            prt_bake_sh_eval(&c->sh, dir, ts->y);
            accumulate_unshadowed(c, ts, w, glossy_u);
        }
        if (!c->trace)
            continue;
        rays++;
        bool blocked;
        if (record) {
            hit_rec rec;
            int h = trace_hit(c, f.origin, dir, &rec);
            blocked = h != 0;
            if (h == 1 && !ts->tmp_failed) {
                if (ts->tmp_n == ts->tmp_cap) {
                    size_t cap = ts->tmp_cap ? 2 * ts->tmp_cap : 4096;
                    hit_rec *nr = realloc(ts->tmp_recs, cap * sizeof(hit_rec));
                    if (!nr)
                        ts->tmp_failed = 1; /* this chunk's bounces re-trace */
                    else {
                        ts->tmp_recs = nr;
                        ts->tmp_cap = cap;
                    }
                }
                if (!ts->tmp_failed) {
                    ts->tmp_recs[ts->tmp_n++] = rec;
                    mask[s >> 6] |= 1ull << (s & 63);
                }
            }
        } else {
            blocked = trace_occluded(c, f.origin, dir);
        }
        if (!blocked) {
            if (!want_u) /* blocked rays need no SH values */
                prt_bake_sh_eval(&c->sh, dir, ts->y);
            for (int i = 0; i < n2; i++)
                ts->acc_s[i] += w * ts->y[i];
            if (glossy_s)
                rank1_upper(ts->gm_s, n2, n2p, ts->y);
        }
    }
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
    if (c->want_i)
        for (int i = 0; i < n2; i++)
            c->tsh[(size_t)p * n2 + i] = ts->acc_s[i] * inv;
}

static void trace_chunk(bake_ctx *c, thread_state *ts, uint32_t chunk)
{
    uint32_t first = chunk * CHUNK, end = first + CHUNK < c->P ? first + CHUNK : c->P;
    ts->tmp_n = 0;
    ts->tmp_failed = 0;
    for (uint32_t p = first; p < end; p++)
        trace_point(c, ts, p, p - first);
    if (!c->want_i)
        return;
    chunk_hits *ch = &c->chunks[chunk];
    size_t mask_bytes = sizeof(uint64_t) * CHUNK * (size_t)c->mask_words;
    size_t bytes = ts->tmp_n * sizeof(hit_rec) + mask_bytes;
    if (ts->tmp_failed) {
        atomic_store(&c->retraced, 1);
        return;
    }
    size_t before = atomic_fetch_add(&c->hit_bytes, bytes);
    if (before + bytes > c->hit_budget) {
        atomic_fetch_sub(&c->hit_bytes, bytes);
        atomic_store(&c->retraced, 1);
        return;
    }
    ch->mask = malloc(mask_bytes);
    ch->recs = malloc(ts->tmp_n ? ts->tmp_n * sizeof(hit_rec) : 1);
    if (!ch->mask || !ch->recs) {
        free(ch->mask);
        free(ch->recs);
        ch->mask = NULL;
        ch->recs = NULL;
        atomic_fetch_sub(&c->hit_bytes, bytes);
        atomic_store(&c->retraced, 1);
        return;
    }
    memcpy(ch->mask, ts->tmp_mask, mask_bytes);
    if (ts->tmp_n)
        memcpy(ch->recs, ts->tmp_recs, ts->tmp_n * sizeof(hit_rec));
    memcpy(ch->start, ts->tmp_start, sizeof ch->start);
}

/* ---- Bounce passes ---------------------------------------------------------- */

/* The reflecting hits of point p: from storage, or traced again. */
static uint32_t point_hits(bake_ctx *c, thread_state *ts, uint32_t p, const prt_bake_frame *f)
{
    const chunk_hits *ch = &c->chunks[p / CHUNK];
    uint32_t li = p % CHUNK, n = 0;
    if (ch->mask) {
        const uint64_t *mask = ch->mask + (size_t)li * c->mask_words;
        const hit_rec *r = ch->recs + ch->start[li];
        for (int w = 0; w < c->mask_words; w++) {
            uint64_t bits = mask[w];
            while (bits) {
                int b = __builtin_ctzll(bits);
                bits &= bits - 1;
                ts->ps[n] = (uint32_t)(w * 64 + b);
                ts->ph[n] = r[n];
                n++;
            }
        }
        return n;
    }
    float dir[3];
    for (int s = 0; s < c->S; s++) {
        prt_bake_frame_dir(f, &c->tab, s, dir);
        hit_rec rec;
        if (trace_hit(c, f->origin, dir, &rec) == 1) {
            ts->ps[n] = (uint32_t)s;
            ts->ph[n] = rec;
            n++;
        }
    }
    atomic_fetch_add_explicit(&c->rays, (uint64_t)c->S, memory_order_relaxed);
    return n;
}

static void bounce_point(bake_ctx *c, thread_state *ts, uint32_t p)
{
    const int n2 = c->n2, n2p = c->n2p, S = c->S;
    float *tc = c->t_cur + (size_t)p * 3 * n2;
    const float *tsh = c->tsh + (size_t)p * n2;
    for (int ch = 0; ch < 3; ch++)
        for (int i = 0; i < n2; i++)
            tc[ch * n2 + i] = tsh[i];
    if (!c->active[p])
        return;
    prt_bake_frame f;
    point_frame(c, p, &f);
    int32_t g = p < c->V ? c->glossy_slot[p] : -1;
    const bool glossy = c->final_bounce && g >= 0;
    uint32_t n = point_hits(c, ts, p, &f);
    memset(ts->acc_i, 0, sizeof(float) * 3 * n2p);
    if (glossy)
        memset(ts->gm_i, 0, sizeof(float) * 3 * n2 * n2p);
    float dir[3];
    for (uint32_t h = 0; h < n; h++) {
        interpolate_exit(c, &ts->ph[h], ts->eq);
        float w = 1.0f;
        if (f.uniform) {
            float z = prt_bake_frame_dir(&f, &c->tab, (int)ts->ps[h], dir);
            w = 2.0f * z;
            if (glossy) {
                prt_bake_sh_eval(&c->sh, dir, ts->y);
                for (int ch = 0; ch < 3; ch++)
                    rank1_full(ts->gm_i + (size_t)ch * n2 * n2p, n2, n2p, ts->y, ts->eq + ch * n2p);
            }
        }
        for (int k = 0; k < 3 * n2p; k++)
            ts->acc_i[k] += w * ts->eq[k];
    }
    const float inv = 1.0f / (float)S;
    for (int ch = 0; ch < 3; ch++)
        for (int i = 0; i < n2; i++)
            tc[ch * n2 + i] += ts->acc_i[ch * n2p + i] * inv;
    if (glossy) {
        float *m = c->out_i->glossy + (size_t)g * 3 * n2 * n2;
        const float ginv = (float)(2 * M_PI) / (float)S;
        for (int ch = 2; ch >= 0; ch--) /* channel 0 holds the direct part: read it last */
            for (int j = 0; j < n2; j++)
                for (int k = 0; k < n2; k++)
                    m[(ch * n2 + j) * n2 + k] = m[j * n2 + k] + ginv * ts->gm_i[((size_t)ch * n2 + j) * n2p + k];
    }
}

static void bounce_chunk(bake_ctx *c, thread_state *ts, uint32_t chunk)
{
    uint32_t first = chunk * CHUNK, end = first + CHUNK < c->P ? first + CHUNK : c->P;
    for (uint32_t p = first; p < end; p++)
        bounce_point(c, ts, p);
}

/* ---- Error estimate ---------------------------------------------------------- */

/* Sample variance of the mean of every transfer entry at one vertex,
 * recomputing each sample's contribution X_s: sums of var over entries into
 * out[0..5] (diffuse u, s, i; glossy u, s, i). The iid formula: for the
 * stratified (Hammersley) samples the true error is lower, so this is an
 * upper estimate. */
static void variance_point(bake_ctx *c, thread_state *ts, uint32_t vi, double *out)
{
    uint32_t p = c->var_point[vi];
    const int n2 = c->n2, n2p = c->n2p, S = c->S;
    for (int k = 0; k < 6; k++)
        out[k] = 0;
    if (!c->active[p] || S < 2)
        return;
    prt_bake_frame f;
    point_frame(c, p, &f);
    const bool glossy = c->var_glossy[vi];
    /* vd layout: [sum|sq][policy 0..4 (u, s, i r, g, b)][n2] */
    double *sd = ts->vd, *qd = ts->vd + 5 * n2;
    memset(ts->vd, 0, sizeof(double) * 10 * n2);
    size_t n4 = (size_t)n2 * n2;
    double *sg = ts->vg, *qg = glossy ? ts->vg + 5 * n4 : NULL;
    if (glossy)
        memset(ts->vg, 0, sizeof(double) * 10 * n4);
    /* Entries of the wanted policies only: k0 .. k1 - 1 of (u, s, i r, g, b). */
    const int k0 = c->want_u ? 0 : c->want_s ? 1 : 2, k1 = c->want_i ? 5 : c->want_s ? 2 : 1;
    float dir[3];
    for (int s = 0; s < S; s++) {
        float z = prt_bake_frame_dir(&f, &c->tab, s, dir);
        double w = f.uniform ? 2.0 * z : 1.0;
        prt_bake_sh_eval(&c->sh, dir, ts->y);
        int h = 0;
        hit_rec rec;
        if (c->want_i)
            h = trace_hit(c, f.origin, dir, &rec);
        else if (c->want_s)
            h = trace_occluded(c, f.origin, dir) ? 2 : 0;
        if (c->trace)
            atomic_fetch_add_explicit(&c->rays, 1, memory_order_relaxed);
        double vis = h == 0 ? 1.0 : 0.0;
        if (h == 1)
            interpolate_exit(c, &rec, ts->eq);
        for (int i = 0; i < n2; i++) {
            double x[5];
            x[0] = w * ts->y[i];
            x[1] = vis * x[0];
            for (int ch = 0; ch < 3; ch++)
                x[2 + ch] = x[1] + (h == 1 ? w * ts->eq[ch * n2p + i] : 0.0);
            for (int k = k0; k < k1; k++) {
                sd[k * n2 + i] += x[k];
                qd[k * n2 + i] += x[k] * x[k];
            }
        }
        if (!glossy)
            continue;
        const double tp = 2 * M_PI;
        for (int j = 0; j < n2; j++)
            for (int k = 0; k < n2; k++) {
                double x[5];
                x[0] = tp * ts->y[j] * ts->y[k];
                x[1] = vis * x[0];
                for (int ch = 0; ch < 3; ch++)
                    x[2 + ch] = x[1] + (h == 1 ? tp * ts->y[j] * ts->eq[ch * n2p + k] : 0.0);
                size_t e = (size_t)j * n2 + k;
                for (int q = k0; q < k1; q++) {
                    sg[q * n4 + e] += x[q];
                    qg[q * n4 + e] += x[q] * x[q];
                }
            }
    }
    /* var of the mean = (sum x^2 - (sum x)^2 / S) / (S (S - 1)) */
    const double norm = 1.0 / ((double)S * (S - 1));
    for (int k = k0; k < k1; k++)
        for (int i = 0; i < n2; i++) {
            double v = (qd[k * n2 + i] - sd[k * n2 + i] * sd[k * n2 + i] / S) * norm;
            out[k < 2 ? k : 2] += v > 0 ? v : 0;
        }
    if (glossy)
        for (int k = k0; k < k1; k++)
            for (size_t e = 0; e < n4; e++) {
                double v = (qg[k * n4 + e] - sg[k * n4 + e] * sg[k * n4 + e] / S) * norm;
                out[3 + (k < 2 ? k : 2)] += v > 0 ? v : 0;
            }
}

static void variance_chunk(bake_ctx *c, thread_state *ts, uint32_t chunk)
{
    uint32_t first = chunk * c->per_chunk;
    uint32_t end = first + c->per_chunk < c->nvar ? first + c->per_chunk : c->nvar;
    for (uint32_t i = first; i < end; i++)
        variance_point(c, ts, i, c->var_out + 6 * (size_t)i);
}

/* ---- Bare occlusion (benchmark baseline) --------------------------------------- */

static void bare_chunk(bake_ctx *c, thread_state *ts, uint32_t chunk)
{
    (void)ts;
    uint64_t first = (uint64_t)chunk * c->per_chunk;
    uint64_t end = first + c->per_chunk < c->bare_count ? first + c->per_chunk : c->bare_count;
    struct RTCIntersectContext ictx;
    rtcInitIntersectContext(&ictx);
    for (uint64_t i = first; i < end; i++)
        rtcOccluded1(c->dev.scene, &ictx, &c->bare_rays[i]);
}

/* ---- Threads ------------------------------------------------------------------ */

typedef struct worker_arg {
    bake_ctx *c;
    thread_state *ts;
} worker_arg;

static double thread_cpu_seconds(void)
{
    struct timespec t;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0)
        return 0;
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void *worker(void *arg)
{
    worker_arg *a = arg;
    bake_ctx *c = a->c;
    double cpu0 = thread_cpu_seconds();
    for (;;) {
        uint32_t chunk = atomic_fetch_add(&c->next_chunk, 1);
        if (chunk >= c->items)
            break;
        switch (c->pass) {
        case PASS_PROBE: probe_chunk(c, a->ts, chunk); break;
        case PASS_MOVE: move_chunk(c, a->ts, chunk); break;
        case PASS_TRACE: trace_chunk(c, a->ts, chunk); break;
        case PASS_BOUNCE: bounce_chunk(c, a->ts, chunk); break;
        case PASS_VARIANCE: variance_chunk(c, a->ts, chunk); break;
        default: bare_chunk(c, a->ts, chunk); break;
        }
        atomic_fetch_add_explicit(&c->units, 1, memory_order_relaxed);
    }
    a->ts->cpu_seconds = thread_cpu_seconds() - cpu0;
    atomic_fetch_add(&c->workers_done, 1);
    return NULL;
}

static void report_progress(bake_ctx *c, double base_units, double unit_weight)
{
    const prt_bake_params *p = c->params;
    if (!p || !p->progress)
        return;
    prt_bake_progress pr;
    double done = base_units + unit_weight * (double)atomic_load(&c->units);
    pr.fraction = c->units_total > 0 ? fmin(done / c->units_total, 1.0) : 1.0;
    pr.rays = atomic_load(&c->rays);
    pr.seconds = prt_now_seconds() - c->t0;
    pr.stage = c->stage;
    p->progress(p->progress_user, &pr);
}

/* Runs `items` work items of the current pass on c->threads threads; the
 * calling thread reports progress. unit_weight: progress units per item. */
static void run_pass(bake_ctx *c, int pass, uint32_t items, double *base_units, double unit_weight)
{
    c->pass = pass;
    c->items = items;
    atomic_store(&c->next_chunk, 0);
    atomic_store(&c->units, 0);
    atomic_store(&c->workers_done, 0);
    pthread_t tid[256];
    worker_arg args[256];
    int started = 0;
    for (int i = 0; i < c->threads; i++) {
        args[i].c = c;
        args[i].ts = &c->ts[i];
        if (pthread_create(&tid[i], NULL, worker, &args[i]) != 0)
            break;
        started++;
    }
    if (started == 0) {
        worker(&args[0]); /* no threads to be had: do it here */
    } else if (c->params && c->params->progress) {
        while (atomic_load(&c->workers_done) < started) {
            struct timespec ts = {0, 200 * 1000 * 1000};
            report_progress(c, *base_units, unit_weight);
            for (int k = 0; k < 20 && atomic_load(&c->workers_done) < started; k++) {
                struct timespec q = {0, ts.tv_nsec / 20};
                nanosleep(&q, NULL);
            }
        }
    }
    for (int i = 0; i < started; i++)
        pthread_join(tid[i], NULL);
    *base_units += unit_weight * items;
    report_progress(c, *base_units, 0);
}

/* ---- Buried points ------------------------------------------------------------- */

/* Fills the rows of buried points in one array (bake_buried.c): rows of len
 * floats per point (row NULL) or per glossy slot; both_sides for arrays that
 * hold back-side points too. */
static bool fill_buried(bake_ctx *c, float *data, size_t len, const int32_t *row, bool both_sides)
{
    if (c->buried_count == c->moved_count || !data)
        return true;
    if (!prt_bake_fill_buried(&c->rings, c->buried, NULL, row, data, len))
        return false;
    return !both_sides || c->P == c->V ||
           prt_bake_fill_buried(&c->rings, c->buried, c->back_point, row, data, len);
}

/* Before pass 0: finds the buried points and moves each to the nearest
 * visible point of its edges (bake_buried.c); what stays buried is filled
 * after each pass. */
static bool find_buried(bake_ctx *c, double *units)
{
    if (!c->trace)
        return true;
    const char *stage = c->stage;
    c->stage = "probe";
    run_pass(c, PASS_PROBE, (c->P + CHUNK - 1) / CHUNK, units, 0);
    bool any = false;
    for (uint32_t p = 0; p < c->P && !any; p++)
        any = c->buried[p];
    c->stage = stage;
    if (!any)
        return true; /* the usual case: no rings needed */
    if (!prt_bake_rings_build(&c->rings, c->scene))
        return false;
    /* A vertex of no triangle is no part of any surface: nothing to move or fill. */
    for (uint32_t p = 0; p < c->P; p++) {
        uint32_t v = c->point_vertex[p];
        c->buried[p] &= c->rings.start[v + 1] > c->rings.start[v];
        c->buried_count += c->buried[p];
    }
    if (!c->buried_count)
        return true;
    c->buried_list = malloc(sizeof(uint32_t) * c->buried_count);
    c->moved = malloc(sizeof(float) * 7 * c->buried_count);
    if (!c->buried_list || !c->moved)
        return false;
    for (uint32_t p = 0, i = 0; p < c->P; p++)
        if (c->buried[p])
            c->buried_list[i++] = p;
    c->stage = "move buried";
    c->per_chunk = 1;
    run_pass(c, PASS_MOVE, c->buried_count, units, 0);
    c->stage = stage;
    for (uint32_t i = 0; i < c->buried_count; i++) {
        float *m = c->moved + 7 * (size_t)i;
        uint32_t p = c->buried_list[i];
        if (!(m[6] > 0))
            continue;
        for (int k = 0; k < 3; k++) { /* swap: c->moved keeps the vertex's own */
            float o = c->origin[3 * (size_t)p + k], n = c->normal[3 * (size_t)p + k];
            c->origin[3 * (size_t)p + k] = m[k];
            c->normal[3 * (size_t)p + k] = m[3 + k];
            m[k] = o;
            m[3 + k] = n;
        }
        c->buried[p] = 2; /* moved: baked where it is seen from now on */
        c->moved_count++;
    }
    return true;
}

/* ---- Outputs -------------------------------------------------------------------- */

static bool transfer_alloc(bake_ctx *c, prt_transfer *t, prt_policy policy)
{
    memset(t, 0, sizeof *t);
    t->policy = policy;
    t->bounces = policy == PRT_POLICY_INTERREFLECTED ? c->bounces : 0;
    t->order = c->order;
    t->samples = c->S;
    t->seed = c->seed;
    t->channels = policy == PRT_POLICY_INTERREFLECTED ? 3 : 1;
    t->vertex_count = c->V;
    size_t n2 = (size_t)c->n2;
    t->diffuse = calloc((size_t)c->V * t->channels * n2 + 1, sizeof(float));
    t->glossy_count = c->G;
    t->glossy_slot = malloc(sizeof(int32_t) * (c->V ? c->V : 1));
    t->glossy = c->G ? calloc((size_t)c->G * t->channels * n2 * n2, sizeof(float)) : NULL;
    if (!t->diffuse || !t->glossy_slot || (c->G && !t->glossy)) {
        prt_transfer_free(t);
        return false;
    }
    memcpy(t->glossy_slot, c->glossy_slot, sizeof(int32_t) * c->V);
    return true;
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
    bake_ctx *c = calloc(1, sizeof *c);
    if (!c)
        return prt_fail(err, "bake: out of memory");
    bool ok = false;
    c->stage = "set-up";
    if (!ctx_init(c, scene, params, err))
        goto done;
    c->t0 = t0;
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
        size_t n2 = (size_t)c->n2;
        c->tsh = calloc((size_t)c->P * n2 + 1, sizeof(float));
        c->e_prev = aligned_zalloc(sizeof(float) * c->P * 3 * (size_t)c->n2p);
        c->t_cur = malloc(sizeof(float) * c->P * 3 * n2);
        c->nchunks = (c->P + CHUNK - 1) / CHUNK;
        c->chunks = calloc(c->nchunks, sizeof(chunk_hits));
        if (!c->tsh || !c->e_prev || !c->t_cur || !c->chunks)
            goto oom;
    }

    /* Variance subset: every dstride-th vertex, every gstride-th glossy vertex. */
    uint32_t dstride = c->V / VAR_DIFFUSE_POINTS + 1, gstride = c->G / VAR_GLOSSY_POINTS + 1;
    c->var_point = malloc(sizeof(uint32_t) * (c->V ? c->V : 1));
    c->var_glossy = malloc(c->V ? c->V : 1);
    if (!c->var_point || !c->var_glossy)
        goto oom;
    for (uint32_t v = 0; v < c->V; v++) {
        bool dg = c->glossy_slot[v] >= 0 && (uint32_t)c->glossy_slot[v] % gstride == 0;
        if (v % dstride == 0 || dg) {
            c->var_point[c->nvar] = v;
            c->var_glossy[c->nvar++] = dg;
        }
    }
    c->var_out = calloc(6 * (size_t)c->nvar + 1, sizeof(double));
    if (!c->var_out)
        goto oom;

    /* Progress units: one per bake point in pass 0 (S rays), a quarter per
     * point and bounce, one per error-estimate point. */
    uint32_t chunks = (c->P + CHUNK - 1) / CHUNK;
    double units = 0, bounce_w = 0.25;
    c->units_total = (double)c->P * (1 + (c->want_i ? bounce_w * c->bounces : 0)) + c->nvar;
    c->stage = "trace";
    if (!find_buried(c, &units))
        goto oom;
    run_pass(c, PASS_TRACE, chunks, &units, CHUNK);
    {
        const size_t n2 = (size_t)c->n2;
        bool filled = !c->out_s || (fill_buried(c, c->out_s->diffuse, n2, NULL, false) &&
                                    fill_buried(c, c->out_s->glossy, n2 * n2, c->glossy_slot, false));
        if (!filled || !fill_buried(c, c->tsh, n2, NULL, true))
            goto oom;
    }

    if (c->want_i) {
        const size_t n2 = (size_t)c->n2;
        char stage[64];
        const size_t n2p = (size_t)c->n2p;
        for (uint32_t p = 0; p < c->P; p++) {
            const float *a = c->albedo + 3 * (size_t)c->point_vertex[p];
            for (int ch = 0; ch < 3; ch++)
                for (size_t i = 0; i < n2; i++)
                    c->e_prev[(p * 3 + ch) * n2p + i] = a[ch] * c->tsh[p * n2 + i];
        }
        for (int b = 1; b <= c->bounces; b++) {
            snprintf(stage, sizeof stage, "bounce %d/%d", b, c->bounces);
            c->stage = stage;
            c->final_bounce = b == c->bounces;
            run_pass(c, PASS_BOUNCE, chunks, &units, bounce_w * CHUNK);
            if (!fill_buried(c, c->t_cur, 3 * n2, NULL, true))
                goto oom;
            if (c->final_bounce) {
                if (!fill_buried(c, c->out_i->glossy, 3 * n2 * n2, c->glossy_slot, false))
                    goto oom;
                break; /* e_prev stays bounce B-1 for the error estimate */
            }
            for (uint32_t p = 0; p < c->P; p++) {
                const float *a = c->albedo + 3 * (size_t)c->point_vertex[p];
                for (int ch = 0; ch < 3; ch++)
                    for (size_t i = 0; i < n2; i++)
                        c->e_prev[(p * 3 + ch) * n2p + i] = a[ch] * c->t_cur[(p * 3 + ch) * n2 + i];
            }
        }
        memcpy(c->out_i->diffuse, c->t_cur, sizeof(float) * c->V * 3 * n2);
    }

    c->stage = "error estimate";
    c->per_chunk = 4;
    run_pass(c, PASS_VARIANCE, (c->nvar + c->per_chunk - 1) / c->per_chunk, &units, c->per_chunk);
    {
        double sum[6] = {0};
        uint32_t nd = 0, ng = 0;
        for (uint32_t i = 0; i < c->nvar; i++) {
            for (int k = 0; k < 6; k++)
                sum[k] += c->var_out[6 * i + k];
            nd++;
            ng += c->var_glossy[i];
        }
        double ed = (double)nd * c->n2, eg = (double)ng * c->n2 * c->n2;
        prt_transfer *ts[3] = {c->out_u, c->out_s, c->out_i};
        for (int k = 0; k < 3; k++) {
            if (!ts[k])
                continue;
            double chs = ts[k]->channels;
            ts[k]->diffuse_stderr = ed > 0 ? (float)sqrt(sum[k] / (ed * chs)) : 0.0f;
            ts[k]->glossy_stderr = eg > 0 ? (float)sqrt(sum[3 + k] / (eg * chs)) : 0.0f;
        }
    }

    if (stats) {
        stats->rays = atomic_load(&c->rays);
        stats->seconds = prt_now_seconds() - t0;
        stats->build_seconds = build;
        stats->rays_per_second = stats->seconds > 0 ? stats->rays / stats->seconds : 0;
        stats->bake_points = c->P;
        stats->glossy_vertices = c->G;
        stats->hit_bytes = atomic_load(&c->hit_bytes);
        stats->retraced = atomic_load(&c->retraced);
        stats->threads = c->threads;
        stats->buried_points = c->buried_count;
        stats->buried_moved = c->moved_count;
        stats->loose_vertices = c->loose;
    }
    if (params->buried)
        memcpy(params->buried, c->buried, c->V); /* 0, 1 filled, 2 moved */
    ok = true;
    goto done;
oom:
    prt_fail(err, "bake: out of memory for the transfer of %u vertices at order %d", c->V, c->order);
done:
    ctx_free(c);
    free(c);
    if (!ok)
        for (int i = 0; i < nout; i++)
            prt_transfer_free(&out[i]);
    return ok;
}

bool prt_bake_bare_occlusion(const prt_scene *scene, const prt_bake_params *params, uint32_t stride,
                             uint64_t *rays, double *seconds, double *cpu_seconds, prt_error *err)
{
    prt_bake_params p = *params;
    p.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED);
    p.progress = NULL;
    bake_ctx *c = calloc(1, sizeof *c);
    if (!c)
        return prt_fail(err, "bake: out of memory");
    bool ok = false;
    if (!ctx_init(c, scene, &p, err))
        goto done;
    if (stride < 1)
        stride = 1;
    uint64_t n = 0;
    for (uint32_t v = 0; v < c->V; v += stride)
        n += c->active[v] ? (uint64_t)c->S : 0;
    c->bare_rays = malloc(sizeof(struct RTCRay) * (n ? n : 1));
    if (!c->bare_rays) {
        prt_fail(err, "bake: out of memory for %llu rays", (unsigned long long)n);
        goto done;
    }
    uint64_t k = 0;
    for (uint32_t v = 0; v < c->V; v += stride) {
        if (!c->active[v])
            continue;
        prt_bake_frame f;
        point_frame(c, v, &f);
        float dir[3];
        for (int s = 0; s < c->S; s++) {
            prt_bake_frame_dir(&f, &c->tab, s, dir);
            ray_init(&c->bare_rays[k++], f.origin, dir);
        }
    }
    c->bare_count = n;
    c->per_chunk = 4096;
    double units = 0;
    double t0 = prt_now_seconds();
    run_pass(c, PASS_BARE, (uint32_t)((n + c->per_chunk - 1) / c->per_chunk), &units, 1);
    *seconds = prt_now_seconds() - t0;
    *rays = n;
    *cpu_seconds = 0;
    for (int i = 0; i < c->threads; i++)
        *cpu_seconds += c->ts[i].cpu_seconds;
    ok = true;
done:
    ctx_free(c);
    free(c);
    return ok;
}
