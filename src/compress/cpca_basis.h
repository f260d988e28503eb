/* One cluster's affine subspace: its mean and first P principal directions. */
#ifndef PRT_COMPRESS_CPCA_BASIS_H
#define PRT_COMPRESS_CPCA_BASIS_H

#include <stdbool.h>
#include <stdint.h>

#include "compress/cpca_work.h"

/* The cluster of items idx[0 .. m-1] (rows of X, dim floats each, ascending
 * so that sums run in item order): mean (dim floats) and basis (P rows of
 * dim floats, orthonormal, largest variance first; rows beyond the
 * cluster's rank are zero). The iterative solver starts from block
 * (prt_cpca_block_rows(pca) rows of dim floats: the cluster's block from the
 * previous call, zero rows where there is none) and leaves its converged
 * block there; block NULL: it starts from basis's rows on entry. With step
 * (and a block), one subspace-iteration product in float (cpca_basis.c): the
 * Ritz vectors of the block's span for these members, not the converged
 * basis, and the block advanced by one power step; the CPCA iteration's
 * intermediate bases, which only have to lower its residual. Scratch memory
 * from work (reset first; NULL: allocated and freed here), the same result
 * either way. False when out of memory or the eigensolver fails. */
bool prt_cpca_cluster_basis(const float *X, uint32_t dim, const uint32_t *idx, uint32_t m, uint32_t pca,
                            float *mean, float *basis, float *block, bool step, prt_cpca_work *work);
/* Rows of the iterative solver's block for P wanted directions. */
uint32_t prt_cpca_block_rows(uint32_t pca);
/* The same by the direct solver alone (Eigen on the Gram or scatter
 * matrix): the iterative solver's fallback, and the tests' reference. */
bool prt_cpca_cluster_basis_direct(const float *X, uint32_t dim, const uint32_t *idx, uint32_t m, uint32_t pca,
                                   float *mean, float *basis);

#endif
