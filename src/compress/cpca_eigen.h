/* All eigenpairs of a small symmetric matrix for the CPCA fit (the
 * Rayleigh-Ritz problems, the direct solve of small clusters), by Eigen in
 * a fixed order of operations (cpca_eigen.cpp): the same bits on every CPU. */
#ifndef PRT_COMPRESS_CPCA_EIGEN_H
#define PRT_COMPRESS_CPCA_EIGEN_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* a: n x n row-major, upper triangle read. values: n, ascending; vectors:
 * n x n row-major, column j the unit eigenvector of values[j]. False when
 * the solver fails or memory runs out. */
bool prt_cpca_symmetric_eigen(const double *a, uint32_t n, double *values, double *vectors);

#ifdef __cplusplus
}
#endif

#endif
