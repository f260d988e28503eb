/* Fixed-order inner products (cpca_kernels.h). The eight partial sums are
 * lanes 0-3 and 4-7 of two GCC vectors of four doubles (vector extensions
 * are lane-wise IEEE operations, lowered to whatever the target has: AVX2
 * registers, SSE2 pairs or scalar code), so the sums are the same on every
 * ISA and several times faster than a scalar loop the compiler may not
 * reorder. The 32-byte halves are the widest vectors AVX2 holds in a
 * register (one 64-byte vector went through the stack on every step), and
 * the AVX2 clones (GCC function multi-versioning, picked at load time)
 * round exactly as the baseline build. */
#include "compress/cpca_kernels.h"

#include "compress/cpca_clones.h"

#include <string.h>

typedef double v4d __attribute__((vector_size(32), may_alias));
typedef float v4f __attribute__((vector_size(16), may_alias));

/* Eight partial sums: lanes 0-3 in lo, 4-7 in hi. */
typedef struct lanes {
    v4d lo, hi;
} lanes;

/* (Helpers take and give pointers: a vector passed by value would change
 * with the ABI of the widest ISA.) */
INLINE void zero(lanes *s)
{
    s->lo = (v4d){0};
    s->hi = (v4d){0};
}

INLINE void load8(const float *p, v4d *lo, v4d *hi)
{
    v4f a, b;
    memcpy(&a, p, sizeof a);
    memcpy(&b, p + 4, sizeof b);
    *lo = __builtin_convertvector(a, v4d);
    *hi = __builtin_convertvector(b, v4d);
}

INLINE void load8d(const double *p, v4d *lo, v4d *hi)
{
    memcpy(lo, p, sizeof *lo);
    memcpy(hi, p + 4, sizeof *hi);
}

INLINE void store8d(double *p, const v4d *lo, const v4d *hi)
{
    memcpy(p, lo, sizeof *lo);
    memcpy(p + 4, hi, sizeof *hi);
}

/* (s0 + s4 + s1 + s5) + (s2 + s6 + s3 + s7) pairwise, after the tail's
 * scalar terms went to lanes 0, 1, ... in order. */
INLINE double combine(const lanes *s, const double *tail_a, const double *tail_b, const float *tail_af,
                      const float *tail_bf, size_t tail, int diff)
{
    double l[8];
    store8d(l, &s->lo, &s->hi);
    for (size_t t = 0; t < tail; t++) {
        double a = tail_a ? tail_a[t] : (double)tail_af[t], b = tail_b ? tail_b[t] : (double)tail_bf[t];
        if (diff) {
            double d = a - b;
            l[t] += d * d;
        } else
            l[t] += a * b;
    }
    return ((l[0] + l[4]) + (l[1] + l[5])) + ((l[2] + l[6]) + (l[3] + l[7]));
}

CLONES double prt_cpca_dot(const float *a, const float *b, size_t n)
{
    lanes s;
    zero(&s);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v4d x0, x1, y0, y1;
        load8(a + i, &x0, &x1);
        load8(b + i, &y0, &y1);
        s.lo += x0 * y0;
        s.hi += x1 * y1;
    }
    return combine(&s, NULL, NULL, a + i, b + i, n - i, 0);
}

CLONES double prt_cpca_dist2(const float *a, const float *b, size_t n)
{
    lanes s;
    zero(&s);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v4d x0, x1, y0, y1;
        load8(a + i, &x0, &x1);
        load8(b + i, &y0, &y1);
        v4d d0 = x0 - y0, d1 = x1 - y1;
        s.lo += d0 * d0;
        s.hi += d1 * d1;
    }
    return combine(&s, NULL, NULL, a + i, b + i, n - i, 1);
}

CLONES void prt_cpca_accumulate(double *acc, const float *x, size_t n)
{
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v4d a0, a1, v0, v1;
        load8d(acc + i, &a0, &a1);
        load8(x + i, &v0, &v1);
        a0 += v0;
        a1 += v1;
        store8d(acc + i, &a0, &a1);
    }
    for (; i < n; i++)
        acc[i] += (double)x[i];
}

CLONES double prt_cpca_centre(const float *x, const float *mean, size_t n, float *out_f, double *out_d)
{
    lanes s;
    zero(&s);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v4d a0, a1, b0, b1;
        load8(x + i, &a0, &a1);
        load8(mean + i, &b0, &b1);
        a0 -= b0;
        a1 -= b1;
        s.lo += a0 * a0;
        s.hi += a1 * a1;
        if (out_d)
            store8d(out_d + i, &a0, &a1);
        else {
            v4f f0 = __builtin_convertvector(a0, v4f), f1 = __builtin_convertvector(a1, v4f);
            memcpy(out_f + i, &f0, sizeof f0);
            memcpy(out_f + i + 4, &f1, sizeof f1);
        }
    }
    for (size_t t = i; t < n; t++) {
        double d = (double)x[t] - (double)mean[t];
        if (out_d)
            out_d[t] = d;
        else
            out_f[t] = (float)d;
    }
    return combine(&s, NULL, NULL, x + i, mean + i, n - i, 1);
}

CLONES void prt_cpca_sub_scaled(double *y, const double *x, double c, size_t n)
{
    v4d cv = (v4d){0} + c;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v4d a0, a1, b0, b1;
        load8d(y + i, &a0, &a1);
        load8d(x + i, &b0, &b1);
        a0 -= cv * b0;
        a1 -= cv * b1;
        store8d(y + i, &a0, &a1);
    }
    for (; i < n; i++)
        y[i] -= c * x[i];
}

CLONES void prt_cpca_sub_scaled_f(double *y, const float *x, double c, size_t n)
{
    v4d cv = (v4d){0} + c;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v4d a0, a1, b0, b1;
        load8d(y + i, &a0, &a1);
        load8(x + i, &b0, &b1);
        a0 -= cv * b0;
        a1 -= cv * b1;
        store8d(y + i, &a0, &a1);
    }
    for (; i < n; i++)
        y[i] -= c * (double)x[i];
}

CLONES void prt_cpca_divide(double *y, double d, size_t n)
{
    v4d dv = (v4d){0} + d;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v4d a0, a1;
        load8d(y + i, &a0, &a1);
        a0 /= dv;
        a1 /= dv;
        store8d(y + i, &a0, &a1);
    }
    for (; i < n; i++)
        y[i] /= d;
}

CLONES double prt_cpca_dot_d(const double *a, const double *b, size_t n)
{
    lanes s;
    zero(&s);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v4d x0, x1, y0, y1;
        load8d(a + i, &x0, &x1);
        load8d(b + i, &y0, &y1);
        s.lo += x0 * y0;
        s.hi += x1 * y1;
    }
    return combine(&s, a + i, b + i, NULL, NULL, n - i, 0);
}

CLONES double prt_cpca_dot_df(const double *a, const float *b, size_t n)
{
    lanes s;
    zero(&s);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v4d x0, x1, y0, y1;
        load8d(a + i, &x0, &x1);
        load8(b + i, &y0, &y1);
        s.lo += x0 * y0;
        s.hi += x1 * y1;
    }
    return combine(&s, a + i, NULL, NULL, b + i, n - i, 0);
}
