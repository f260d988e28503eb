/* One cluster's affine subspace: its mean and first P principal directions. */
#ifndef PRT_COMPRESS_CPCA_BASIS_H
#define PRT_COMPRESS_CPCA_BASIS_H

#include <stdbool.h>
#include <stdint.h>

/* The cluster of items idx[0 .. m-1] (rows of X, dim floats each, ascending
 * so that sums run in item order): mean (dim floats) and basis (P rows of
 * dim floats, orthonormal, largest variance first; rows beyond the
 * cluster's rank are zero). False when out of memory or LAPACK fails. */
bool prt_cpca_cluster_basis(const float *X, uint32_t dim, const uint32_t *idx, uint32_t m, uint32_t pca,
                            float *mean, float *basis);

/* LAPACK's BLAS on one thread: the fit's own threads call it, one cluster
 * each, and its partial sums must not depend on a thread count. */
void prt_cpca_blas_single_thread(void);

#endif
