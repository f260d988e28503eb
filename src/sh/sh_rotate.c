/* Rotation of SH coefficient vectors (see sh.h).
 *
 * Ivanic-Ruedenberg: band l's block M^l follows from M^(l-1) and the band-1
 * block R^1 (R itself, rows and columns in the order y, z, x of Y_1-1, Y_10,
 * Y_11; our basis has no Condon-Shortley phase, which is the basis the
 * recurrence is written for):
 *   M^l_mn = u U + v V + w W,
 * with u, v, w depending on (l, m, n) only, so they are tabulated once, and
 * U, V, W sums of the products P(i, a, b) = R^1_i* x M^(l-1)_a*. Only
 * multiplications and additions of bounded numbers: stable for any order. */
#include "sh/sh.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>

#include "core/rotation.h"

int prt_sh_rotation_size(int order)
{
    return prt_sh_rotation_offset(order);
}

/* u, v, w per entry of the blocks of bands 2 .. MAX-1, at the same offsets as
 * the blocks. v carries the sqrt(2) of m = +-1 and the sign of m = 0. */
static double table_u[PRT_SH_ROTATION_MAX_SIZE];
static double table_v[PRT_SH_ROTATION_MAX_SIZE];
static double table_w[PRT_SH_ROTATION_MAX_SIZE];
static pthread_once_t table_once = PTHREAD_ONCE_INIT;

static void build_tables(void)
{
    for (int l = 2; l < PRT_SH_MAX_ORDER; l++) {
        int size = 2 * l + 1;
        double *u = table_u + prt_sh_rotation_offset(l);
        double *v = table_v + prt_sh_rotation_offset(l);
        double *w = table_w + prt_sh_rotation_offset(l);
        for (int m = -l; m <= l; m++)
            for (int n = -l; n <= l; n++) {
                int am = abs(m), k = (m + l) * size + (n + l);
                double d = m == 0 ? 1.0 : 0.0;
                double denom = abs(n) < l ? (double)((l + n) * (l - n)) : (double)(2 * l * (2 * l - 1));
                u[k] = sqrt((double)((l + m) * (l - m)) / denom);
                v[k] = 0.5 * sqrt((1 + d) * (double)((l + am - 1) * (l + am)) / denom) * (1 - 2 * d);
                w[k] = -0.5 * sqrt((double)((l - am - 1) * (l - am)) / denom) * (1 - d);
                if (am == 1)
                    v[k] *= M_SQRT2; /* V = sqrt(2) P(+-1, 0, n) there */
            }
    }
}

/* P(i, a, b) of the recurrence; r1 is the 3x3 band-1 block, prev band l-1's
 * block (size 2l - 1), indices centred. */
static inline double rec_p(const double *r1, const double *prev, int l, int i, int a, int b)
{
    int ps = 2 * l - 1;
    const double *row = prev + (a + l - 1) * ps;
    const double *ri = r1 + (i + 1) * 3;
    if (b == l)
        return ri[2] * row[2 * l - 2] - ri[0] * row[0];
    if (b == -l)
        return ri[2] * row[0] + ri[0] * row[2 * l - 2];
    return ri[1] * row[b + l - 1];
}

static void build_band(int l, const double *r1, const double *prev, double *out)
{
    const int size = 2 * l + 1, off = prt_sh_rotation_offset(l);
    const double *tu = table_u + off, *tv = table_v + off, *tw = table_w + off;
    for (int m = -l; m <= l; m++) {
        int am = m < 0 ? -m : m;
        for (int n = -l; n <= l; n++) {
            int k = (m + l) * size + (n + l);
            double sum = 0;
            if (am < l)
                sum += tu[k] * rec_p(r1, prev, l, 0, m, n);
            if (m == 0)
                sum += tv[k] * (rec_p(r1, prev, l, 1, 1, n) + rec_p(r1, prev, l, -1, -1, n));
            else if (m == 1)
                sum += tv[k] * rec_p(r1, prev, l, 1, 0, n);
            else if (m == -1)
                sum += tv[k] * rec_p(r1, prev, l, -1, 0, n);
            else if (m > 0)
                sum += tv[k] * (rec_p(r1, prev, l, 1, m - 1, n) - rec_p(r1, prev, l, -1, -m + 1, n));
            else
                sum += tv[k] * (rec_p(r1, prev, l, 1, m + 1, n) + rec_p(r1, prev, l, -1, -m - 1, n));
            if (am < l - 1) {
                if (m > 0)
                    sum += tw[k] * (rec_p(r1, prev, l, 1, m + 1, n) + rec_p(r1, prev, l, -1, -m - 1, n));
                else if (m < 0)
                    sum += tw[k] * (rec_p(r1, prev, l, 1, m - 1, n) - rec_p(r1, prev, l, -1, -m + 1, n));
            }
            out[k] = sum;
        }
    }
}

void prt_sh_rotation_build(int order, const double r[9], double *blocks)
{
    if (order < 1)
        return;
    blocks[0] = 1;
    if (order < 2)
        return;
    /* Band 1: index 0, 1, 2 = y, z, x, i.e. world axis 1, 2, 0. */
    static const int axis[3] = {1, 2, 0};
    double *r1 = blocks + 1;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r1[3 * i + j] = r[3 * axis[i] + axis[j]];
    if (order < 3)
        return;
    pthread_once(&table_once, build_tables);
    for (int l = 2; l < order; l++)
        build_band(l, r1, blocks + prt_sh_rotation_offset(l - 1), blocks + prt_sh_rotation_offset(l));
}

void prt_sh_rotation_build_quat(int order, const double q[4], double *blocks)
{
    double r[9];
    prt_rot_from_quat(q, r);
    prt_sh_rotation_build(order, r, blocks);
}

void prt_sh_rotation_build_f(int order, const double r[9], float *blocks)
{
    double tmp[PRT_SH_ROTATION_MAX_SIZE];
    prt_sh_rotation_build(order, r, tmp);
    int n = prt_sh_rotation_size(order);
    for (int k = 0; k < n; k++)
        blocks[k] = (float)tmp[k];
}

#define PRT_SH_ROTATE_BODY(T)                                                      \
    for (int l = 0; l < order; l++) {                                              \
        const int size = 2 * l + 1, base = l * l;                                  \
        const T *b = blocks + prt_sh_rotation_offset(l);                           \
        for (int i = 0; i < size; i++) {                                           \
            T acc[4] = {0, 0, 0, 0};                                               \
            const T *row = b + i * size;                                           \
            if (channels == 3) {                                                   \
                for (int j = 0; j < size; j++) {                                   \
                    const T *x = in + 3 * (base + j);                              \
                    acc[0] += row[j] * x[0];                                       \
                    acc[1] += row[j] * x[1];                                       \
                    acc[2] += row[j] * x[2];                                       \
                }                                                                  \
                T *y = out + 3 * (base + i);                                       \
                y[0] = acc[0];                                                     \
                y[1] = acc[1];                                                     \
                y[2] = acc[2];                                                     \
            } else {                                                               \
                for (int c = 0; c < channels; c++) {                               \
                    T a = 0;                                                       \
                    for (int j = 0; j < size; j++)                                 \
                        a += row[j] * in[channels * (base + j) + c];               \
                    out[channels * (base + i) + c] = a;                            \
                }                                                                  \
            }                                                                      \
        }                                                                          \
    }

void prt_sh_rotate(int order, const double *blocks, const double *in, double *out, int channels)
{
    PRT_SH_ROTATE_BODY(double)
}

void prt_sh_rotate_f(int order, const float *blocks, const float *in, float *out, int channels)
{
    PRT_SH_ROTATE_BODY(float)
}
