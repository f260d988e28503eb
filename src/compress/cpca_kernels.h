/* The inner products of the CPCA fit outside BLAS (seeding distances,
 * weights, error figures), summed in a fixed order (eight
 * double partial sums, combined pairwise) so that a result depends on its
 * inputs alone: not on the thread, the CPU or its vector width (the project
 * builds with -ffp-contract=off). Float products are exact in double. */
#ifndef PRT_COMPRESS_CPCA_KERNELS_H
#define PRT_COMPRESS_CPCA_KERNELS_H

#include <stddef.h>

double prt_cpca_dot(const float *a, const float *b, size_t n);
/* sum_e (a_e - b_e)^2 */
double prt_cpca_dist2(const float *a, const float *b, size_t n);

/* acc_e += x_e (element-wise: the same sums as a scalar loop) */
void prt_cpca_accumulate(double *acc, const float *x, size_t n);
/* x - mean, element-wise in double, into out_d, or rounded into out_f when
 * out_d is NULL */
void prt_cpca_centre(const float *x, const float *mean, size_t n, float *out_f, double *out_d);

#endif
