/* Fixed-order inner products (cpca_kernels.h). */
#include "compress/cpca_kernels.h"

static double combine(const double s[8])
{
    return ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7]));
}

double prt_cpca_dot(const float *a, const float *b, size_t n)
{
    double s[8] = {0};
    size_t i = 0;
    for (; i + 8 <= n; i += 8)
        for (int l = 0; l < 8; l++)
            s[l] += (double)a[i + l] * (double)b[i + l];
    for (int l = 0; i < n; i++, l++)
        s[l] += (double)a[i] * (double)b[i];
    return combine(s);
}

double prt_cpca_dist2(const float *a, const float *b, size_t n)
{
    double s[8] = {0};
    size_t i = 0;
    for (; i + 8 <= n; i += 8)
        for (int l = 0; l < 8; l++) {
            double d = (double)a[i + l] - (double)b[i + l];
            s[l] += d * d;
        }
    for (int l = 0; i < n; i++, l++) {
        double d = (double)a[i] - (double)b[i];
        s[l] += d * d;
    }
    return combine(s);
}
