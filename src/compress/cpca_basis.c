/* A cluster's mean and principal directions (cpca_basis.h). The
 * eigenproblem goes to LAPACK's dsyevr (through LAPACKE, OpenBLAS's LAPACK
 * on Debian), which computes only the wanted top eigenpairs: a well-tested
 * solver instead of a hand-written one. The symmetric matrix is the smaller
 * of the two with the same non-zero spectrum: the m x m Gram matrix of the
 * centred items when the cluster has fewer items than dimensions (its
 * eigenvectors u give directions Xc^T u / sqrt(lambda)), else the dim x dim
 * scatter matrix. Both come from BLAS dsyrk on the centred items in item
 * order, on the calling thread (OpenBLAS held to one thread), so LAPACK sees
 * the same matrix whatever the thread count. */
#include "compress/cpca_basis.h"

#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cblas.h>


void prt_cpca_blas_single_thread(void)
{
    openblas_set_num_threads(1);
}

/* Orthonormalises v (dim doubles) against the rows of done (float, k rows)
 * in double; false when nothing is left of it. */
static bool orthonormalise(double *v, const float *done, uint32_t k, uint32_t dim)
{
    double n0 = 0;
    for (uint32_t e = 0; e < dim; e++)
        n0 += v[e] * v[e];
    if (!(n0 > 0))
        return false;
    for (int pass = 0; pass < 2; pass++) /* twice is enough (Kahan, Parlett) */
        for (uint32_t q = 0; q < k; q++) {
            const float *b = done + (size_t)q * dim;
            double d = 0;
            for (uint32_t e = 0; e < dim; e++)
                d += v[e] * b[e];
            for (uint32_t e = 0; e < dim; e++)
                v[e] -= d * b[e];
        }
    double n = 0;
    for (uint32_t e = 0; e < dim; e++)
        n += v[e] * v[e];
    if (!(n > 1e-12 * n0))
        return false;
    /* Sign: the largest component (first of equals) positive, so the basis
     * does not depend on the solver's sign choice. */
    uint32_t big = 0;
    for (uint32_t e = 1; e < dim; e++)
        if (fabs(v[e]) > fabs(v[big]))
            big = e;
    double s = (v[big] < 0 ? -1.0 : 1.0) / sqrt(n);
    for (uint32_t e = 0; e < dim; e++)
        v[e] *= s;
    return true;
}

/* The top `want` eigenpairs of the symmetric n x n matrix a (row major, upper
 * triangle used, destroyed): values descending into w, vectors as columns
 * of z (n x want). */
static bool top_eigen(double *a, uint32_t n, uint32_t want, double *w, double *z)
{
    lapack_int found = 0;
    lapack_int *support = malloc(sizeof *support * 2 * (size_t)n);
    double *wa = malloc(sizeof *wa * n);
    if (!support || !wa) {
        free(support);
        free(wa);
        return false;
    }
    lapack_int info = LAPACKE_dsyevr(LAPACK_ROW_MAJOR, 'V', 'I', 'U', (lapack_int)n, a, (lapack_int)n, 0.0, 0.0,
                                     (lapack_int)(n - want + 1), (lapack_int)n, 0.0, &found, wa, z,
                                     (lapack_int)want, support);
    bool ok = info == 0 && found == (lapack_int)want;
    /* dsyevr returns them ascending: reverse values and columns. */
    for (uint32_t j = 0; ok && j < want; j++)
        w[j] = wa[want - 1 - j];
    for (uint32_t r = 0; ok && r < n; r++)
        for (uint32_t j = 0; j < want / 2; j++) {
            double t = z[(size_t)r * want + j];
            z[(size_t)r * want + j] = z[(size_t)r * want + want - 1 - j];
            z[(size_t)r * want + want - 1 - j] = t;
        }
    free(support);
    free(wa);
    return ok;
}

bool prt_cpca_cluster_basis(const float *X, uint32_t dim, const uint32_t *idx, uint32_t m, uint32_t pca,
                            float *mean, float *basis)
{
    memset(basis, 0, sizeof(float) * pca * (size_t)dim);
    double *acc = calloc(dim, sizeof *acc);
    if (!acc)
        return false;
    for (uint32_t a = 0; a < m; a++) {
        const float *x = X + (size_t)idx[a] * dim;
        for (uint32_t e = 0; e < dim; e++)
            acc[e] += x[e];
    }
    for (uint32_t e = 0; e < dim; e++)
        mean[e] = m ? (float)(acc[e] / m) : 0.0f;
    free(acc);
    if (pca == 0 || m < 2)
        return true;

    bool gram = m <= dim;
    uint32_t n = gram ? m : dim, want = pca < n ? pca : n;
    double *xc = malloc(sizeof(double) * (size_t)m * dim); /* centred items, [a][e] */
    double *a = malloc(sizeof(double) * (size_t)n * n), *z = malloc(sizeof(double) * (size_t)n * want);
    double *w = malloc(sizeof(double) * want), *v = malloc(sizeof(double) * dim);
    bool ok = xc && a && z && w && v;
    if (ok) {
        for (uint32_t r = 0; r < m; r++) {
            const float *x = X + (size_t)idx[r] * dim;
            for (uint32_t e = 0; e < dim; e++)
                xc[(size_t)r * dim + e] = (double)x[e] - (double)mean[e];
        }
        /* Gram: Xc Xc^T (m x m); scatter: Xc^T Xc (dim x dim); upper triangles. */
        cblas_dsyrk(CblasRowMajor, CblasUpper, gram ? CblasNoTrans : CblasTrans, (int)n, gram ? (int)dim : (int)m,
                    1.0, xc, (int)dim, 0.0, a, (int)n);
        double trace = 0;
        for (uint32_t r = 0; r < n; r++)
            trace += a[(size_t)r * n + r];
        ok = trace > 0 ? top_eigen(a, n, want, w, z) : (want = 0, true);
        uint32_t kept = 0;
        for (uint32_t j = 0; ok && j < want; j++) {
            /* Directions of no variance (rounding noise) stay zero. */
            if (!(w[j] > 1e-13 * trace))
                break;
            if (gram) /* v = Xc^T u / sqrt(lambda) */
                cblas_dgemv(CblasRowMajor, CblasTrans, (int)m, (int)dim, 1.0 / sqrt(w[j]), xc, (int)dim, z + j,
                            (int)want, 0.0, v, 1);
            else
                for (uint32_t e = 0; e < dim; e++)
                    v[e] = z[(size_t)e * want + j];
            if (!orthonormalise(v, basis, kept, dim))
                break;
            for (uint32_t e = 0; e < dim; e++)
                basis[(size_t)kept * dim + e] = (float)v[e];
            kept++;
        }
    }
    free(xc);
    free(a);
    free(z);
    free(w);
    free(v);
    return ok;
}
