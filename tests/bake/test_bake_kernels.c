/* The bake's vector kernels (bake_kernels.c) against one ray at a time.
 *
 * The batched SH evaluation and the blocked glossy sums keep the scalar
 * code's operations and order for every element, so they must give the same
 * bits as prt_bake_sh_eval and as rank-1 updates written out here in plain C
 * (this file's code is the default, non-cloned build), whatever the batch
 * size and whichever clone (AVX-512, AVX2, default) the CPU runs. Their
 * accuracy is then that of a recursive float sum: each glossy entry is the
 * sum of n float products, within gamma_n = n u / (1 - n u), u = 2^-24, of
 * the sum of their absolute values (Higham, "Accuracy and stability of
 * numerical algorithms", 3.1), checked against a double-precision sum. */
#include <float.h>
#include <math.h>
#include <stdint.h>

#include "bake/bake_internal.h"
#include "test.h"

#define NMAX 1100 /* rays in one sum */

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static float uniform01(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (float)(rng >> 40) * (1.0f / 16777216.0f);
}

static void random_dir(float d[3])
{
    float z = 1 - 2 * uniform01(), ph = 6.2831853f * uniform01(), r = sqrtf(fmaxf(0.0f, 1 - z * z));
    d[0] = r * cosf(ph);
    d[1] = r * sinf(ph);
    d[2] = z;
}

static int same_bits(const float *a, const float *b, size_t n)
{
    return memcmp(a, b, sizeof(float) * n) == 0;
}

int main(void)
{
    static float x[NMAX], y[NMAX], z[NMAX];
    const int n2max = PRT_BAKE_MAX_ORDER * PRT_BAKE_MAX_ORDER, n2pmax = (n2max + 7) & ~7;
    float *ys = prt_bake_aligned_zalloc(sizeof(float) * NMAX * n2pmax);
    float *yb = prt_bake_aligned_zalloc(sizeof(float) * NMAX * n2pmax);
    float *e = prt_bake_aligned_zalloc(sizeof(float) * NMAX * 3 * n2pmax);
    float *m_ref = prt_bake_aligned_zalloc(sizeof(float) * n2max * n2pmax);
    float *m_new = prt_bake_aligned_zalloc(sizeof(float) * n2max * n2pmax);
    double *m_d = calloc((size_t)n2max * n2max, sizeof(double)), *m_abs = calloc((size_t)n2max * n2max, sizeof(double));
    CHECK(ys && yb && e && m_ref && m_new && m_d && m_abs, "memory");
    for (int r = 0; r < NMAX; r++) {
        float d[3];
        random_dir(d);
        if (r == 0)
            d[0] = d[1] = 0, d[2] = 1; /* the pole */
        x[r] = d[0];
        y[r] = d[1];
        z[r] = d[2];
    }

    /* Directions: batched (every tail, both kinds of ray set) = one at a time. */
    prt_bake_samples tab;
    prt_error err;
    CHECK(prt_bake_samples_init(&tab, 1000, &err), "samples");
    for (int uniform = 0; uniform <= 1; uniform++)
        for (int p = 0; p < 20; p++) {
            float o[3] = {0, 0, 0}, nrm[3];
            random_dir(nrm);
            prt_bake_frame f;
            prt_bake_frame_init(&f, o, nrm, 3, (uint32_t)p, uniform);
            int bad = 0;
            for (int s0 = 0, n = 1; s0 < tab.count; s0 += n, n = n % PRT_BAKE_BATCH + 1) {
                float bx[PRT_BAKE_BATCH], by[PRT_BAKE_BATCH], bz[PRT_BAKE_BATCH], bw[PRT_BAKE_BATCH];
                int nn = s0 + n <= tab.count ? n : tab.count - s0;
                prt_bake_frame_dirs(&f, &tab, s0, nn, bx, by, bz, bw);
                for (int r = 0; r < nn; r++) {
                    float d[3], zc = prt_bake_frame_dir(&f, &tab, s0 + r, d), w = uniform ? 2.0f * zc : 1.0f;
                    bad += memcmp(d, (float[3]){bx[r], by[r], bz[r]}, sizeof d) != 0 || memcmp(&w, &bw[r], 4) != 0;
                }
            }
            CHECK(bad == 0, "point %d (uniform %d): %d batched directions differ from one at a time", p, uniform, bad);
        }
    prt_bake_samples_free(&tab);

    for (int order = 1; order <= PRT_BAKE_MAX_ORDER; order++) {
        const int n2 = order * order, n2p = (n2 + 7) & ~7, es = 3 * n2p;
        prt_bake_sh t;
        prt_bake_sh_init(&t, order);

        /* SH values: batched (every tail length) = one direction at a time. */
        memset(ys, 0, sizeof(float) * NMAX * n2p); /* the padding */
        for (int r = 0; r < NMAX; r++) {
            const float d[3] = {x[r], y[r], z[r]};
            prt_bake_sh_eval(&t, d, ys + (size_t)r * n2p);
        }
        memset(yb, 0, sizeof(float) * NMAX * n2p);
        for (int r0 = 0, n = 1; r0 < NMAX; r0 += n, n = n % 37 + 1)
            prt_bake_sh_eval_batch(&t, r0 + n <= NMAX ? n : NMAX - r0, x + r0, y + r0, z + r0,
                                   yb + (size_t)r0 * n2p, n2p);
        CHECK(same_bits(ys, yb, (size_t)NMAX * n2p), "order %d: batched SH values differ from one at a time", order);

        /* Exit transfer rows for the full update: any values. */
        for (int r = 0; r < NMAX; r++)
            for (int k = 0; k < es; k++)
                e[(size_t)r * es + k] = (k % n2p) < n2 ? 2 * uniform01() - 1 : 0;

        /* Glossy sums: rank-1 updates in ray order, from a non-zero start. */
        for (int full = 0; full <= 1; full++) {
            const int ch = full ? order % 3 : 0; /* a channel's rows of e */
            const float *er = full ? e + ch * n2p : ys;
            const int ers = full ? es : n2p;
            for (int j = 0; j < n2; j++)
                for (int k = 0; k < n2p; k++)
                    m_ref[j * n2p + k] = k < n2 ? 0.25f * (float)((j * 7 + k * 3) % 5) : 0;
            memcpy(m_new, m_ref, sizeof(float) * n2 * n2p);
            for (int r = 0; r < NMAX; r++) {
                const float *a = ys + (size_t)r * n2p, *b = er + (size_t)r * ers;
                for (int j = 0; j < n2; j++)
                    for (int k = full ? 0 : (j & ~7); k < n2p; k++)
                        m_ref[j * n2p + k] += a[j] * b[k];
            }
            for (int r0 = 0, n = 0; r0 < NMAX; r0 += n, n = (n * 5 + 3) % (PRT_BAKE_BATCH + 1)) {
                int nn = r0 + n <= NMAX ? n : NMAX - r0;
                if (full)
                    prt_bake_rank_full(m_new, n2, n2p, ys + (size_t)r0 * n2p, n2p, er + (size_t)r0 * ers, ers, nn);
                else
                    prt_bake_rank_upper(m_new, n2, n2p, ys + (size_t)r0 * n2p, nn);
            }
            int bad = 0;
            for (int j = 0; j < n2; j++)
                for (int k = full ? 0 : j; k < n2; k++)
                    bad += memcmp(&m_ref[j * n2p + k], &m_new[j * n2p + k], sizeof(float)) != 0;
            CHECK(bad == 0, "order %d: blocked %s update differs from rank-1 updates in %d entries", order,
                  full ? "full" : "upper", bad);

            /* Accuracy: against the exact (double) sum of the same products. */
            memset(m_new, 0, sizeof(float) * n2 * n2p);
            for (int r0 = 0; r0 < NMAX; r0 += PRT_BAKE_BATCH) {
                int nn = NMAX - r0 < PRT_BAKE_BATCH ? NMAX - r0 : PRT_BAKE_BATCH;
                if (full)
                    prt_bake_rank_full(m_new, n2, n2p, ys + (size_t)r0 * n2p, n2p, er + (size_t)r0 * ers, ers, nn);
                else
                    prt_bake_rank_upper(m_new, n2, n2p, ys + (size_t)r0 * n2p, nn);
            }
            memset(m_d, 0, sizeof(double) * n2 * n2);
            memset(m_abs, 0, sizeof(double) * n2 * n2);
            for (int r = 0; r < NMAX; r++)
                for (int j = 0; j < n2; j++)
                    for (int k = 0; k < n2; k++) {
                        double p = (double)ys[(size_t)r * n2p + j] * er[(size_t)r * ers + k];
                        m_d[j * n2 + k] += p;
                        m_abs[j * n2 + k] += fabs(p);
                    }
            const double u = FLT_EPSILON / 2, gamma = NMAX * u / (1 - NMAX * u);
            double worst = 0;
            for (int j = 0; j < n2; j++)
                for (int k = full ? 0 : j; k < n2; k++) {
                    double dev = fabs(m_new[j * n2p + k] - m_d[j * n2 + k]);
                    worst = fmax(worst, m_abs[j * n2 + k] > 0 ? dev / (gamma * m_abs[j * n2 + k]) : dev);
                }
            CHECK(worst <= 1.0, "order %d %s: error %.3g of the bound gamma_n sum|terms|", order,
                  full ? "full" : "upper", worst);
        }
    }
    free(ys);
    free(yb);
    free(e);
    free(m_ref);
    free(m_new);
    free(m_d);
    free(m_abs);
    return prt_test_end("bake_kernels");
}
