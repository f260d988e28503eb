/* A clustered-PCA compressed array of transfer items (Sloan, Hall, Hart and
 * Snyder, "Clustered Principal Components for Precomputed Radiance
 * Transfer", SIGGRAPH 2003), as the .prt file stores it and the renderer
 * relights it. Items are glossy matrices (dim = channels N^2 N^2, one item
 * per glossy slot) or diffuse vectors (dim = channels N^2, one per vertex),
 * each a row of dim floats in the layout of prt_transfer.
 *
 * Item i of cluster k = cluster[i] is approximated as
 *     x~_i = basis[k][0] + sum_p weights[i][p] basis[k][1 + p],
 * basis[k][0] the cluster's mean and basis[k][1..P] its first P principal
 * directions (orthonormal). src/compress computes it; this file only holds
 * and evaluates it. */
#ifndef PRT_PRTFILE_CPCA_H
#define PRT_PRTFILE_CPCA_H

#include <stdbool.h>
#include <stdint.h>

/* Most basis vectors per cluster the file and the renderer take. */
#define PRT_CPCA_MAX_PCA 64

typedef struct prt_cpca {
    uint32_t clusters;        /* K >= 1 */
    uint32_t pca;             /* P: 0 .. PRT_CPCA_MAX_PCA */
    uint32_t items;           /* glossy_count or vertex_count */
    uint32_t dim;             /* floats per item */
    uint32_t *cluster;        /* items: 0 .. K-1 */
    float *weights;           /* items * P, [i][p] */
    float *basis;             /* K * (P + 1) * dim, [k][0 mean | 1 + p][dim] */
    /* Measured when compressed, against the uncompressed items:
     * rel_error = sqrt(sum_i |x~_i - x_i|^2 / sum_i |x_i|^2) (Frobenius),
     * worst_error = max_i |x~_i - x_i| / max(|x_i|, RMS_j |x_j|) at item
     * worst_item (an item near zero judged by the others' scale). */
    float rel_error, worst_error;
    uint32_t worst_item;
} prt_cpca;

void prt_cpca_free(prt_cpca *c);
/* Frees *c's arrays and the struct itself, NULL-safe; sets *c = NULL. */
void prt_cpca_destroy(prt_cpca **c);
/* Allocates the arrays for (K, P, items, dim), zeroed; false when out of memory. */
bool prt_cpca_alloc(prt_cpca *c, uint32_t clusters, uint32_t pca, uint32_t items, uint32_t dim);
/* out (dim floats) = x~_item, summed in double. */
void prt_cpca_reconstruct(const prt_cpca *c, uint32_t item, float *out);
/* All items into out (items * dim floats). */
void prt_cpca_reconstruct_all(const prt_cpca *c, float *out);
/* Stored bytes with value_bytes per value (2 or 4): ids, weights, basis. */
uint64_t prt_cpca_bytes(const prt_cpca *c, uint32_t value_bytes);

#endif
