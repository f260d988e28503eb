/* prt_cpca: allocation and reconstruction (see cpca.h). */
#include "prtfile/cpca.h"

#include <stdlib.h>
#include <string.h>

void prt_cpca_free(prt_cpca *c)
{
    if (!c)
        return;
    free(c->cluster);
    free(c->weights);
    free(c->basis);
    memset(c, 0, sizeof *c);
}

void prt_cpca_destroy(prt_cpca **c)
{
    if (!c || !*c)
        return;
    prt_cpca_free(*c);
    free(*c);
    *c = NULL;
}

bool prt_cpca_alloc(prt_cpca *c, uint32_t clusters, uint32_t pca, uint32_t items, uint32_t dim)
{
    memset(c, 0, sizeof *c);
    c->clusters = clusters;
    c->pca = pca;
    c->items = items;
    c->dim = dim;
    size_t nb = (size_t)clusters * (pca + 1) * dim, nw = (size_t)items * pca;
    c->cluster = calloc((size_t)items + 1, sizeof *c->cluster);
    c->weights = calloc(nw + 1, sizeof *c->weights);
    c->basis = calloc(nb + 1, sizeof *c->basis);
    if (!c->cluster || !c->weights || !c->basis) {
        prt_cpca_free(c);
        return false;
    }
    return true;
}

void prt_cpca_reconstruct(const prt_cpca *c, uint32_t item, float *out)
{
    const float *b = c->basis + (size_t)c->cluster[item] * (c->pca + 1) * c->dim;
    const float *w = c->weights + (size_t)item * c->pca;
    for (uint32_t e = 0; e < c->dim; e++) {
        double s = b[e];
        for (uint32_t p = 0; p < c->pca; p++)
            s += (double)w[p] * b[(size_t)(p + 1) * c->dim + e];
        out[e] = (float)s;
    }
}

void prt_cpca_reconstruct_all(const prt_cpca *c, float *out)
{
    for (uint32_t i = 0; i < c->items; i++)
        prt_cpca_reconstruct(c, i, out + (size_t)i * c->dim);
}

uint64_t prt_cpca_bytes(const prt_cpca *c, uint32_t value_bytes)
{
    return 4ull * c->items + (uint64_t)value_bytes * c->items * c->pca +
           (uint64_t)value_bytes * c->clusters * (c->pca + 1) * c->dim;
}
