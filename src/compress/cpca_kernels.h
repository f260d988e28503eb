/* The inner products of the CPCA fit outside the matrix products (seeding distances,
 * weights, error figures), summed in a fixed order (eight
 * double partial sums, combined pairwise) so that a result depends on its
 * inputs alone: not on the thread, the CPU or its vector width (the project
 * builds with -ffp-contract=off). Float products are exact in double. */
#ifndef PRT_COMPRESS_CPCA_KERNELS_H
#define PRT_COMPRESS_CPCA_KERNELS_H

#include <stddef.h>

double prt_cpca_dot(const float *a, const float *b, size_t n);
/* the same for double rows, and a double row with a float one */
double prt_cpca_dot_d(const double *a, const double *b, size_t n);
double prt_cpca_dot_df(const double *a, const float *b, size_t n);
/* sum_e (a_e - b_e)^2 */
double prt_cpca_dist2(const float *a, const float *b, size_t n);

/* acc_e += x_e (element-wise: the same sums as a scalar loop) */
void prt_cpca_accumulate(double *acc, const float *x, size_t n);
/* x - mean, element-wise in double, into out_d, or rounded into out_f when
 * out_d is NULL; returns |x - mean|^2, the same sum as prt_cpca_dist2 */
double prt_cpca_centre(const float *x, const float *mean, size_t n, float *out_f, double *out_d);
/* Element-wise row operations (the same values as scalar loops):
 * y_e -= c x_e, from double or float rows; y_e /= d. */
void prt_cpca_sub_scaled(double *y, const double *x, double c, size_t n);
void prt_cpca_sub_scaled_f(double *y, const float *x, double c, size_t n);
void prt_cpca_divide(double *y, double d, size_t n);

#endif
