/* Fixed-order inner products (cpca_kernels.h). The eight partial sums are
 * the lanes of a GCC vector (vector extensions are lane-wise IEEE
 * operations, lowered to whatever the target has: AVX-512, AVX2 pairs,
 * SSE2 quads or scalar code), so the sums are the same on every ISA and
 * several times faster than a scalar loop the compiler may not reorder. */
#include "compress/cpca_kernels.h"

#include <string.h>

typedef double v8d __attribute__((vector_size(64)));

/* (Helpers take and give pointers: a vector passed by value would change
 * with the ABI of the widest ISA.) */
static double combine(const v8d *s)
{
    return (((*s)[0] + (*s)[4]) + ((*s)[1] + (*s)[5])) + (((*s)[2] + (*s)[6]) + ((*s)[3] + (*s)[7]));
}

static void load8(const float *p, v8d *v)
{
    float f[8];
    memcpy(f, p, sizeof f);
    *v = (v8d){f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]};
}

double prt_cpca_dot(const float *a, const float *b, size_t n)
{
    v8d s = {0};
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v8d x, y;
        load8(a + i, &x);
        load8(b + i, &y);
        s += x * y;
    }
    for (int l = 0; i < n; i++, l++)
        s[l] += (double)a[i] * (double)b[i];
    return combine(&s);
}

double prt_cpca_dist2(const float *a, const float *b, size_t n)
{
    v8d s = {0};
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v8d x, y;
        load8(a + i, &x);
        load8(b + i, &y);
        v8d d = x - y;
        s += d * d;
    }
    for (int l = 0; i < n; i++, l++) {
        double d = (double)a[i] - (double)b[i];
        s[l] += d * d;
    }
    return combine(&s);
}

void prt_cpca_accumulate(double *acc, const float *x, size_t n)
{
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v8d a, v;
        memcpy(&a, acc + i, sizeof a);
        load8(x + i, &v);
        a += v;
        memcpy(acc + i, &a, sizeof a);
    }
    for (; i < n; i++)
        acc[i] += (double)x[i];
}

double prt_cpca_centre(const float *x, const float *mean, size_t n, float *out_f, double *out_d)
{
    v8d s = {0};
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v8d a, b;
        load8(x + i, &a);
        load8(mean + i, &b);
        a -= b;
        s += a * a;
        if (out_d)
            memcpy(out_d + i, &a, sizeof a);
        else
            for (int l = 0; l < 8; l++)
                out_f[i + l] = (float)a[l];
    }
    for (int l = 0; i < n; i++, l++) {
        double d = (double)x[i] - (double)mean[i];
        s[l] += d * d;
        if (out_d)
            out_d[i] = d;
        else
            out_f[i] = (float)d;
    }
    return combine(&s);
}

void prt_cpca_sub_scaled(double *y, const double *x, double c, size_t n)
{
    v8d cv = (v8d){0} + c;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v8d a, b;
        memcpy(&a, y + i, sizeof a);
        memcpy(&b, x + i, sizeof b);
        a -= cv * b;
        memcpy(y + i, &a, sizeof a);
    }
    for (; i < n; i++)
        y[i] -= c * x[i];
}

void prt_cpca_sub_scaled_f(double *y, const float *x, double c, size_t n)
{
    v8d cv = (v8d){0} + c;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v8d a, b;
        memcpy(&a, y + i, sizeof a);
        load8(x + i, &b);
        a -= cv * b;
        memcpy(y + i, &a, sizeof a);
    }
    for (; i < n; i++)
        y[i] -= c * (double)x[i];
}

void prt_cpca_divide(double *y, double d, size_t n)
{
    v8d dv = (v8d){0} + d;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v8d a;
        memcpy(&a, y + i, sizeof a);
        a /= dv;
        memcpy(y + i, &a, sizeof a);
    }
    for (; i < n; i++)
        y[i] /= d;
}

double prt_cpca_dot_d(const double *a, const double *b, size_t n)
{
    v8d s = {0};
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v8d x, y;
        memcpy(&x, a + i, sizeof x);
        memcpy(&y, b + i, sizeof y);
        s += x * y;
    }
    for (int l = 0; i < n; i++, l++)
        s[l] += a[i] * b[i];
    return combine(&s);
}

double prt_cpca_dot_df(const double *a, const float *b, size_t n)
{
    v8d s = {0};
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        v8d x, y;
        memcpy(&x, a + i, sizeof x);
        load8(b + i, &y);
        s += x * y;
    }
    for (int l = 0; i < n; i++, l++)
        s[l] += a[i] * (double)b[i];
    return combine(&s);
}
