/* A cluster's mean and principal directions (cpca_basis.h): the top P
 * eigenpairs of the centred items' scatter matrix C = Xc^T Xc.
 *
 * Mostly by a restarted block Krylov iteration on C applied as
 * Xc^T (Xc V) (cpca_gemm.c, never forming C or the Gram matrix Xc Xc^T):
 * a block V of b = 2P (at least P + 4) orthonormal directions, warm-started
 * from the cluster's block of the previous CPCA iteration (the clusters
 * change by a few members per iteration, so its subspace is nearly right;
 * a fixed pseudo-random block the first time), is extended by C V, and the
 * Rayleigh-Ritz problem on span[V, C V] (at most 2b x 2b) goes to Eigen
 * (cpca_eigen.cpp); its top b Ritz vectors are the next V. Converged when every
 * wanted Ritz pair's residual |C v - theta v| is below RESIDUAL_TOL
 * theta_1: v is then within RESIDUAL_TOL theta_1 / gap of the exact
 * eigenvector, about the float rounding (6e-8) of the stored basis where the
 * gap is a tenth of theta_1 or more (tests/compress/test_cpca.c compares it
 * with the direct solver). A cycle costs one product with b columns,
 * 4 m dim b multiply-adds, against m^2 dim / 2 for a Gram matrix and
 * 4/3 m^3 more to tridiagonalise it, which was the compressor's main cost.
 * When it does not converge in MAX_CYCLES (or the direct solve is estimated
 * cheaper: small clusters), Eigen on the smaller of the Gram and scatter
 * matrices gives the pairs directly.
 *
 * A "step" (the CPCA iteration's intermediate bases, which only have to
 * lower its residual) is one product of subspace iteration with
 * Rayleigh-Ritz, in float: Y = C V (sgemm on the float centred members),
 * the Ritz pairs of span V for these members (V Y^T, b x b, Eigen) are the
 * step's basis, and the block advances to the orthonormalised Y Z (a power
 * step, so over the CPCA iterations it keeps converging while the members
 * change). Half the products of a two-cycle Krylov step [V, C V], at half
 * the float cost each: on the bunny (order 5, K 64, P 8) the iteration's
 * residuals stay within 0.1% of those of two-cycle double steps. Every
 * product of a step is in float (V Y^T, the Ritz rotation, one Cholesky QR
 * pass; only the b x b eigenproblem and factor are double): the written
 * bases are converged in double anyway, and double Rayleigh-Ritz with two
 * QR passes gave the same relative error to 6 digits on the teapot and the
 * default scene (order 5) at twice the fixed cost per cluster. The first
 * step of a cluster, from the pseudo-random block, takes COLD_PRODUCTS
 * products.
 *
 * Everything runs on the calling thread in a fixed order (cpca_gemm.h,
 * cpca_eigen.h: no BLAS, no LAPACK), so the result depends on the
 * cluster's members and its previous block alone, whatever the thread
 * count or the CPU. */
#include "compress/cpca_basis.h"
#include "compress/cpca_eigen.h"
#include "compress/cpca_gemm.h"
#include "compress/cpca_kernels.h"
#include "compress/cpca_work.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>


#define EXTRA_MIN 4        /* block directions beyond the wanted P: P, at least this */
#define MAX_CYCLES 60      /* Krylov cycles before falling back to the direct solver */
#define RESIDUAL_TOL 1e-7  /* converged: |C v - theta v| <= RESIDUAL_TOL theta_1 */
#define COLD_PRODUCTS 3    /* products of a step from no block (the first CPCA iteration) */
#define CYCLES_GUESS 6     /* cycles the direct-or-Krylov cost estimate assumes */
/* Eigen's all-pairs solve of an n x n matrix takes about as long as
 * EIGEN_COST n^3 multiply-adds of the products (measured: n = 256, 26 ms,
 * scalar, against ~10 G double multiply-adds/s of cpca_gemm.c) */
#define EIGEN_COST 16.0

/* Orthonormalises v (dim doubles) against the rows of done (float, k rows)
 * in double; false when nothing is left of it. */
static bool orthonormalise(double *v, const float *done, uint32_t k, uint32_t dim)
{
    double n0 = prt_cpca_dot_d(v, v, dim);
    if (!(n0 > 0))
        return false;
    for (int pass = 0; pass < 2; pass++) /* twice is enough (Kahan, Parlett) */
        for (uint32_t q = 0; q < k; q++) {
            const float *b = done + (size_t)q * dim;
            prt_cpca_sub_scaled_f(v, b, prt_cpca_dot_df(v, b, dim), dim);
        }
    double n = prt_cpca_dot_d(v, v, dim);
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
 * triangle used): values descending into w, vectors as columns of z
 * (n x want). */
static bool top_eigen(const double *a, uint32_t n, uint32_t want, double *w, double *z, prt_cpca_work *work)
{
    double *values = prt_cpca_work_take(work, sizeof(double) * n);
    double *vectors = prt_cpca_work_take(work, sizeof(double) * (size_t)n * n);
    bool ok = values && vectors && prt_cpca_symmetric_eigen(a, n, values, vectors);
    for (uint32_t j = 0; ok && j < want; j++) { /* ascending from the solver: the last want, reversed */
        w[j] = values[n - 1 - j];
        for (uint32_t r = 0; r < n; r++)
            z[(size_t)r * want + j] = vectors[(size_t)r * n + (n - 1 - j)];
    }
    return ok;
}

/* The direct solver: the top `want` eigenpairs from Eigen on the smaller
 * of the Gram (m x m) and scatter (dim x dim) matrices of the centred items
 * xc (m x dim): values descending into w, directions as rows of dirs
 * (want x dim, unit length). */
static bool direct_pairs(const double *xc, uint32_t m, uint32_t dim, uint32_t want, double *w, double *dirs,
                         prt_cpca_work *work)
{
    bool gram = m <= dim;
    uint32_t n = gram ? m : dim;
    double *a = prt_cpca_work_take(work, sizeof(double) * (size_t)n * n);
    double *z = prt_cpca_work_take(work, sizeof(double) * (size_t)n * want);
    bool ok = a && z;
    if (ok) {
        /* Gram: Xc Xc^T (m x m); scatter: Xc^T Xc (dim x dim); upper triangles. */
        if (gram) /* (the eigensolver reads the upper triangle) */
            prt_cpca_gemm_nt_upper_d(m, dim, xc, dim, a, n);
        else
            prt_cpca_gemm_tn_d(m, dim, dim, xc, dim, 1, xc, dim, a, n);
        ok = top_eigen(a, n, want, w, z, work);
    }
    if (ok && gram) /* v_j = Xc^T u_j / sqrt(lambda_j), every j in one product */
        prt_cpca_gemm_tn_d(m, want, dim, z, want, 1, xc, dim, dirs, dim);
    for (uint32_t j = 0; ok && j < want; j++) {
        double *v = dirs + (size_t)j * dim;
        if (gram) {
            double s = w[j] > 0 ? 1.0 / sqrt(w[j]) : 0.0;
            for (uint32_t e = 0; e < dim; e++)
                v[e] *= s;
        } else
            for (uint32_t e = 0; e < dim; e++)
                v[e] = z[(size_t)e * want + j];
    }
    return ok;
}

/* out (s x dim) = C in = Xc^T (Xc in^T) for s rows of dim doubles; tmp: m x s. */
static void apply_scatter(const double *xc, uint32_t m, uint32_t dim, const double *in, uint32_t s, double *out,
                          double *tmp)
{
    prt_cpca_gemm_nt_d(m, s, dim, xc, dim, in, dim, tmp, s);
    prt_cpca_gemm_tn_d(m, s, dim, tmp, s, 1, xc, dim, out, dim);
}

static double dot_d(const double *a, const double *b, uint32_t n)
{
    return prt_cpca_dot_d(a, b, n);
}

/* Rows from .. q-1 of Q (dim doubles each) orthonormalised against every
 * earlier row and each other (Gram-Schmidt twice); rows with nothing left
 * are dropped and later ones moved up. Returns the row count kept. */
static uint32_t orthonormalise_rows(double *Q, uint32_t from, uint32_t q, uint32_t dim)
{
    uint32_t kept = from;
    for (uint32_t r = from; r < q; r++) {
        double *v = Q + (size_t)kept * dim;
        if (r != kept)
            memcpy(v, Q + (size_t)r * dim, sizeof(double) * dim);
        double n0 = dot_d(v, v, dim);
        if (!(n0 > 0))
            continue;
        for (int pass = 0; pass < 2; pass++)
            for (uint32_t j = 0; j < kept; j++) {
                const double *u = Q + (size_t)j * dim;
                prt_cpca_sub_scaled(v, u, dot_d(v, u, dim), dim);
            }
        double n = dot_d(v, v, dim);
        if (!(n > 1e-20 * n0))
            continue;
        double s = 1.0 / sqrt(n);
        for (uint32_t e = 0; e < dim; e++)
            v[e] *= s;
        kept++;
    }
    return kept;
}

/* A fixed pseudo-random start row (splitmix64 of row and element). */
static void random_row(double *v, uint32_t row, uint32_t dim)
{
    for (uint32_t e = 0; e < dim; e++) {
        uint64_t z = ((uint64_t)row << 32 | e) + 0x9e3779b97f4a7c15ull;
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        z ^= z >> 31;
        v[e] = (double)(z >> 11) * 0x1p-52 - 1.0;
    }
}

/* The Rayleigh-Ritz step's small eigenproblem: T (q x q, from a product
 * that is symmetric only up to rounding) symmetrised, then all its pairs
 * (ascending; vectors as the columns of Z). */
static bool ritz_pairs(double *T, uint32_t q, double *theta, double *Z)
{
    for (uint32_t r = 0; r < q; r++)
        for (uint32_t c = r + 1; c < q; c++)
            T[(size_t)r * q + c] = T[(size_t)c * q + r] = 0.5 * (T[(size_t)r * q + c] + T[(size_t)c * q + r]);
    return prt_cpca_symmetric_eigen(T, q, theta, Z);
}

/* The Krylov iteration (file comment): the top `want` pairs into w and the
 * rows of dirs, starting from the rows of start (start_rows x dim floats;
 * zero rows: none), where the b converged Ritz vectors go when start_rows
 * >= b (the next call's warm start). False when it did not converge (or out
 * of memory). */
static bool krylov_pairs(const double *xc, uint32_t m, uint32_t dim, uint32_t want, uint32_t b, float *start,
                         uint32_t start_rows, double *w, double *dirs, prt_cpca_work *work)
{
    uint32_t q2 = 2 * b;
    double *Q = prt_cpca_work_take(work, sizeof(double) * (size_t)q2 * dim);
    double *CQ = prt_cpca_work_take(work, sizeof(double) * (size_t)q2 * dim);
    double *V = prt_cpca_work_take(work, sizeof(double) * (size_t)b * dim);
    double *CV = prt_cpca_work_take(work, sizeof(double) * (size_t)b * dim);
    double *tmp = prt_cpca_work_take(work, sizeof(double) * (size_t)m * q2);
    double *T = prt_cpca_work_take(work, sizeof(double) * (size_t)q2 * q2);
    double *Z = prt_cpca_work_take(work, sizeof(double) * (size_t)q2 * q2);
    double *theta = prt_cpca_work_take(work, sizeof(double) * q2);
    double *Zt = prt_cpca_work_take(work, sizeof(double) * (size_t)b * q2);
    bool ok = Q && CQ && V && CV && tmp && T && Z && theta && Zt, converged = false;
    uint32_t q = 0, known = 0; /* rows of Q; of them, the first `known` have CQ */
    if (ok) {
        for (uint32_t j = 0; j < b; j++) {
            double *v = Q + (size_t)j * dim;
            bool have = false;
            for (uint32_t e = 0; j < start_rows && e < dim; e++)
                have |= start[(size_t)j * dim + e] != 0;
            if (have)
                for (uint32_t e = 0; e < dim; e++)
                    v[e] = start[(size_t)j * dim + e];
            else
                random_row(v, j, dim);
        }
        q = orthonormalise_rows(Q, 0, b, dim);
    }
    for (int cycle = 0; ok && q > 0 && cycle < MAX_CYCLES; cycle++) {
        apply_scatter(xc, m, dim, Q + (size_t)known * dim, q - known, CQ + (size_t)known * dim, tmp);
        /* Rayleigh-Ritz: T = Q C Q^T, symmetrised. */
        prt_cpca_gemm_nt_d(q, q, dim, Q, dim, CQ, dim, T, q);
        if (!ritz_pairs(T, q, theta, Z)) {
            ok = false;
            break;
        }
        uint32_t nb = q < b ? q : b; /* top nb Ritz vectors (ascending from the solver) */
        for (uint32_t j = 0; j < nb; j++)
            for (uint32_t r = 0; r < q; r++)
                Zt[(size_t)j * q + r] = Z[(size_t)r * q + (q - 1 - j)];
        prt_cpca_gemm_tn_d(q, nb, dim, Zt, 1, q, Q, dim, V, dim);
        prt_cpca_gemm_tn_d(q, nb, dim, Zt, 1, q, CQ, dim, CV, dim);
        double top = theta[q - 1], worst = 0;
        for (uint32_t j = 0; j < want && j < nb; j++) {
            double t = theta[q - 1 - j], r2 = 0;
            if (!(t > 1e-13 * top))
                break; /* no variance left: these directions stay zero */
            for (uint32_t e = 0; e < dim; e++) {
                double d = CV[(size_t)j * dim + e] - t * V[(size_t)j * dim + e];
                r2 += d * d;
            }
            worst = fmax(worst, sqrt(r2));
        }
        if (!(top > 0) || worst <= RESIDUAL_TOL * top || nb < want) {
            converged = top > 0 || nb >= want;
            for (uint32_t j = 0; converged && start_rows >= b && j < b; j++)
                for (uint32_t e = 0; e < dim; e++)
                    start[(size_t)j * dim + e] = j < nb ? (float)V[(size_t)j * dim + e] : 0.0f;
            for (uint32_t j = 0; j < want; j++) {
                w[j] = j < nb ? theta[q - 1 - j] : 0;
                if (j < nb)
                    memcpy(dirs + (size_t)j * dim, V + (size_t)j * dim, sizeof(double) * dim);
                else
                    memset(dirs + (size_t)j * dim, 0, sizeof(double) * dim);
            }
            break;
        }
        /* Next space: [V; C V], C V's rows orthonormalised against V. */
        memcpy(Q, V, sizeof(double) * (size_t)nb * dim);
        memcpy(CQ, CV, sizeof(double) * (size_t)nb * dim);
        memcpy(Q + (size_t)nb * dim, CV, sizeof(double) * (size_t)nb * dim);
        known = nb;
        q = orthonormalise_rows(Q, nb, 2 * nb, dim);
    }
    return ok && converged;
}

/* Rows of Q (q x dim floats) orthonormalised into out, keeping the span of
 * every leading subset: one Cholesky QR pass in float products, Q Q^T =
 * D^-1 U^T U D^-1 (D the rows' inverse norms, so that U factors a matrix of
 * unit diagonal), out = W Q with W = U^-T D, the q x q factor in double.
 * One pass leaves the rows orthonormal to about cond^2 of the float
 * rounding, cond that of the unit-length rows: near 1 for a step's rows (C
 * applied to Ritz vectors, nearly orthogonal), and a step only needs a
 * block close to orthonormal (the next one's Rayleigh-Ritz and the written
 * bases are orthonormalised again in double). False where a pivot falls
 * below PIVOT_MIN (rank nearly lost; the caller falls back to Gram-Schmidt
 * in double). Gf, Wf: q x q floats; G, L: q x q doubles; inv: q doubles. */
#define PIVOT_MIN 1e-6 /* U_jj^2 of the unit-diagonal factor: 1e-3 of a row left, well above float noise */
static bool cholesky_qr_f(const float *Q, uint32_t q, uint32_t dim, float *out, float *Gf, double *G, double *L,
                          double *inv, float *Wf)
{
    prt_cpca_gemm_nt_upper_f(q, dim, Q, dim, Gf, q);
    for (uint32_t j = 0; j < q; j++) {
        double n = Gf[(size_t)j * q + j];
        if (!(n > 0))
            return false;
        inv[j] = 1.0 / sqrt(n);
    }
    for (uint32_t j = 0; j < q; j++) { /* G <- U of D G D, upper (rows i < j of U done) */
        double d = 1.0;
        for (uint32_t i = 0; i < j; i++)
            d -= G[(size_t)i * q + j] * G[(size_t)i * q + j];
        if (!(d > PIVOT_MIN))
            return false;
        double u = sqrt(d);
        G[(size_t)j * q + j] = u;
        for (uint32_t l = j + 1; l < q; l++) {
            double v = Gf[(size_t)j * q + l] * inv[j] * inv[l];
            for (uint32_t i = 0; i < j; i++)
                v -= G[(size_t)i * q + j] * G[(size_t)i * q + l];
            G[(size_t)j * q + l] = v / u;
        }
    }
    /* L = U^-T (lower triangular, forward substitution on the identity), W = L D. */
    for (uint32_t j = 0; j < q; j++)
        for (uint32_t c = 0; c < q; c++) {
            double v = 0;
            if (c <= j) {
                v = c == j ? 1.0 : 0.0;
                for (uint32_t i = c; i < j; i++)
                    v -= G[(size_t)i * q + j] * L[(size_t)i * q + c];
                v /= G[(size_t)j * q + j];
            }
            L[(size_t)j * q + c] = v;
            Wf[(size_t)j * q + c] = (float)(v * inv[c]);
        }
    prt_cpca_gemm_tn_f(q, q, dim, Wf, 1, q, Q, dim, out, dim);
    return true;
}

/* A step (file comment): subspace iteration with Rayleigh-Ritz on the
 * float centred items xc (m x dim), in float products. Each product Y = C V
 * (two sgemm, b columns) gives the Ritz pairs of span V for these members
 * (T = V Y^T, b x b, by Eigen in double), and V advances to the
 * orthonormalised Y Z, one power step: the next call starts there. The
 * last product's top `want` Ritz pairs go to w and dirs. V starts from
 * block (orthonormal rows left by the last call; fixed pseudo-random rows
 * when cold); block gets the advanced V. */
static bool step_pairs(const float *xc, uint32_t m, uint32_t dim, uint32_t want, uint32_t b, float *block,
                       bool cold, int products, double *w, double *dirs, prt_cpca_work *work)
{
    size_t bd = (size_t)b * dim;
    float *V = prt_cpca_work_take(work, sizeof(float) * bd), *Y = prt_cpca_work_take(work, sizeof(float) * bd);
    float *tmp = prt_cpca_work_take(work, sizeof(float) * (size_t)m * b);
    float *Qf = prt_cpca_work_take(work, sizeof(float) * bd), *dirf = prt_cpca_work_take(work, sizeof(float) * bd);
    float *Tf = prt_cpca_work_take(work, sizeof(float) * (size_t)b * b);
    float *Ztf = prt_cpca_work_take(work, sizeof(float) * (size_t)b * b);
    double *Q = prt_cpca_work_take(work, sizeof(double) * bd);
    double *T = prt_cpca_work_take(work, sizeof(double) * (size_t)b * b);
    double *Z = prt_cpca_work_take(work, sizeof(double) * (size_t)b * b);
    double *theta = prt_cpca_work_take(work, sizeof(double) * b);
    bool ok = V && Y && tmp && Qf && dirf && Tf && Ztf && Q && T && Z && theta;
    if (ok && cold) {
        for (uint32_t j = 0; j < b; j++)
            random_row(Q + (size_t)j * dim, j, dim);
        ok = orthonormalise_rows(Q, 0, b, dim) == b;
        for (size_t e = 0; ok && e < bd; e++)
            V[e] = (float)Q[e];
    } else if (ok)
        memcpy(V, block, sizeof(float) * bd);
    for (int s = 0; ok && s < products; s++) {
        prt_cpca_gemm_nt_f(m, b, dim, xc, dim, V, dim, tmp, b);
        prt_cpca_gemm_tn_f(m, b, dim, tmp, b, 1, xc, dim, Y, dim);
        prt_cpca_gemm_nt_f(b, b, dim, V, dim, Y, dim, Tf, b);
        for (size_t e = 0; e < (size_t)b * b; e++)
            T[e] = Tf[e];
        if (!ritz_pairs(T, b, theta, Z)) {
            ok = false;
            break;
        }
        for (uint32_t j = 0; j < b; j++) /* Ritz coefficients as rows, largest first */
            for (uint32_t r = 0; r < b; r++)
                Ztf[(size_t)j * b + r] = (float)Z[(size_t)r * b + (b - 1 - j)];
        if (s + 1 == products) {
            prt_cpca_gemm_tn_f(b, want, dim, Ztf, 1, b, V, dim, dirf, dim);
            for (size_t e = 0; e < (size_t)want * dim; e++)
                dirs[e] = dirf[e];
            for (uint32_t j = 0; j < want; j++)
                w[j] = theta[b - 1 - j];
        }
        prt_cpca_gemm_tn_f(b, b, dim, Ztf, 1, b, Y, dim, Qf, dim);
        if (!cholesky_qr_f(Qf, b, dim, V, Tf, T, Z, theta, Ztf)) {
            /* rank (nearly) lost: Gram-Schmidt in double, fresh directions for what is gone */
            for (size_t e = 0; e < bd; e++)
                Q[e] = Qf[e];
            uint32_t q = orthonormalise_rows(Q, 0, b, dim);
            for (uint32_t j = q; j < b && q == j; j++) {
                random_row(Q + (size_t)j * dim, j, dim);
                q = orthonormalise_rows(Q, j, j + 1, dim);
            }
            ok = q == b;
            for (size_t e = 0; ok && e < bd; e++)
                V[e] = (float)Q[e];
        }
    }
    if (ok)
        memcpy(block, V, sizeof(float) * bd);
    return ok;
}

/* Everything from work, which it resets first. */
static bool cluster_basis(const float *X, uint32_t dim, const uint32_t *idx, uint32_t m, uint32_t pca, float *mean,
                          float *basis, float *block, bool step, bool direct, prt_cpca_work *work)
{
    prt_cpca_work_reset(work);
    /* Warm start: the block of the previous call, or the previous basis. */
    uint32_t start_rows = block ? prt_cpca_block_rows(pca) : pca;
    float *start = block ? block : prt_cpca_work_take(work, sizeof(float) * pca * (size_t)dim);
    double *acc = prt_cpca_work_take(work, sizeof(double) * dim);
    if (!start || !acc)
        return false;
    if (!block)
        memcpy(start, basis, sizeof(float) * pca * (size_t)dim);
    memset(basis, 0, sizeof(float) * pca * (size_t)dim);
    memset(acc, 0, sizeof(double) * dim);
    for (uint32_t a = 0; a < m; a++)
        prt_cpca_accumulate(acc, X + (size_t)idx[a] * dim, dim);
    for (uint32_t e = 0; e < dim; e++)
        mean[e] = m ? (float)(acc[e] / m) : 0.0f;
    if (pca == 0 || m < 2)
        return true;

    uint32_t n = m <= dim ? m : dim, want = pca < n ? pca : n;
    uint32_t b = prt_cpca_block_rows(want) < n ? prt_cpca_block_rows(want) : n;
    /* The Krylov iteration only where it is cheaper than the direct solve
     * (the Gram or scatter product n^2 max(m, dim), the eigensolver's
     * EIGEN_COST n^3). */
    bool cold = true; /* the block has no rows yet */
    for (size_t e = 0; step && block && cold && e < (size_t)start_rows * dim; e++)
        cold = start[e] == 0;
    /* A step's products (two sgemm of b columns each) against a converged
     * solve's CYCLES_GUESS cycles. */
    double krylov_cost = step && block ? (cold ? COLD_PRODUCTS : 1) * 2.0 * m * dim * b
                                       : (double)CYCLES_GUESS * 4 * m * dim * b,
           direct_cost = (double)n * n * (m > dim ? m : dim) + EIGEN_COST * (double)n * n * n;
    if (b >= n || krylov_cost >= direct_cost)
        direct = true;
    /* A step from a block: float centred items; otherwise double. */
    bool stepping = step && block && !direct;
    double *xc = stepping ? NULL : prt_cpca_work_take(work, sizeof(double) * (size_t)m * dim); /* centred, [a][e] */
    float *xcf = stepping ? prt_cpca_work_take(work, sizeof(float) * (size_t)m * dim) : NULL;
    double *w = prt_cpca_work_take(work, sizeof(double) * want);
    double *dirs = prt_cpca_work_take(work, sizeof(double) * (size_t)want * dim);
    bool ok = (xc || xcf) && w && dirs;
    if (ok) {
        double trace = 0;
        for (uint32_t r = 0; r < m; r++) {
            const float *x = X + (size_t)idx[r] * dim;
            trace += prt_cpca_centre(x, mean, dim, xcf ? xcf + (size_t)r * dim : NULL, xc ? xc + (size_t)r * dim : NULL);
        }
        if (!(trace > 0))
            want = 0;
        else if (stepping) {
            ok = step_pairs(xcf, m, dim, want, b, start, cold, cold ? COLD_PRODUCTS : 1, w, dirs, work);
        } else if (direct || !krylov_pairs(xc, m, dim, want, b, start, start_rows, w, dirs, work))
            ok = direct_pairs(xc, m, dim, want, w, dirs, work);
        uint32_t kept = 0;
        for (uint32_t j = 0; ok && j < want; j++) {
            /* Directions of no variance (rounding noise) stay zero. */
            if (!(w[j] > 1e-13 * trace))
                break;
            double *v = dirs + (size_t)j * dim;
            if (!orthonormalise(v, basis, kept, dim))
                break;
            for (uint32_t e = 0; e < dim; e++)
                basis[(size_t)kept * dim + e] = (float)v[e];
            kept++;
        }
    }
    return ok;
}

uint32_t prt_cpca_block_rows(uint32_t pca)
{
    return pca + (pca > EXTRA_MIN ? pca : EXTRA_MIN);
}

bool prt_cpca_cluster_basis(const float *X, uint32_t dim, const uint32_t *idx, uint32_t m, uint32_t pca,
                            float *mean, float *basis, float *block, bool step, prt_cpca_work *work)
{
    prt_cpca_work own = {0};
    bool ok = cluster_basis(X, dim, idx, m, pca, mean, basis, block, step, false, work ? work : &own);
    prt_cpca_work_free(&own);
    return ok;
}

bool prt_cpca_cluster_basis_direct(const float *X, uint32_t dim, const uint32_t *idx, uint32_t m, uint32_t pca,
                                   float *mean, float *basis)
{
    prt_cpca_work own = {0};
    bool ok = cluster_basis(X, dim, idx, m, pca, mean, basis, NULL, false, true, &own);
    prt_cpca_work_free(&own);
    return ok;
}
