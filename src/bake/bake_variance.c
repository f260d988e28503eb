/* The error estimate (bake.h "Monte Carlo error"): the last pass traces
 * again the rays of an evenly spaced subset of at most VAR_DIFFUSE_POINTS
 * vertices (and VAR_GLOSSY_POINTS glossy ones) and takes the iid sample
 * variance of each transfer entry's mean, RMS over entries, as every
 * output's diffuse_stderr and glossy_stderr. */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_internal.h"

#define VAR_DIFFUSE_POINTS 512   /* vertices in the diffuse error estimate */
#define VAR_GLOSSY_POINTS 128    /* glossy vertices in the glossy error estimate */

bool prt_bake_variance_init(prt_bake_ctx *c)
{
    /* Variance subset: every dstride-th vertex, every gstride-th glossy vertex. */
    uint32_t dstride = c->V / VAR_DIFFUSE_POINTS + 1, gstride = c->G / VAR_GLOSSY_POINTS + 1;
    c->var.point = malloc(sizeof(uint32_t) * (c->V ? c->V : 1));
    c->var.glossy = malloc(c->V ? c->V : 1);
    if (!c->var.point || !c->var.glossy)
        return false;
    for (uint32_t v = 0; v < c->V; v++) {
        bool dg = c->glossy_slot[v] >= 0 && (uint32_t)c->glossy_slot[v] % gstride == 0;
        if (v % dstride == 0 || dg) {
            c->var.point[c->var.count] = v;
            c->var.glossy[c->var.count++] = dg;
        }
    }
    c->var.out = calloc(6 * (size_t)c->var.count + 1, sizeof(double));
    return c->var.out != NULL;
}

typedef double v4d __attribute__((vector_size(32)));
typedef float v4f __attribute__((vector_size(16)));

/* One row of the glossy sums: for k < n, x = vis (yj y[k]) (+ yj eq[k] with
 * eq), sum[k] += x, sq[k] += x x (with vis = 1 the product itself, as
 * 1 * x = x; without eq no + 0, which could only turn a -0 into +0, and the
 * sums start at +0, so no sum changes). Four entries at a time: each keeps
 * the scalar operations. */
PRT_SIMD_CLONES static void add_products(double *sum, double *sq, double yj, double vis, const float *y,
                                         const float *eq, int n)
{
    const v4d yv = {yj, yj, yj, yj}, vv = {vis, vis, vis, vis};
    int k = 0;
    for (; k + 4 <= n; k += 4) {
        v4f yf, ef;
        v4d s, q;
        memcpy(&yf, y + k, sizeof yf);
        v4d x = vv * (yv * __builtin_convertvector(yf, v4d));
        if (eq) {
            memcpy(&ef, eq + k, sizeof ef);
            x = x + yv * __builtin_convertvector(ef, v4d);
        }
        memcpy(&s, sum + k, sizeof s);
        memcpy(&q, sq + k, sizeof q);
        s += x;
        q += x * x;
        memcpy(sum + k, &s, sizeof s);
        memcpy(sq + k, &q, sizeof q);
    }
    for (; k < n; k++) {
        double x = vis * (yj * y[k]);
        if (eq)
            x = x + yj * eq[k];
        sum[k] += x;
        sq[k] += x * x;
    }
}

/* The diffuse sums of one ray: for each entry i < n2 the samples x[k] of
 * policies k0 .. k1 - 1 (u, s, i r, g, b: w y, vis w y, vis w y + w eq[ch],
 * + 0.0 without a reflecting hit) into sum[k n2 + i], x x into sq. Four
 * entries at a time, each with the scalar operations. */
PRT_SIMD_CLONES static void add_diffuse(double *sum, double *sq, int n2, int k0, int k1, double w, double vis,
                                        const float *y, const float *eq, int eq_stride)
{
    const v4d wv = {w, w, w, w}, vv = {vis, vis, vis, vis}, zero = {0.0, 0.0, 0.0, 0.0};
    int i = 0;
    for (; i + 4 <= n2; i += 4) {
        v4f yf;
        memcpy(&yf, y + i, sizeof yf);
        v4d x[5];
        x[0] = wv * __builtin_convertvector(yf, v4d);
        x[1] = vv * x[0];
        for (int ch = 0; ch < 3; ch++) {
            v4d e = zero;
            if (eq) {
                v4f ef;
                memcpy(&ef, eq + (size_t)ch * eq_stride + i, sizeof ef);
                e = wv * __builtin_convertvector(ef, v4d);
            }
            x[2 + ch] = x[1] + e;
        }
        for (int k = k0; k < k1; k++) {
            v4d sv, qv;
            memcpy(&sv, sum + k * n2 + i, sizeof sv);
            memcpy(&qv, sq + k * n2 + i, sizeof qv);
            sv += x[k];
            qv += x[k] * x[k];
            memcpy(sum + k * n2 + i, &sv, sizeof sv);
            memcpy(sq + k * n2 + i, &qv, sizeof qv);
        }
    }
    for (; i < n2; i++) {
        double x[5];
        x[0] = w * y[i];
        x[1] = vis * x[0];
        for (int ch = 0; ch < 3; ch++)
            x[2 + ch] = x[1] + (eq ? w * eq[ch * eq_stride + i] : 0.0);
        for (int k = k0; k < k1; k++) {
            sum[k * n2 + i] += x[k];
            sq[k * n2 + i] += x[k] * x[k];
        }
    }
}

/* add_products of the three channels of interreflected transfer, rows
 * sum + ch * stride, sq + ch * stride: vis (yj y[k]) is the same for all
 * three, formed once (each entry keeps add_products' operations); without
 * eq (no reflecting hit) the channels add the same x and x x. */
PRT_SIMD_CLONES static void add_products3(double *sum, double *sq, size_t stride, double yj, double vis,
                                          const float *y, const float *eq, int eq_stride, int n)
{
    const v4d yv = {yj, yj, yj, yj}, vv = {vis, vis, vis, vis};
    double *s0 = sum, *s1 = sum + stride, *s2 = sum + 2 * stride, *q0 = sq, *q1 = sq + stride, *q2 = sq + 2 * stride;
#define ADD4(sp, qp, xv, xxv)                \
    do {                                     \
        v4d s_, q_;                          \
        memcpy(&s_, (sp) + k, sizeof s_);    \
        memcpy(&q_, (qp) + k, sizeof q_);    \
        s_ += (xv);                          \
        q_ += (xxv);                         \
        memcpy((sp) + k, &s_, sizeof s_);    \
        memcpy((qp) + k, &q_, sizeof q_);    \
    } while (0)
    int k = 0;
    if (eq) {
        const float *e0 = eq, *e1 = eq + eq_stride, *e2 = eq + 2 * (size_t)eq_stride;
        for (; k + 4 <= n; k += 4) {
            v4f yf, f0, f1, f2;
            memcpy(&yf, y + k, sizeof yf);
            memcpy(&f0, e0 + k, sizeof f0);
            memcpy(&f1, e1 + k, sizeof f1);
            memcpy(&f2, e2 + k, sizeof f2);
            const v4d x = vv * (yv * __builtin_convertvector(yf, v4d));
            const v4d x0 = x + yv * __builtin_convertvector(f0, v4d), x1 = x + yv * __builtin_convertvector(f1, v4d);
            const v4d x2 = x + yv * __builtin_convertvector(f2, v4d);
            ADD4(s0, q0, x0, x0 * x0);
            ADD4(s1, q1, x1, x1 * x1);
            ADD4(s2, q2, x2, x2 * x2);
        }
    } else
        for (; k + 4 <= n; k += 4) {
            v4f yf;
            memcpy(&yf, y + k, sizeof yf);
            const v4d x = vv * (yv * __builtin_convertvector(yf, v4d)), xx = x * x;
            ADD4(s0, q0, x, xx);
            ADD4(s1, q1, x, xx);
            ADD4(s2, q2, x, xx);
        }
#undef ADD4
    for (; k < n; k++) {
        const double x = vis * (yj * y[k]);
        for (int ch = 0; ch < 3; ch++) {
            const double xc = eq ? x + yj * eq[(size_t)ch * eq_stride + k] : x;
            sum[ch * stride + k] += xc;
            sq[ch * stride + k] += xc * xc;
        }
    }
}

/* Sample variance of the mean of every transfer entry at one vertex,
 * recomputing each sample's contribution X_s: sums of var over entries into
 * out[0..5] (diffuse u, s, i; glossy u, s, i). The iid formula: for the
 * stratified (Hammersley) samples the true error is lower, so this is an
 * upper estimate. */
static void variance_point(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t vi, double *out)
{
    uint32_t p = c->var.point[vi];
    const int n2 = c->n2, n2p = c->n2p, S = c->S;
    for (int k = 0; k < 6; k++)
        out[k] = 0;
    if (!c->active[p] || S < 2)
        return;
    prt_bake_frame f;
    prt_bake_point_frame(c, p, &f);
    const bool glossy = c->var.glossy[vi];
    /* vd layout: [sum|sq][policy 0..4 (u, s, i r, g, b)][n2] */
    double *sd = ts->vd, *qd = ts->vd + 5 * n2;
    memset(ts->vd, 0, sizeof(double) * 10 * n2);
    size_t n4 = (size_t)n2 * n2;
    double *sg = ts->vg, *qg = glossy ? ts->vg + 5 * n4 : NULL;
    if (glossy)
        memset(ts->vg, 0, sizeof(double) * 10 * n4);
    /* Entries of the wanted policies only: k0 .. k1 - 1 of (u, s, i r, g, b). */
    int k0 = c->want_u ? 0 : c->want_s ? 1 : 2, k1 = c->want_i ? 5 : c->want_s ? 2 : 1;
    if (c->pass.glossy) /* glossy-interreflected's own pass: its entries only */
        k0 = 2, k1 = 5;
    /* The rays in batches traced as pass 0 traces them (packets); the sums
     * one ray after another. */
    float bx[PRT_BAKE_BATCH], by[PRT_BAKE_BATCH], bz[PRT_BAKE_BATCH], bw[PRT_BAKE_BATCH];
    uint8_t bh[PRT_BAKE_BATCH];
    prt_bake_hit brec[PRT_BAKE_BATCH];
    for (int s = 0; s < S; s++) {
        const int r = s % PRT_BAKE_BATCH;
        if (r == 0) {
            const int nb = S - s < PRT_BAKE_BATCH ? S - s : PRT_BAKE_BATCH;
            prt_bake_frame_dirs(&f, &c->tab, s, nb, bx, by, bz, bw);
            memset(bh, 0, sizeof bh);
            if (c->want_i || c->want_g)
                prt_bake_hit_batch(c, f.origin, nb, bx, by, bz, bh, brec);
            else if (c->want_s) {
                prt_bake_occluded_batch(c, f.origin, nb, bx, by, bz, bh);
                for (int k = 0; k < nb; k++)
                    bh[k] = bh[k] ? 2 : 0; /* blocked, nothing reflected */
            }
            if (c->trace)
                atomic_fetch_add_explicit(&c->rays, (uint64_t)nb, memory_order_relaxed);
        }
        const float dir[3] = {bx[r], by[r], bz[r]};
        const double w = bw[r]; /* 2 z in float is 2.0 z in double: both exact */
        prt_bake_sh_eval(&c->sh, dir, ts->y);
        const int h = bh[r];
        const prt_bake_hit *rec = &brec[r];
        double vis = h == 0 ? 1.0 : 0.0;
        if (h == 1)
            prt_bake_interpolate_exit(c, rec, ts->eq);
        if (h == 1 && c->pass.glossy)
            prt_bake_glossy_exit(c, rec, dir, ts->eq);
        add_diffuse(sd, qd, n2, k0, k1, w, vis, ts->y, h == 1 ? ts->eq : NULL, n2p);
        if (!glossy)
            continue;
        /* Only the wanted entries; with a blocked ray every shadowed
         * product is 0 and adding it would change no sum (they start at
         * +0, so never -0): skipped. */
        const double tp = 2 * M_PI;
        const bool sum_u = k0 == 0, sum_s = k0 <= 1 && k1 > 1 && (h == 0 || k1 == 5), sum_i = k1 == 5;
        for (int j = 0; j < n2; j++) {
            const double yj = tp * ts->y[j];
            const size_t e = (size_t)j * n2;
            if (sum_u)
                add_products(sg + e, qg + e, yj, 1.0, ts->y, NULL, n2);
            if (sum_s)
                add_products(sg + n4 + e, qg + n4 + e, yj, vis, ts->y, NULL, n2);
            if (sum_i)
                add_products3(sg + 2 * n4 + e, qg + 2 * n4 + e, n4, yj, vis, ts->y, h == 1 ? ts->eq : NULL, n2p,
                              n2);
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

void prt_bake_variance_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk)
{
    uint32_t first = chunk * c->pass.per_chunk;
    uint32_t end = first + c->pass.per_chunk < c->var.count ? first + c->pass.per_chunk : c->var.count;
    for (uint32_t i = first; i < end; i++)
        variance_point(c, ts, i, c->var.out + 6 * (size_t)i);
}

void prt_bake_variance_finish(prt_bake_ctx *c)
{
    double sum[6] = {0};
    uint32_t nd = 0, ng = 0;
    for (uint32_t i = 0; i < c->var.count; i++) {
        for (int k = 0; k < 6; k++)
            sum[k] += c->var.out[6 * i + k];
        nd++;
        ng += c->var.glossy[i];
    }
    double ed = (double)nd * c->n2, eg = (double)ng * c->n2 * c->n2;
    prt_transfer *ts[3] = {c->pass.glossy ? NULL : c->out_u, c->pass.glossy ? NULL : c->out_s, c->pass.out};
    for (int k = 0; k < 3; k++) {
        if (!ts[k])
            continue;
        double chs = ts[k]->channels;
        ts[k]->diffuse_stderr = ed > 0 ? (float)sqrt(sum[k] / (ed * chs)) : 0.0f;
        ts[k]->glossy_stderr = eg > 0 ? (float)sqrt(sum[3 + k] / (eg * chs)) : 0.0f;
    }
}
