/* Helpers shared by the SH tests: a reproducible random source, random
 * rotations, Gauss-Legendre nodes, expansions evaluated at a direction. */
#ifndef PRT_TESTS_SH_UTIL_H
#define PRT_TESTS_SH_UTIL_H

#include <math.h>
#include <stdint.h>

#include "core/rotation.h"
#include "sh/sh.h"

/* xorshift64*: the same numbers on every platform. */
static inline double sh_rand(uint64_t *state)
{
    uint64_t x = *state;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *state = x;
    return (double)((x * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

/* Uniform in [-1, 1]. */
static inline double sh_rand_signed(uint64_t *state) { return 2 * sh_rand(state) - 1; }

static inline void sh_rand_dir(uint64_t *state, double d[3])
{
    double z = sh_rand_signed(state), p = 2 * M_PI * sh_rand(state), s = sqrt(fmax(0, 1 - z * z));
    d[0] = s * cos(p);
    d[1] = s * sin(p);
    d[2] = z;
}

/* A random rotation (uniform unit quaternion by normalising a 4D Gaussian-ish
 * sample; exact uniformity does not matter here). */
static inline void sh_rand_rotation(uint64_t *state, double r[9])
{
    double q[4], n = 0;
    do {
        n = 0;
        for (int k = 0; k < 4; k++) {
            q[k] = sh_rand_signed(state);
            n += q[k] * q[k];
        }
    } while (n > 1 || n < 1e-4);
    prt_rot_from_quat(q, r);
}

/* sum_i c[channels * i + ch] Y_i(d) */
static inline double sh_expand(int order, const double *c, int channels, int ch, const double d[3])
{
    double y[PRT_SH_MAX_COEFFS], s = 0;
    prt_sh_eval_d(order, d, y);
    for (int i = 0; i < order * order; i++)
        s += c[channels * i + ch] * y[i];
    return s;
}

/* n-point Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n from the
 * Chebyshev guesses; converges to machine precision for n up to thousands). */
static inline void sh_gauss_legendre(int n, double *x, double *w)
{
    for (int i = 0; i < n; i++) {
        double t = cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 1;
        for (int it = 0; it < 100; it++) {
            double p0 = 1, p1 = t;
            for (int k = 2; k <= n; k++) {
                double p2 = ((2 * k - 1) * t * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (t * p1 - p0) / (t * t - 1);
            double dt = p1 / dp;
            t -= dt;
            if (fabs(dt) < 1e-16)
                break;
        }
        x[i] = t;
        w[i] = 2 / ((1 - t * t) * dp * dp);
    }
}

/* Largest |B B^T - I| over all blocks of an order-N rotation. */
static inline double sh_orthonormality_error(int order, const double *blocks)
{
    double worst = 0;
    for (int l = 0; l < order; l++) {
        const int n = 2 * l + 1;
        const double *b = blocks + prt_sh_rotation_offset(l);
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                double s = 0;
                for (int k = 0; k < n; k++)
                    s += b[i * n + k] * b[j * n + k];
                worst = fmax(worst, fabs(s - (i == j)));
            }
    }
    return worst;
}

/* out = a b, block by block (out may not alias). */
static inline void sh_blocks_mul(int order, const double *a, const double *b, double *out)
{
    for (int l = 0; l < order; l++) {
        const int n = 2 * l + 1, off = prt_sh_rotation_offset(l);
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++) {
                double s = 0;
                for (int k = 0; k < n; k++)
                    s += a[off + i * n + k] * b[off + k * n + j];
                out[off + i * n + j] = s;
            }
    }
}

#endif
