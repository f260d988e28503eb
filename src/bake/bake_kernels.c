/* The bake's vector kernels (bake_internal.h, "Vector kernels"): SH values
 * of a batch of directions, eight at a time, and the glossy sums over a
 * batch of rays as register-blocked rank-n updates.
 *
 * Same bits as one ray at a time: every output element sees exactly the
 * scalar code's operations in the scalar code's order (the SH recurrence per
 * lane; each matrix entry adds the rays' products one after another in ray
 * order, a tile of entries held in registers over the batch instead of being
 * loaded and stored per ray). -ffp-contract=off keeps every clone's rounding
 * the baseline's, so the results depend neither on the CPU nor on the batch
 * size (tests/bake/test_bake_kernels.c checks both bit for bit). */
#include <string.h>

#include "bake/bake_internal.h"

#define ALWAYS_INLINE static inline __attribute__((always_inline))

/* A macro, not a function: a v8f return value would change the default
 * clone's ABI (-Wpsabi). */
#define splat(a) ((v8f){(a), (a), (a), (a), (a), (a), (a), (a)})

#define SHUF(a, b, ...) __builtin_shufflevector((a), (b), __VA_ARGS__)

/* o + l * stride (8 floats) = lane l of r[0 .. 7]: an 8 x 8 transpose in
 * three rounds of shuffles (pairs, quads, halves) instead of 64 scalar
 * stores, which were 60% of this kernel (perf). Moves bits only. */
ALWAYS_INLINE void transpose8_store(const v8f *r, float *o, int stride)
{
    v8f t[8], u[8];
    for (int k = 0; k < 4; k++) {
        t[2 * k] = SHUF(r[2 * k], r[2 * k + 1], 0, 8, 1, 9, 4, 12, 5, 13);
        t[2 * k + 1] = SHUF(r[2 * k], r[2 * k + 1], 2, 10, 3, 11, 6, 14, 7, 15);
    }
    for (int h = 0; h < 8; h += 4) {
        u[h] = SHUF(t[h], t[h + 2], 0, 1, 8, 9, 4, 5, 12, 13);
        u[h + 1] = SHUF(t[h], t[h + 2], 2, 3, 10, 11, 6, 7, 14, 15);
        u[h + 2] = SHUF(t[h + 1], t[h + 3], 0, 1, 8, 9, 4, 5, 12, 13);
        u[h + 3] = SHUF(t[h + 1], t[h + 3], 2, 3, 10, 11, 6, 7, 14, 15);
    }
    for (int l = 0; l < 4; l++) {
        const v8f lo = SHUF(u[l], u[l + 4], 0, 1, 2, 3, 8, 9, 10, 11);
        const v8f hi = SHUF(u[l], u[l + 4], 4, 5, 6, 7, 12, 13, 14, 15);
        memcpy(o + (size_t)l * stride, &lo, sizeof lo);
        memcpy(o + (size_t)(l + 4) * stride, &hi, sizeof hi);
    }
}

/* prt_bake_sh_eval (bake_samples.c) on eight lanes, values to v[i] (lane =
 * ray), then rows of out. */
PRT_SIMD_CLONES void prt_bake_sh_eval_batch(const prt_bake_sh *t, int n, const float *dx, const float *dy,
                                            const float *dz, float *out, int stride)
{
    const int order = t->order, n2 = order * order;
    v8f v[PRT_BAKE_MAX_ORDER * PRT_BAKE_MAX_ORDER];
    for (int r0 = 0; r0 < n; r0 += 8) {
        const int lanes = n - r0 < 8 ? n - r0 : 8;
        v8f x = splat(0.0f), y = splat(0.0f), z = splat(1.0f);
        if (lanes == 8) {
            memcpy(&x, dx + r0, sizeof x);
            memcpy(&y, dy + r0, sizeof y);
            memcpy(&z, dz + r0, sizeof z);
        } else
            for (int l = 0; l < lanes; l++) {
                x[l] = dx[r0 + l];
                y[l] = dy[r0 + l];
                z[l] = dz[r0 + l];
            }
        v8f c = splat(1.0f), s = splat(0.0f);
        for (int m = 0; m < order; m++) {
            if (m > 0) {
                v8f c2 = c * x - s * y;
                s = c * y + s * x;
                c = c2;
            }
            v8f p2 = splat(t->nmm[m]), p1;
            int base = m * (m + 1);
            v[base + m] = p2 * c;
            if (m > 0)
                v[base - m] = p2 * s;
            if (m + 1 >= order)
                continue;
            p1 = splat(t->c1[m]) * z * p2;
            base = (m + 1) * (m + 2);
            v[base + m] = p1 * c;
            if (m > 0)
                v[base - m] = p1 * s;
            for (int l = m + 2; l < order; l++) {
                v8f nv = splat(t->a[m][l]) * z * p1 - splat(t->b[m][l]) * p2;
                p2 = p1;
                p1 = nv;
                base = l * (l + 1);
                v[base + m] = nv * c;
                if (m > 0)
                    v[base - m] = nv * s;
            }
        }
        const float *vf = (const float *)v;
        float *o = out + (size_t)r0 * stride;
        if (lanes == 8) { /* 8 x 8 blocks transposed in registers, the padding zero */
            for (int i = n2; i < ((n2 + 7) & ~7); i++)
                v[i] = splat(0.0f);
            for (int i0 = 0; i0 < n2; i0 += 8)
                transpose8_store(v + i0, o + i0, stride);
        } else
            for (int l = 0; l < lanes; l++)
                for (int i = 0; i < n2; i++)
                    o[(size_t)l * stride + i] = vf[i * 8 + l];
    }
}

/* acc (n2p floats) += w_r y_r for the n rows y_r = y + r * n2p, in row order:
 * four blocks of 8 held in registers over the rows (not loaded and stored
 * per row). */
PRT_SIMD_CLONES void prt_bake_accumulate(float *acc, int n2p, const float *y, const float *w, int n)
{
    v8f *a = (v8f *)acc;
    const int nb = n2p >> 3;
    int b = 0;
    for (; b + 4 <= nb; b += 4) {
        v8f a0 = a[b], a1 = a[b + 1], a2 = a[b + 2], a3 = a[b + 3];
        for (int r = 0; r < n; r++) {
            const v8f *yr = (const v8f *)(y + (size_t)r * n2p) + b;
            const v8f wv = splat(w[r]);
            a0 += wv * yr[0];
            a1 += wv * yr[1];
            a2 += wv * yr[2];
            a3 += wv * yr[3];
        }
        a[b] = a0, a[b + 1] = a1, a[b + 2] = a2, a[b + 3] = a3;
    }
    for (; b < nb; b++) {
        v8f a0 = a[b];
        for (int r = 0; r < n; r++)
            a0 += splat(w[r]) * ((const v8f *)(y + (size_t)r * n2p))[b];
        a[b] = a0;
    }
}

/* The tiles: m rows j .. j + 3 (or row j), 8-column blocks kb, kb + 1 (or
 * kb) += sum over r < n of a_r[row] e_r[block], rays in order, the tile in
 * registers over the rays. a_r = a + r * as, e_r = e + r * es (32-byte
 * aligned). Written out by hand: GCC keeps an array of accumulators in
 * memory. */
#define ROW(i) ((v8f *)(m + (size_t)(j + (i)) * n2p) + kb)
#define RAY_E const v8f *ev = (const v8f *)(e + (size_t)r * es) + kb
#define RAY_A(i) const float a##i##f = a[(size_t)r * as + j + (i)]; const v8f a##i = splat(a##i##f)

ALWAYS_INLINE void tile4x3(float *m, int n2p, int j, int kb, const float *a, int as, const float *e, int es, int n)
{
    v8f c00 = ROW(0)[0], c01 = ROW(0)[1], c02 = ROW(0)[2], c10 = ROW(1)[0], c11 = ROW(1)[1], c12 = ROW(1)[2];
    v8f c20 = ROW(2)[0], c21 = ROW(2)[1], c22 = ROW(2)[2], c30 = ROW(3)[0], c31 = ROW(3)[1], c32 = ROW(3)[2];
    for (int r = 0; r < n; r++) {
        RAY_E;
        const v8f e0 = ev[0], e1 = ev[1], e2 = ev[2];
        RAY_A(0);
        c00 += a0 * e0;
        c01 += a0 * e1;
        c02 += a0 * e2;
        RAY_A(1);
        c10 += a1 * e0;
        c11 += a1 * e1;
        c12 += a1 * e2;
        RAY_A(2);
        c20 += a2 * e0;
        c21 += a2 * e1;
        c22 += a2 * e2;
        RAY_A(3);
        c30 += a3 * e0;
        c31 += a3 * e1;
        c32 += a3 * e2;
    }
    ROW(0)[0] = c00, ROW(0)[1] = c01, ROW(0)[2] = c02, ROW(1)[0] = c10, ROW(1)[1] = c11, ROW(1)[2] = c12;
    ROW(2)[0] = c20, ROW(2)[1] = c21, ROW(2)[2] = c22, ROW(3)[0] = c30, ROW(3)[1] = c31, ROW(3)[2] = c32;
}

ALWAYS_INLINE void tile4x2(float *m, int n2p, int j, int kb, const float *a, int as, const float *e, int es, int n)
{
    v8f c00 = ROW(0)[0], c01 = ROW(0)[1], c10 = ROW(1)[0], c11 = ROW(1)[1];
    v8f c20 = ROW(2)[0], c21 = ROW(2)[1], c30 = ROW(3)[0], c31 = ROW(3)[1];
    for (int r = 0; r < n; r++) {
        RAY_E;
        const v8f e0 = ev[0], e1 = ev[1];
        RAY_A(0);
        c00 += a0 * e0;
        c01 += a0 * e1;
        RAY_A(1);
        c10 += a1 * e0;
        c11 += a1 * e1;
        RAY_A(2);
        c20 += a2 * e0;
        c21 += a2 * e1;
        RAY_A(3);
        c30 += a3 * e0;
        c31 += a3 * e1;
    }
    ROW(0)[0] = c00, ROW(0)[1] = c01, ROW(1)[0] = c10, ROW(1)[1] = c11;
    ROW(2)[0] = c20, ROW(2)[1] = c21, ROW(3)[0] = c30, ROW(3)[1] = c31;
}

ALWAYS_INLINE void tile4x1(float *m, int n2p, int j, int kb, const float *a, int as, const float *e, int es, int n)
{
    v8f c00 = ROW(0)[0], c10 = ROW(1)[0], c20 = ROW(2)[0], c30 = ROW(3)[0];
    for (int r = 0; r < n; r++) {
        RAY_E;
        const v8f e0 = ev[0];
        RAY_A(0);
        c00 += a0 * e0;
        RAY_A(1);
        c10 += a1 * e0;
        RAY_A(2);
        c20 += a2 * e0;
        RAY_A(3);
        c30 += a3 * e0;
    }
    ROW(0)[0] = c00, ROW(1)[0] = c10, ROW(2)[0] = c20, ROW(3)[0] = c30;
}

ALWAYS_INLINE void tile1x2(float *m, int n2p, int j, int kb, const float *a, int as, const float *e, int es, int n)
{
    v8f c00 = ROW(0)[0], c01 = ROW(0)[1];
    for (int r = 0; r < n; r++) {
        RAY_E;
        RAY_A(0);
        c00 += a0 * ev[0];
        c01 += a0 * ev[1];
    }
    ROW(0)[0] = c00, ROW(0)[1] = c01;
}

ALWAYS_INLINE void tile1x1(float *m, int n2p, int j, int kb, const float *a, int as, const float *e, int es, int n)
{
    v8f c00 = ROW(0)[0];
    for (int r = 0; r < n; r++) {
        RAY_E;
        RAY_A(0);
        c00 += a0 * ev[0];
    }
    ROW(0)[0] = c00;
}

#undef ROW
#undef RAY_E
#undef RAY_A

/* Rows j .. j + 3 (four) or row j (one) over the blocks kb0 .. nb - 1. */
ALWAYS_INLINE void tile_rows(float *m, int n2p, int j, int kb0, int nb, int four, const float *a, int as,
                             const float *e, int es, int n)
{
    int kb = kb0;
    if (four) /* 12 accumulators: 7 loads per 12 products (4 x 2: 6 per 8) */
        for (; kb + 3 <= nb; kb += 3)
            tile4x3(m, n2p, j, kb, a, as, e, es, n);
    for (; kb + 2 <= nb; kb += 2) {
        if (four)
            tile4x2(m, n2p, j, kb, a, as, e, es, n);
        else
            tile1x2(m, n2p, j, kb, a, as, e, es, n);
    }
    if (kb < nb) {
        if (four)
            tile4x1(m, n2p, j, kb, a, as, e, es, n);
        else
            tile1x1(m, n2p, j, kb, a, as, e, es, n);
    }
}

/* Column k of rows 0 .. 8 * groups - 1 (groups <= 4 blocks of 8 rows, from
 * row 8 * g0) += sum over r of a_r[rows] e_r[k], rays in order: the last,
 * partial block of columns of an order whose n2 is no multiple of 8 (25 at
 * order 5: a row tile there would spend 8 lanes on 1 column). The same
 * products in the same order as the row tiles (a x e = e x a). */
ALWAYS_INLINE void tile_column(float *m, int n2p, int g0, int groups, int k, const float *a, int as,
                               const float *e, int es, int n)
{
#define COL(g, l) m[(size_t)(8 * (g0 + (g)) + (l)) * n2p + k]
#define LOAD_COL(g) ((v8f){COL(g, 0), COL(g, 1), COL(g, 2), COL(g, 3), COL(g, 4), COL(g, 5), COL(g, 6), COL(g, 7)})
    /* Named accumulators, not an array: GCC keeps an array in memory. */
    const v8f zero = splat(0.0f);
    v8f c0 = LOAD_COL(0), c1 = groups > 1 ? LOAD_COL(1) : zero;
    v8f c2 = groups > 2 ? LOAD_COL(2) : zero, c3 = groups > 3 ? LOAD_COL(3) : zero;
    for (int r = 0; r < n; r++) {
        const v8f ek = splat(e[(size_t)r * es + k]);
        const v8f *ar = (const v8f *)(a + (size_t)r * as) + g0;
        c0 += ar[0] * ek;
        if (groups > 1)
            c1 += ar[1] * ek;
        if (groups > 2)
            c2 += ar[2] * ek;
        if (groups > 3)
            c3 += ar[3] * ek;
    }
    for (int l = 0; l < 8; l++) {
        COL(0, l) = c0[l];
        if (groups > 1)
            COL(1, l) = c1[l];
        if (groups > 2)
            COL(2, l) = c2[l];
        if (groups > 3)
            COL(3, l) = c3[l];
    }
#undef LOAD_COL
#undef COL
}

/* Columns nfull * 8 .. n2 - 1 of the rows 0 .. nfull * 8 - 1, by columns. */
ALWAYS_INLINE void tail_columns(float *m, int n2, int n2p, const float *a, int as, const float *e, int es, int n)
{
    const int nfull = n2 >> 3;
    for (int k = nfull * 8; k < n2; k++)
        for (int g0 = 0; g0 < nfull; g0 += 4) {
            switch (nfull - g0) { /* a constant count: the accumulators stay in registers */
            case 1: tile_column(m, n2p, g0, 1, k, a, as, e, es, n); break;
            case 2: tile_column(m, n2p, g0, 2, k, a, as, e, es, n); break;
            case 3: tile_column(m, n2p, g0, 3, k, a, as, e, es, n); break;
            default: tile_column(m, n2p, g0, 4, k, a, as, e, es, n); break;
            }
        }
}

/* Rows 0 .. nfull * 8 - 1 take their full blocks by row tiles and the columns
 * past them by tail_columns; the rows past them (fewer than 8) their blocks
 * from kb_last. The padding columns (n2 .. n2p - 1) of the first rows are
 * left as they are: no caller reads them. */
PRT_SIMD_CLONES void prt_bake_rank_upper(float *m, int n2, int n2p, const float *y, int n)
{
    const int nfull = n2 >> 3, nb = n2p >> 3, jfull = 8 * nfull;
    int j = 0;
    for (; j + 4 <= jfull; j += 4) /* rows j .. j + 3 start at the same block */
        tile_rows(m, n2p, j, j >> 3, jfull < n2 ? nfull : nb, 1, y, n2p, y, n2p, n);
    if (jfull < n2)
        tail_columns(m, n2, n2p, y, n2p, y, n2p, n);
    for (; j + 4 <= n2; j += 4)
        tile_rows(m, n2p, j, j >> 3, nb, 1, y, n2p, y, n2p, n);
    for (; j < n2; j++)
        tile_rows(m, n2p, j, j >> 3, nb, 0, y, n2p, y, n2p, n);
}

PRT_SIMD_CLONES void prt_bake_rank_full(float *m, int n2, int n2p, const float *a, int as, const float *e, int es,
                                        int n)
{
    const int nfull = n2 >> 3, nb = n2p >> 3, jfull = 8 * nfull;
    int j = 0;
    for (; j + 4 <= jfull; j += 4)
        tile_rows(m, n2p, j, 0, jfull < n2 ? nfull : nb, 1, a, as, e, es, n);
    if (jfull < n2)
        tail_columns(m, n2, n2p, a, as, e, es, n);
    for (; j + 4 <= n2; j += 4)
        tile_rows(m, n2p, j, 0, nb, 1, a, as, e, es, n);
    for (; j < n2; j++)
        tile_rows(m, n2p, j, 0, nb, 0, a, as, e, es, n);
}

/* prt_bake_frame_dir (bake_internal.h) for samples s0 .. s0 + n - 1 on eight
 * lanes: directions to x, y, z and weights (2 cos for uniform rays, else 1)
 * to w, arrays of n rounded up to 8 (the last lanes repeat sample s0). */
PRT_SIMD_CLONES void prt_bake_frame_dirs(const prt_bake_frame *f, const prt_bake_samples *tab, int s0, int n,
                                         float *x, float *y, float *z, float *w)
{
    const v8f t0 = splat(f->t[0]), t1 = splat(f->t[1]), t2 = splat(f->t[2]);
    const v8f b0 = splat(f->b[0]), b1 = splat(f->b[1]), b2 = splat(f->b[2]);
    const v8f n0 = splat(f->n[0]), n1 = splat(f->n[1]), n2 = splat(f->n[2]);
    const v8f one = splat(1.0f), shift = splat(f->shift);
    for (int r0 = 0; r0 < n; r0 += 8) {
        float uf[8], cf[8], sf[8], zf[8], rf[8];
        for (int l = 0; l < 8; l++) {
            int s = r0 + l < n ? s0 + r0 + l : s0;
            uf[l] = tab->u[s];
            cf[l] = tab->cos_phi[s];
            sf[l] = tab->sin_phi[s];
        }
        v8f u;
        memcpy(&u, uf, sizeof u);
        u = u + shift;
        /* u >= 1 ? u - 1 : u (u - 0 is u, exactly) */
        typedef int v8i __attribute__((vector_size(32)));
        v8i wrap = (u >= one) & (v8i)one;
        u = u - (v8f)wrap;
        memcpy(uf, &u, sizeof u);
        if (f->uniform) {
            v8f zv = one - u, q = u * (splat(2.0f) - u);
            memcpy(zf, &zv, sizeof zv);
            memcpy(rf, &q, sizeof q);
            for (int l = 0; l < 8; l++)
                rf[l] = sqrtf(rf[l]);
        } else {
            v8f q = one - u;
            memcpy(zf, &q, sizeof q);
            for (int l = 0; l < 8; l++) {
                zf[l] = sqrtf(zf[l]);
                rf[l] = sqrtf(uf[l]);
            }
        }
        v8f zv, rv, cv, sv;
        memcpy(&zv, zf, sizeof zv);
        memcpy(&rv, rf, sizeof rv);
        memcpy(&cv, cf, sizeof cv);
        memcpy(&sv, sf, sizeof sv);
        v8f xl = rv * cv, yl = rv * sv;
        v8f dx = xl * t0 + yl * b0 + zv * n0, dy = xl * t1 + yl * b1 + zv * n1, dz = xl * t2 + yl * b2 + zv * n2;
        v8f wv = one;
        if (f->uniform)
            wv = splat(2.0f) * zv;
        memcpy(x + r0, &dx, sizeof dx);
        memcpy(y + r0, &dy, sizeof dy);
        memcpy(z + r0, &dz, sizeof dz);
        memcpy(w + r0, &wv, sizeof wv);
    }
}
