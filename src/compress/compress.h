/* prt compress: clustered PCA of a transfer's glossy matrices (and, when
 * asked, its diffuse vectors), the representation of prtfile/cpca.h.
 *
 * The fit is the paper's CPCA iteration (Sloan et al. 2003, section 4;
 * D3DX's high-quality mode): seed K clusters (k-means++ from a fixed seed),
 * then repeatedly compute each cluster's mean and first P principal
 * directions and move every item to the cluster whose affine P-dimensional
 * subspace reconstructs it best, until no item moves or the iteration limit.
 * Every item's result depends on the item and the clusters alone, every
 * sum over items runs in item order, and the products (cpca_gemm.h) and
 * the small symmetric eigenproblems (cpca_eigen.h, Eigen) run in a fixed
 * order of operations on each thread, so the result is the same for any
 * thread count, CPU model and vector ISA (no BLAS or LAPACK, whose kernels
 * OpenBLAS picks per CPU). */
#ifndef PRT_COMPRESS_COMPRESS_H
#define PRT_COMPRESS_COMPRESS_H

#include <stdbool.h>
#include <stdint.h>

#include "core/error.h"
#include "prtfile/cpca.h"
#include "prtfile/transfer.h"
#include "scene/scene.h"

#define PRT_COMPRESS_DEFAULT_CLUSTERS 64
#define PRT_COMPRESS_DEFAULT_PCA 8
#define PRT_COMPRESS_DEFAULT_ITERATIONS 12
/* The joint items' default P: the order-5 bunny's diffuse part needs 16 for
 * 0.5% (README, Performance). */
#define PRT_COMPRESS_DEFAULT_JOINT_PCA 16

typedef struct prt_compress_progress {
    double fraction;          /* of the current fit, 0 .. 1 */
    double seconds;           /* since the start */
    const char *stage;        /* e.g. "glossy K=64 P=8" */
} prt_compress_progress;

typedef void (*prt_compress_progress_fn)(void *user, const prt_compress_progress *p);

typedef struct prt_compress_params {
    uint32_t clusters;        /* K; 0: PRT_COMPRESS_DEFAULT_CLUSTERS (never more than the items) */
    int pca;                  /* P; -1: PRT_COMPRESS_DEFAULT_PCA, or with target_error the cap
                                 (PRT_CPCA_MAX_PCA); never more than the item's dimension */
    /* > 0: the smallest P (at K; K doubled when even the cap misses) whose
     * relative Frobenius error is at most this. */
    double target_error;
    bool diffuse;             /* also compress the diffuse vectors */
    /* > 0 (with diffuse): the diffuse vectors' own target, the smallest P
     * at K (cap PRT_CPCA_MAX_PCA) meeting it, whatever pca and target_error
     * say for the glossy matrices. The diffuse part of a glossy vertex is
     * its brightest term: at the glossy matrices' error it dominates the
     * image error, while its vectors (N^2 values) cost little per P. */
    double diffuse_target_error;
    /* One item per vertex: its diffuse vector, scaled by joint_weight,
     * beside its glossy matrix (zeros for a vertex without one), one
     * cluster id and one set of P weights for both (K, P, target_error as
     * for the glossy matrices). Sets both glossy_cpca and diffuse_cpca,
     * sharing cluster and weights (t->cpca_joint). */
    bool joint;
    double joint_weight;      /* > 0; a power of two keeps the split exact */
    bool release_dense;       /* joint: free t->glossy once stacked (the caller needs it no more;
                                 lost too when the fit then fails) */
    bool half;                /* the file stores float16: round basis and weights, measure after */
    int iterations;           /* 0: PRT_COMPRESS_DEFAULT_ITERATIONS */
    int threads;              /* 0: every core; the result does not depend on it */
    uint64_t seed;            /* seeding's random stream */
    prt_compress_progress_fn progress;
    void *progress_user;
} prt_compress_params;

typedef struct prt_compress_stats {
    double seconds;
    int threads;
    int fits;                 /* CPCA fits run (more than one with target_error) */
    int iterations;           /* of the last glossy fit */
} prt_compress_stats;

/* Fits n items of dim floats (rows of X) with K clusters and P basis
 * vectors into out (allocated here). */
bool prt_cpca_fit(const float *X, uint32_t n, uint32_t dim, uint32_t clusters, uint32_t pca,
                  const prt_compress_params *p, const char *stage, prt_cpca *out, int *iterations,
                  prt_error *err);

/* The same from a given clustering instead of the seeding: start[i] is item
 * i's cluster (< clusters; an empty cluster is reseeded). The
 * --target-error search starts each fit from the clusters of the last. */
bool prt_cpca_fit_from(const float *X, uint32_t n, uint32_t dim, uint32_t clusters, uint32_t pca,
                       const prt_compress_params *p, const char *stage, const uint32_t *start, prt_cpca *out,
                       int *iterations, prt_error *err);

/* Measures out->rel_error, worst_error, worst_item against X. */
void prt_cpca_measure(prt_cpca *c, const float *X, int threads);
/* prt_cpca_measure's figures from per-item squared residuals r2[i * stride]
 * and squared norms x2[i * stride], over the items with slot[i] >= 0 (all
 * when slot is NULL; the worst item then named by its slot). */
void prt_cpca_error_summary(const double *r2, const double *x2, size_t stride, uint32_t n, const int32_t *slot,
                            prt_cpca *c);

/* Compresses t's glossy matrices (if any) and, with p->diffuse, its
 * diffuse vectors: sets t->glossy_cpca / t->diffuse_cpca, replacing earlier
 * ones; the dense arrays stay (the writer stores the compressed form). A
 * transfer read compressed has no dense glossy: expand it first. */
bool prt_compress_transfer(prt_transfer *t, const prt_compress_params *p, prt_compress_stats *st,
                           prt_error *err);

/* The joint fit's diffuse weight for t's vertices (their materials in s):
 * the squared image error of a transfer error, for light of equal power in
 * every coefficient, is rho_d^2 |dT|^2 for the diffuse vector and
 * k_s^2 / (4 pi) sum_j f_l(j)^2 |dM_j|^2 for the glossy matrix's rows (f_l
 * the Phong lobe's zonal factors, the reflection direction taken as
 * uniform), so the diffuse part counts sqrt(sum rho_d^2 / sum k_s^2
 * mean_j f_l(j)^2 / (4 pi)) times a glossy value, summed over the glossy
 * vertices; rounded to a power of two (2^-20 .. 2^20), so that dividing
 * the fitted basis by it is exact. */
double prt_compress_joint_weight(const prt_scene *s, const prt_transfer *t);
/* p's joint settings for t: joint_weight from s, P 16 unless given
 * (PRT_COMPRESS_DEFAULT_JOINT_PCA); without glossy vertices, the diffuse
 * vectors compressed alone instead. */
void prt_compress_joint_params(const prt_scene *s, const prt_transfer *t, prt_compress_params *p);

/* Rebuilds t's dense glossy (and diffuse) arrays from its compressed
 * forms, which it drops: what a recompression starts from. */
bool prt_compress_expand(prt_transfer *t, prt_error *err);

#endif
