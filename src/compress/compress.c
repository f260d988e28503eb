/* A transfer's compression (compress.h): which arrays, what K and P (the
 * --target-error search), and the expansion back to dense arrays. */
#include "compress/compress.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "compress/cpca_kernels.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "prtfile/half.h"
#include "sh/sh.h"

typedef struct truncation {
    const prt_cpca *c;
    const float *X;
    double *centred2; /* per item: |x - mu|^2 */
} truncation;

static void centred_fn(void *user, int thread, size_t item)
{
    truncation *t = user;
    const prt_cpca *c = t->c;
    const float *mu = c->basis + (size_t)c->cluster[item] * (c->pca + 1) * c->dim;
    t->centred2[item] = prt_cpca_dist2(t->X + item * c->dim, mu, c->dim);
}

/* Relative errors of c truncated to its first p = 0 .. P basis vectors
 * (orthonormal, so dropping direction q adds w_q^2 to an item's residual). */
static bool truncation_errors(const prt_cpca *c, const float *X, int threads, double *rel)
{
    truncation t = {c, X, malloc(sizeof(double) * c->items)};
    if (!t.centred2)
        return false;
    prt_parallel_for(threads, c->items, centred_fn, &t, NULL, NULL);
    double x2 = 0;
    for (uint32_t i = 0; i < c->items; i++)
        x2 += prt_cpca_dot(X + (size_t)i * c->dim, X + (size_t)i * c->dim, c->dim);
    for (uint32_t p = 0; p <= c->pca; p++) {
        double r = 0;
        for (uint32_t i = 0; i < c->items; i++) {
            double e = t.centred2[i];
            for (uint32_t q = 0; q < p; q++) {
                double w = c->weights[(size_t)i * c->pca + q];
                e -= w * w;
            }
            r += e > 0 ? e : 0;
        }
        rel[p] = x2 > 0 ? sqrt(r / x2) : 0;
    }
    free(t.centred2);
    return true;
}

/* A fit from the seeding (start NULL) or from the clusters in start, which
 * then get the fit's clusters (the next fit's start). */
static bool fit_measured(const float *X, uint32_t n, uint32_t dim, uint32_t K, uint32_t P,
                         const prt_compress_params *p, const char *what, uint32_t *start, prt_cpca *out,
                         prt_compress_stats *st, prt_error *err)
{
    char stage[64];
    snprintf(stage, sizeof stage, "%s K=%u P=%u", what, K, P);
    int iters = 0;
    if (!prt_cpca_fit_from(X, n, dim, K, P, p, stage, start, out, &iters, err))
        return false;
    if (start)
        memcpy(start, out->cluster, sizeof(uint32_t) * n);
    prt_cpca_measure(out, X, p->threads);
    if (st) {
        st->fits++;
        st->iterations = iters;
    }
    return true;
}

/* The smallest P at K meeting p->target_error; K doubles (up to n, where
 * P = 0 is exact) when even the cap misses. A probe fit at some P gives the
 * errors of every smaller P on its clusters (truncation); the probe's P
 * doubles (up to the cap) until its truncations reach the target. Fits of
 * their own at the estimated P are then checked, and P raised while they
 * miss or lowered while they still meet it. At a K, every fit after the
 * first starts from the clusters of the one before (prt_cpca_fit_from):
 * they differ by a basis vector or so, and a fit from the seeding costs
 * the iterations that find them again. */
static bool fit_target_from(const float *X, uint32_t n, uint32_t dim, uint32_t K, uint32_t cap,
                            const prt_compress_params *p, const prt_compress_params *probe_params, const char *what,
                            uint32_t *warm, prt_cpca *out, prt_compress_stats *st, prt_error *err)
{
    double target = p->target_error;
    for (;;) {
        uint32_t *start = NULL; /* the first fit at this K: from the seeding */
        uint32_t probe_p = cap < 8 ? cap : 8, P = 0;
        double rel[PRT_CPCA_MAX_PCA + 1];
        bool reaches = false;
        for (;;) {
            prt_cpca probe;
            if (!fit_measured(X, n, dim, K, probe_p, probe_params, what, start, &probe, st, err))
                return false;
            if (!start) {
                memcpy(warm, probe.cluster, sizeof(uint32_t) * n);
                start = warm;
            }
            bool ok = truncation_errors(&probe, X, p->threads, rel);
            prt_cpca_free(&probe);
            if (!ok)
                return prt_fail(err, "compress: out of memory");
            for (P = 0; P < probe_p && rel[P] > target; P++)
                ;
            reaches = rel[P] <= target;
            if (reaches || probe_p == cap)
                break;
            probe_p = 2 * probe_p < cap ? 2 * probe_p : cap;
        }
        if (!reaches)
            P = cap;
        bool found = false;
        for (; P <= cap; P++) { /* up while missing */
            if (!fit_measured(X, n, dim, K, P, p, what, start, out, st, err))
                return false;
            if (out->rel_error <= target) {
                found = true;
                break;
            }
            prt_cpca_free(out);
            if (!reaches)
                break; /* even the cap's own fit misses */
        }
        if (found) {
            while (P > 0) { /* down while still meeting it */
                prt_cpca less;
                if (!fit_measured(X, n, dim, K, P - 1, p, what, start, &less, st, err)) {
                    prt_cpca_free(out);
                    return false;
                }
                if (less.rel_error > target) {
                    prt_cpca_free(&less);
                    break;
                }
                prt_cpca_free(out);
                *out = less;
                P--;
            }
            return true;
        }
        if (K == n)
            return prt_fail(err, "compress: %s: cannot reach relative error %g even with one cluster per item",
                            what, target);
        K = K > n / 2 ? n : 2 * K;
    }
}

/* fit_target_from with the probes' iteration count and the start's memory. */
static bool fit_to_target(const float *X, uint32_t n, uint32_t dim, uint32_t K, uint32_t cap,
                          const prt_compress_params *p, const char *what, prt_cpca *out, prt_compress_stats *st,
                          prt_error *err)
{
    prt_compress_params probe_params = *p;
    int iters = p->iterations > 0 ? p->iterations : PRT_COMPRESS_DEFAULT_ITERATIONS;
    probe_params.iterations = iters > 3 ? iters / 3 : 1; /* an estimate only */
    uint32_t *warm = malloc(sizeof(uint32_t) * n);
    if (!warm)
        return prt_fail(err, "compress: out of memory");
    bool ok = fit_target_from(X, n, dim, K, cap, p, &probe_params, what, warm, out, st, err);
    free(warm);
    return ok;
}

static bool compress_array(const float *X, uint32_t n, uint32_t dim, const prt_compress_params *p,
                           const char *what, prt_cpca **slot, prt_compress_stats *st, prt_error *err)
{
    uint32_t K = p->clusters ? p->clusters : PRT_COMPRESS_DEFAULT_CLUSTERS;
    if (K > n)
        K = n;
    uint32_t cap = p->pca >= 0 ? (uint32_t)p->pca : p->target_error > 0 ? PRT_CPCA_MAX_PCA : PRT_COMPRESS_DEFAULT_PCA;
    if (cap > dim)
        cap = dim;
    if (cap > PRT_CPCA_MAX_PCA)
        return prt_fail(err, "compress: --pca %u: at most %d basis vectors", cap, PRT_CPCA_MAX_PCA);
    prt_cpca *c = calloc(1, sizeof *c);
    if (!c)
        return prt_fail(err, "compress: out of memory");
    bool ok = p->target_error > 0 ? fit_to_target(X, n, dim, K, cap, p, what, c, st, err)
                                  : fit_measured(X, n, dim, K, cap, p, what, NULL, c, st, err);
    if (!ok) {
        free(c);
        return false;
    }
    prt_cpca_destroy(slot);
    *slot = c;
    return true;
}

/* The joint fit's diffuse (columns 0 .. dd) or glossy (dd ..) part as an
 * array of its own: basis columns copied (diffuse ones divided by the
 * weight they were fitted with), ids and weights those of the item's
 * vertex (item i = vertex[i], or i when vertex is NULL). */
static prt_cpca *joint_part(const prt_cpca *j, uint32_t first, uint32_t dim, double scale, uint32_t items,
                            const uint32_t *vertex)
{
    prt_cpca *c = calloc(1, sizeof *c);
    if (!c || !prt_cpca_alloc(c, j->clusters, j->pca, items, dim)) {
        free(c);
        return NULL;
    }
    for (size_t r = 0; r < (size_t)j->clusters * (j->pca + 1); r++)
        for (uint32_t e = 0; e < dim; e++)
            c->basis[r * dim + e] = (float)(j->basis[r * j->dim + first + e] / scale);
    for (uint32_t i = 0; i < items; i++) {
        uint32_t v = vertex ? vertex[i] : i;
        c->cluster[i] = j->cluster[v];
        memcpy(c->weights + (size_t)i * j->pca, j->weights + (size_t)v * j->pca, sizeof(float) * j->pca);
    }
    return c;
}

double prt_compress_joint_weight(const prt_scene *s, const prt_transfer *t)
{
    double diffuse = 0, glossy = 0, f[32] /* orders up to 16 */;
    int n = t->order;
    for (uint32_t v = 0; v < t->vertex_count && v < s->vertex_count; v++) {
        if (!t->glossy_slot || t->glossy_slot[v] < 0 || !s->material_count)
            continue;
        const prt_material *m = &s->materials[s->vertex_material[v] < s->material_count ? s->vertex_material[v] : 0];
        prt_sh_kernel_phong(n, m->phong_s, f);
        double rows = 0; /* mean over the N^2 rows of f_l^2 / (4 pi) */
        for (int l = 0; l < n; l++)
            rows += (2 * l + 1) * f[l] * f[l];
        rows /= 4 * M_PI * n * n;
        for (int c = 0; c < 3; c++) {
            diffuse += (double)m->rho_d[c] * m->rho_d[c];
            glossy += (double)m->k_s[c] * m->k_s[c] * rows;
        }
    }
    if (!(glossy > 0) || !(diffuse > 0))
        return diffuse > 0 ? 1 << 20 : 1.0 / (1 << 20);
    double e = round(0.5 * log2(diffuse / glossy));
    return ldexp(1.0, e < -20 ? -20 : e > 20 ? 20 : (int)e);
}

void prt_compress_joint_params(const prt_scene *s, const prt_transfer *t, prt_compress_params *p)
{
    if (!t->glossy_count) {
        p->joint = false;
        p->diffuse = true;
        return;
    }
    p->joint = true;
    p->diffuse = false;
    p->joint_weight = prt_compress_joint_weight(s, t);
    if (p->pca < 0 && !(p->target_error > 0))
        p->pca = PRT_COMPRESS_DEFAULT_JOINT_PCA;
}

typedef struct joint_measure {
    const prt_cpca *j;
    const float *X;
    uint32_t dd;
    double *r2; /* per item: diffuse residual, diffuse norm, glossy residual, glossy norm (squared) */
    float *scratch;
} joint_measure;

static void joint_measure_fn(void *user, int thread, size_t item)
{
    joint_measure *m = user;
    uint32_t dim = m->j->dim, dd = m->dd;
    float *rec = m->scratch + (size_t)thread * dim;
    const float *x = m->X + item * dim;
    prt_cpca_reconstruct(m->j, (uint32_t)item, rec);
    double *r = m->r2 + 4 * item;
    r[0] = prt_cpca_dist2(x, rec, dd);
    r[1] = prt_cpca_dot(x, x, dd);
    r[2] = prt_cpca_dist2(x + dd, rec + dd, dim - dd);
    r[3] = prt_cpca_dot(x + dd, x + dd, dim - dd);
}

/* The diffuse part's figures are those of the scaled items: a power-of-two
 * scale cancels exactly in every ratio. */
static bool joint_errors(const prt_cpca *j, const float *X, uint32_t dd, const int32_t *slot, int threads,
                         prt_cpca *dc, prt_cpca *gc)
{
    if (threads <= 0)
        threads = prt_parallel_default_threads();
    joint_measure m = {j, X, dd, malloc(sizeof(double) * 4 * j->items + 1),
                       malloc(sizeof(float) * (size_t)j->dim * PRT_PARALLEL_MAX_THREADS)};
    bool ok = m.r2 && m.scratch;
    if (ok) {
        prt_parallel_for(threads, j->items, joint_measure_fn, &m, NULL, NULL);
        /* per item: diffuse residual, norm, then glossy's (joint_measure_fn) */
        prt_cpca_error_summary(m.r2, m.r2 + 1, 4, j->items, NULL, dc);
        prt_cpca_error_summary(m.r2 + 2, m.r2 + 3, 4, j->items, slot, gc);
    }
    free(m.r2);
    free(m.scratch);
    return ok;
}

static bool compress_joint(prt_transfer *t, const prt_compress_params *p, prt_compress_stats *st, prt_error *err)
{
    uint32_t n2 = (uint32_t)(t->order * t->order), ch = (uint32_t)t->channels;
    uint32_t dd = ch * n2, dg = ch * n2 * n2, dim = dd + dg, nv = t->vertex_count;
    double w = p->joint_weight > 0 ? p->joint_weight : 1;
    float *X = malloc(sizeof(float) * (size_t)nv * dim + 1);
    uint32_t *vertex = malloc(sizeof(uint32_t) * (t->glossy_count + 1));
    if (!X || !vertex) {
        free(X);
        free(vertex);
        return prt_fail(err, "compress: out of memory stacking the joint items");
    }
    for (uint32_t v = 0; v < nv; v++) {
        float *x = X + (size_t)v * dim;
        for (uint32_t e = 0; e < dd; e++)
            x[e] = (float)(w * t->diffuse[(size_t)v * dd + e]);
        int32_t g = t->glossy_slot ? t->glossy_slot[v] : -1;
        if (g >= 0) {
            memcpy(x + dd, t->glossy + (size_t)g * dg, sizeof(float) * dg);
            vertex[g] = v;
        } else
            memset(x + dd, 0, sizeof(float) * dg);
    }
    if (p->release_dense) { /* X holds it now */
        free(t->glossy);
        t->glossy = NULL;
    }
    prt_cpca *j = NULL;
    bool ok = compress_array(X, nv, dim, p, "joint", &j, st, err);
    if (!ok) {
        free(X);
        free(vertex);
        return false;
    }
    /* The file stores the shared weights as float16 (their rounding,
     * 2^-11 of a weight, is far below the fit's error); measured after. */
    for (size_t e = 0; e < (size_t)nv * j->pca; e++) {
        float v = j->weights[e] > 65504.0f ? 65504.0f : j->weights[e] < -65504.0f ? -65504.0f : j->weights[e];
        j->weights[e] = prt_half_to_float(prt_float_to_half(v));
    }
    prt_cpca *dc = joint_part(j, 0, dd, w, nv, NULL);
    prt_cpca *gc = joint_part(j, dd, dg, 1, t->glossy_count, vertex);
    free(vertex);
    ok = dc && gc && joint_errors(j, X, dd, t->glossy_slot, p->threads, dc, gc);
    prt_cpca_destroy(&j);
    free(X);
    if (!ok) {
        prt_cpca_destroy(&dc);
        prt_cpca_destroy(&gc);
        return prt_fail(err, "compress: out of memory");
    }
    prt_cpca_destroy(&t->diffuse_cpca);
    prt_cpca_destroy(&t->glossy_cpca);
    t->diffuse_cpca = dc;
    t->glossy_cpca = gc;
    t->cpca_joint = true;
    t->cpca_joint_weight = (float)w;
    return true;
}

bool prt_compress_transfer(prt_transfer *t, const prt_compress_params *p, prt_compress_stats *st, prt_error *err)
{
    double t0 = prt_now_seconds();
    if (st) {
        memset(st, 0, sizeof *st);
        st->threads = p->threads > 0 ? p->threads : prt_parallel_default_threads();
    }
    uint32_t n2 = (uint32_t)(t->order * t->order), ch = (uint32_t)t->channels;
    if (t->glossy_count && !t->glossy)
        return prt_fail(err, "compress: the glossy transfer is already compressed (expand it first)");
    if (p->joint && t->glossy_count) {
        if (!compress_joint(t, p, st, err))
            return false;
        if (st)
            st->seconds = prt_now_seconds() - t0;
        return true;
    }
    if (t->cpca_joint) /* the diffuse part of an earlier joint fit */
        prt_cpca_destroy(&t->diffuse_cpca);
    t->cpca_joint = false;
    if (t->glossy_count &&
        !compress_array(t->glossy, t->glossy_count, ch * n2 * n2, p, "glossy", &t->glossy_cpca, st, err))
        return false;
    prt_compress_params dp = *p;
    if (p->diffuse_target_error > 0) {
        dp.target_error = p->diffuse_target_error;
        dp.pca = -1;
    }
    if ((p->diffuse || p->joint) && !compress_array(t->diffuse, t->vertex_count, ch * n2, &dp, "diffuse", &t->diffuse_cpca, st, err))
        return false;
    if (st)
        st->seconds = prt_now_seconds() - t0;
    return true;
}

bool prt_compress_expand(prt_transfer *t, prt_error *err)
{
    if (t->glossy_cpca) {
        float *g = malloc(sizeof(float) * (size_t)t->glossy_cpca->items * t->glossy_cpca->dim + 1);
        if (!g)
            return prt_fail(err, "compress: out of memory expanding the glossy transfer");
        prt_cpca_reconstruct_all(t->glossy_cpca, g);
        free(t->glossy);
        t->glossy = g;
        prt_cpca_destroy(&t->glossy_cpca);
    }
    if (t->diffuse_cpca) {
        if (!t->diffuse) {
            float *d = malloc(sizeof(float) * (size_t)t->diffuse_cpca->items * t->diffuse_cpca->dim + 1);
            if (!d)
                return prt_fail(err, "compress: out of memory expanding the diffuse transfer");
            prt_cpca_reconstruct_all(t->diffuse_cpca, d);
            t->diffuse = d;
        }
        prt_cpca_destroy(&t->diffuse_cpca);
    }
    t->cpca_joint = false;
    return true;
}
