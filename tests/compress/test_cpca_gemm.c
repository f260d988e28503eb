/* The CPCA fit's fixed-order kernels (src/compress/cpca_gemm.c) and its
 * eigensolver adapter (cpca_eigen.cpp), the parts that make prt compress's
 * output independent of the CPU:
 *   - every product, and every inner product and row operation of
 *     cpca_kernels.c, is bit-identical between the kernels picked at load
 *     time (GCC target clones: AVX2 on a CPU that has it) and the same file
 *     built without clones (baseline SSE2 code, linked here as baseline_*):
 *     the vector width does not change a sum (on a CPU without AVX2 both
 *     are the baseline code and this check cannot fail there);
 *   - the product of chosen rows gives the full product's values on those
 *     rows and leaves the others alone (the bounded assignment computes
 *     each cluster for the items that may prefer it);
 *   - the upper-triangle product A A^T gives the full product's values on
 *     and above the diagonal (the factorisations read those alone);
 *   - every element is bit-identical to the same product computed alone
 *     (1 x 1): the tiling, the matrix size and a row's position in it do
 *     not change it (this is what keeps the bounded assignment, which
 *     computes a varying set of clusters per chunk, equal to the full one);
 *   - each element is within the worst-case rounding bound of its
 *     summation order from a long-double reference: a dot product of k
 *     terms kept in L lanes (k / L + 1 terms each, then a tree of log2 L
 *     levels) and a column sum of r rows in order, each term a rounded
 *     product, are within (terms + levels + 1) u sum |a_i b_i| of the exact
 *     value to first order (Higham, Accuracy and Stability, 3.1), u = 2^-24
 *     (float) or 2^-53 (double); the reference's own error (long double,
 *     u = 2^-64) is far below;
 *   - the eigensolver's pairs of random symmetric matrices: ascending,
 *     orthonormal, and with residuals |A v - l v| <= n^2 u |A|_F, u = 2^-53:
 *     Householder tridiagonalisation and implicit QR are backward stable
 *     with an error of a modest polynomial in n times u |A| (Golub and Van
 *     Loan 8.3); n^2 is the classical worst-case growth. A wrong pair gives
 *     residuals of order |A|. */
#include "test.h"

#include <stdint.h>

#include "compress/cpca_eigen.h"
#include "compress/cpca_gemm.h"
#include "compress/cpca_kernels.h"

/* the same kernels without target clones (tests/compress/meson.build) */
void baseline_gemm_nt_f(uint32_t m, uint32_t n, uint32_t k, const float *A, size_t lda, const float *B, size_t ldb,
                        float *C, size_t ldc);
void baseline_gemm_nt_d(uint32_t m, uint32_t n, uint32_t k, const double *A, size_t lda, const double *B,
                        size_t ldb, double *C, size_t ldc);
void baseline_gemm_tn_f(uint32_t rows, uint32_t n, uint32_t k, const float *A, size_t a_row, size_t a_col,
                        const float *B, size_t ldb, float *C, size_t ldc);
void baseline_gemm_tn_d(uint32_t rows, uint32_t n, uint32_t k, const double *A, size_t a_row, size_t a_col,
                        const double *B, size_t ldb, double *C, size_t ldc);

void baseline_gemm_nt_upper_f(uint32_t m, uint32_t k, const float *A, size_t lda, float *C, size_t ldc);
void baseline_gemm_nt_upper_d(uint32_t m, uint32_t k, const double *A, size_t lda, double *C, size_t ldc);
void baseline_gemm_nt_rows_f(uint32_t m, uint32_t n, uint32_t k, const uint32_t *rows, const float *A, size_t lda,
                             const float *B, size_t ldb, float *C, size_t ldc);
double baseline_dot(const float *a, const float *b, size_t n);
double baseline_dot_d(const double *a, const double *b, size_t n);
double baseline_dot_df(const double *a, const float *b, size_t n);
double baseline_dist2(const float *a, const float *b, size_t n);
void baseline_accumulate(double *acc, const float *x, size_t n);
double baseline_centre(const float *x, const float *mean, size_t n, float *out_f, double *out_d);
void baseline_sub_scaled(double *y, const double *x, double c, size_t n);
void baseline_sub_scaled_f(double *y, const float *x, double c, size_t n);
void baseline_divide(double *y, double d, size_t n);

static uint32_t rng_state = 2024;

static double rnd(void) /* uniform in [-1, 1) */
{
    rng_state = rng_state * 1664525u + 1013904223u;
    return (double)(rng_state >> 8) / 8388608.0 - 1.0;
}

static double log2_lanes(int lanes)
{
    return lanes == 8 ? 3 : 2;
}

static void check_float(uint32_t m, uint32_t n, uint32_t k)
{
    float *A = malloc(sizeof(float) * m * k), *B = malloc(sizeof(float) * n * k);
    float *C = malloc(sizeof(float) * m * n), *D = malloc(sizeof(float) * m * n);
    float *At = malloc(sizeof(float) * m * n), *Bt = malloc(sizeof(float) * m * k);
    float *E = malloc(sizeof(float) * n * k), *F = malloc(sizeof(float) * n * k);
    for (size_t e = 0; e < (size_t)m * k; e++)
        A[e] = (float)rnd(), Bt[e] = (float)rnd();
    for (size_t e = 0; e < (size_t)n * k; e++)
        B[e] = (float)rnd();
    for (size_t e = 0; e < (size_t)m * n; e++)
        At[e] = (float)rnd();
    prt_cpca_gemm_nt_f(m, n, k, A, k, B, k, C, n);
    baseline_gemm_nt_f(m, n, k, A, k, B, k, D, n);
    CHECK(memcmp(C, D, sizeof(float) * m * n) == 0, "nt float %ux%ux%u: clones differ from the baseline", m, n, k);
    int alone_same = 1, within = 1;
    double worst = 0;
    for (uint32_t i = 0; i < m; i++)
        for (uint32_t j = 0; j < n; j++) {
            float one;
            prt_cpca_gemm_nt_f(1, 1, k, A + (size_t)i * k, k, B + (size_t)j * k, k, &one, 1);
            alone_same &= memcmp(&one, &C[(size_t)i * n + j], sizeof one) == 0;
            long double ref = 0, mag = 0;
            for (uint32_t e = 0; e < k; e++) {
                ref += (long double)A[(size_t)i * k + e] * B[(size_t)j * k + e];
                mag += fabsl((long double)A[(size_t)i * k + e] * B[(size_t)j * k + e]);
            }
            double bound = ((k + 7) / 8 + log2_lanes(8) + 1) * 0x1p-24 * (double)mag;
            double d = fabs((double)(C[(size_t)i * n + j] - ref));
            within &= d <= bound;
            worst = fmax(worst, d / bound);
        }
    CHECK(alone_same, "nt float %ux%ux%u: an element differs from the same product alone", m, n, k);
    CHECK(within, "nt float %ux%ux%u: beyond the rounding bound (worst %.3g of it)", m, n, k, worst);
    /* tn: E[j][e] = sum_r At[r][j] Bt[r][e] */
    prt_cpca_gemm_tn_f(m, n, k, At, n, 1, Bt, k, E, k);
    baseline_gemm_tn_f(m, n, k, At, n, 1, Bt, k, F, k);
    CHECK(memcmp(E, F, sizeof(float) * n * k) == 0, "tn float %ux%ux%u: clones differ from the baseline", m, n, k);
    alone_same = within = 1;
    worst = 0;
    for (uint32_t j = 0; j < n; j++)
        for (uint32_t e = 0; e < k; e++) {
            float one;
            prt_cpca_gemm_tn_f(m, 1, 1, At + j, n, 1, Bt + e, k, &one, 1);
            alone_same &= memcmp(&one, &E[(size_t)j * k + e], sizeof one) == 0;
            long double ref = 0, mag = 0;
            for (uint32_t r = 0; r < m; r++) {
                ref += (long double)At[(size_t)r * n + j] * Bt[(size_t)r * k + e];
                mag += fabsl((long double)At[(size_t)r * n + j] * Bt[(size_t)r * k + e]);
            }
            double bound = (m + 1) * 0x1p-24 * (double)mag, d = fabs((double)(E[(size_t)j * k + e] - ref));
            within &= d <= bound;
            worst = fmax(worst, d / bound);
        }
    CHECK(alone_same, "tn float %ux%ux%u: an element differs from the same sum alone", m, n, k);
    CHECK(within, "tn float %ux%ux%u: beyond the rounding bound (worst %.3g of it)", m, n, k, worst);
    /* A B (a_row 1, a_col lda) is A^T B of the transpose */
    float *Att = malloc(sizeof(float) * m * n);
    for (uint32_t r = 0; r < m; r++)
        for (uint32_t j = 0; j < n; j++)
            Att[(size_t)j * m + r] = At[(size_t)r * n + j];
    prt_cpca_gemm_tn_f(m, n, k, Att, 1, m, Bt, k, F, k);
    CHECK(memcmp(E, F, sizeof(float) * n * k) == 0, "tn float %ux%ux%u: A B differs from (A^T)^T B", m, n, k);
    free(Att);
    free(A);
    free(B);
    free(C);
    free(D);
    free(At);
    free(Bt);
    free(E);
    free(F);
}

static void check_double(uint32_t m, uint32_t n, uint32_t k)
{
    double *A = malloc(sizeof(double) * m * k), *B = malloc(sizeof(double) * n * k);
    double *C = malloc(sizeof(double) * m * n), *D = malloc(sizeof(double) * m * n);
    double *At = malloc(sizeof(double) * m * n), *Bt = malloc(sizeof(double) * m * k);
    double *E = malloc(sizeof(double) * n * k), *F = malloc(sizeof(double) * n * k);
    for (size_t e = 0; e < (size_t)m * k; e++)
        A[e] = rnd(), Bt[e] = rnd();
    for (size_t e = 0; e < (size_t)n * k; e++)
        B[e] = rnd();
    for (size_t e = 0; e < (size_t)m * n; e++)
        At[e] = rnd();
    prt_cpca_gemm_nt_d(m, n, k, A, k, B, k, C, n);
    baseline_gemm_nt_d(m, n, k, A, k, B, k, D, n);
    CHECK(memcmp(C, D, sizeof(double) * m * n) == 0, "nt double %ux%ux%u: clones differ from the baseline", m, n, k);
    int alone_same = 1, within = 1;
    for (uint32_t i = 0; i < m; i++)
        for (uint32_t j = 0; j < n; j++) {
            double one;
            prt_cpca_gemm_nt_d(1, 1, k, A + (size_t)i * k, k, B + (size_t)j * k, k, &one, 1);
            alone_same &= memcmp(&one, &C[(size_t)i * n + j], sizeof one) == 0;
            long double ref = 0, mag = 0;
            for (uint32_t e = 0; e < k; e++) {
                ref += (long double)A[(size_t)i * k + e] * B[(size_t)j * k + e];
                mag += fabsl((long double)A[(size_t)i * k + e] * B[(size_t)j * k + e]);
            }
            within &= fabsl(C[(size_t)i * n + j] - ref) <= ((k + 3) / 4 + log2_lanes(4) + 1) * 0x1p-53L * mag;
        }
    CHECK(alone_same, "nt double %ux%ux%u: an element differs from the same product alone", m, n, k);
    CHECK(within, "nt double %ux%ux%u: beyond the rounding bound", m, n, k);
    prt_cpca_gemm_tn_d(m, n, k, At, n, 1, Bt, k, E, k);
    baseline_gemm_tn_d(m, n, k, At, n, 1, Bt, k, F, k);
    CHECK(memcmp(E, F, sizeof(double) * n * k) == 0, "tn double %ux%ux%u: clones differ from the baseline", m, n, k);
    alone_same = within = 1;
    for (uint32_t j = 0; j < n; j++)
        for (uint32_t e = 0; e < k; e++) {
            double one;
            prt_cpca_gemm_tn_d(m, 1, 1, At + j, n, 1, Bt + e, k, &one, 1);
            alone_same &= memcmp(&one, &E[(size_t)j * k + e], sizeof one) == 0;
            long double ref = 0, mag = 0;
            for (uint32_t r = 0; r < m; r++) {
                ref += (long double)At[(size_t)r * n + j] * Bt[(size_t)r * k + e];
                mag += fabsl((long double)At[(size_t)r * n + j] * Bt[(size_t)r * k + e]);
            }
            within &= fabsl(E[(size_t)j * k + e] - ref) <= (m + 1) * 0x1p-53L * mag;
        }
    CHECK(alone_same, "tn double %ux%ux%u: an element differs from the same sum alone", m, n, k);
    CHECK(within, "tn double %ux%ux%u: beyond the rounding bound", m, n, k);
    free(A);
    free(B);
    free(C);
    free(D);
    free(At);
    free(Bt);
    free(E);
    free(F);
}

/* A A^T's upper triangle against the full product (and the clones against
 * the baseline). */
static void check_upper(uint32_t m, uint32_t k)
{
    float *A = malloc(sizeof(float) * m * k), *C = malloc(sizeof(float) * m * m), *U = calloc(m * m, sizeof(float));
    float *Ub = calloc(m * m, sizeof(float));
    double *Ad = malloc(sizeof(double) * m * k), *Cd = malloc(sizeof(double) * m * m);
    double *Ud = calloc(m * m, sizeof(double)), *Udb = calloc(m * m, sizeof(double));
    for (size_t e = 0; e < (size_t)m * k; e++)
        A[e] = (float)rnd(), Ad[e] = rnd();
    prt_cpca_gemm_nt_f(m, m, k, A, k, A, k, C, m);
    prt_cpca_gemm_nt_upper_f(m, k, A, k, U, m);
    baseline_gemm_nt_upper_f(m, k, A, k, Ub, m);
    prt_cpca_gemm_nt_d(m, m, k, Ad, k, Ad, k, Cd, m);
    prt_cpca_gemm_nt_upper_d(m, k, Ad, k, Ud, m);
    baseline_gemm_nt_upper_d(m, k, Ad, k, Udb, m);
    int same = 1, same_d = 1;
    for (uint32_t i = 0; i < m; i++)
        for (uint32_t j = i; j < m; j++) {
            same &= memcmp(&U[(size_t)i * m + j], &C[(size_t)i * m + j], sizeof(float)) == 0;
            same_d &= memcmp(&Ud[(size_t)i * m + j], &Cd[(size_t)i * m + j], sizeof(double)) == 0;
        }
    CHECK(same, "upper float %ux%u: differs from the full product", m, k);
    CHECK(same_d, "upper double %ux%u: differs from the full product", m, k);
    CHECK(memcmp(U, Ub, sizeof(float) * m * m) == 0, "upper float %ux%u: clones differ from the baseline", m, k);
    CHECK(memcmp(Ud, Udb, sizeof(double) * m * m) == 0, "upper double %ux%u: clones differ from the baseline", m, k);
    free(A);
    free(C);
    free(U);
    free(Ub);
    free(Ad);
    free(Cd);
    free(Ud);
    free(Udb);
}

/* Rows 0, 2, 3, ... of an m-row product (every third left out) against the
 * full product; the rows left out keep their marker. */
static void check_rows(uint32_t m, uint32_t n, uint32_t k)
{
    float *A = malloc(sizeof(float) * m * k), *B = malloc(sizeof(float) * n * k), *C = malloc(sizeof(float) * m * n);
    float *R = malloc(sizeof(float) * m * n), *Rb = malloc(sizeof(float) * m * n);
    uint32_t *rows = malloc(sizeof(uint32_t) * m), count = 0;
    for (size_t e = 0; e < (size_t)m * k; e++)
        A[e] = (float)rnd();
    for (size_t e = 0; e < (size_t)n * k; e++)
        B[e] = (float)rnd();
    for (uint32_t i = 0; i < m; i++)
        if (i % 3 != 1)
            rows[count++] = i;
    for (size_t e = 0; e < (size_t)m * n; e++)
        R[e] = Rb[e] = -7.0f;
    prt_cpca_gemm_nt_f(m, n, k, A, k, B, k, C, n);
    prt_cpca_gemm_nt_rows_f(count, n, k, rows, A, k, B, k, R, n);
    baseline_gemm_nt_rows_f(count, n, k, rows, A, k, B, k, Rb, n);
    int same = 1, kept = 1;
    for (uint32_t i = 0; i < m; i++)
        for (uint32_t j = 0; j < n; j++) {
            if (i % 3 != 1)
                same &= memcmp(&R[(size_t)i * n + j], &C[(size_t)i * n + j], sizeof(float)) == 0;
            else
                kept &= R[(size_t)i * n + j] == -7.0f;
        }
    CHECK(same, "rows float %ux%ux%u: differ from the full product", m, n, k);
    CHECK(kept, "rows float %ux%ux%u: wrote a row not asked for", m, n, k);
    CHECK(memcmp(R, Rb, sizeof(float) * m * n) == 0, "rows float %ux%ux%u: clones differ from the baseline", m, n,
          k);
    free(A);
    free(B);
    free(C);
    free(R);
    free(Rb);
    free(rows);
}

#define SAME_DOUBLE(a, b) (memcmp(&(double){a}, &(double){b}, sizeof(double)) == 0)

/* cpca_kernels.c: the clones against the baseline, bit for bit. */
static void check_kernels(uint32_t n)
{
    float *a = malloc(sizeof(float) * n), *b = malloc(sizeof(float) * n);
    float *of = malloc(sizeof(float) * n), *ofb = malloc(sizeof(float) * n);
    double *x = malloc(sizeof(double) * n), *y = malloc(sizeof(double) * n);
    double *u = malloc(sizeof(double) * n), *ub = malloc(sizeof(double) * n);
    for (uint32_t e = 0; e < n; e++) {
        a[e] = (float)rnd();
        b[e] = (float)rnd();
        x[e] = rnd();
        y[e] = rnd();
    }
    CHECK(SAME_DOUBLE(prt_cpca_dot(a, b, n), baseline_dot(a, b, n)), "dot %u: clones differ", n);
    CHECK(SAME_DOUBLE(prt_cpca_dot_d(x, y, n), baseline_dot_d(x, y, n)), "dot_d %u: clones differ", n);
    CHECK(SAME_DOUBLE(prt_cpca_dot_df(x, a, n), baseline_dot_df(x, a, n)), "dot_df %u: clones differ", n);
    CHECK(SAME_DOUBLE(prt_cpca_dist2(a, b, n), baseline_dist2(a, b, n)), "dist2 %u: clones differ", n);
    CHECK(SAME_DOUBLE(prt_cpca_centre(a, b, n, of, NULL), baseline_centre(a, b, n, ofb, NULL)) &&
              memcmp(of, ofb, sizeof(float) * n) == 0,
          "centre (float) %u: clones differ", n);
    CHECK(SAME_DOUBLE(prt_cpca_centre(a, b, n, NULL, u), baseline_centre(a, b, n, NULL, ub)) &&
              memcmp(u, ub, sizeof(double) * n) == 0,
          "centre (double) %u: clones differ", n);
    CHECK(SAME_DOUBLE(prt_cpca_centre(a, b, n, NULL, u), prt_cpca_dist2(a, b, n)), "centre %u: not dist2's sum", n);
    memcpy(u, x, sizeof(double) * n);
    memcpy(ub, x, sizeof(double) * n);
    prt_cpca_accumulate(u, a, n);
    baseline_accumulate(ub, a, n);
    prt_cpca_sub_scaled(u, y, 0.3, n);
    baseline_sub_scaled(ub, y, 0.3, n);
    prt_cpca_sub_scaled_f(u, b, -1.7, n);
    baseline_sub_scaled_f(ub, b, -1.7, n);
    prt_cpca_divide(u, 3.1, n);
    baseline_divide(ub, 3.1, n);
    CHECK(memcmp(u, ub, sizeof(double) * n) == 0, "row operations %u: clones differ", n);
    free(a);
    free(b);
    free(of);
    free(ofb);
    free(x);
    free(y);
    free(u);
    free(ub);
}

static void check_eigen(uint32_t n)
{
    double *a = malloc(sizeof(double) * n * n), *w = malloc(sizeof(double) * n), *v = malloc(sizeof(double) * n * n);
    double fro = 0;
    for (uint32_t r = 0; r < n; r++)
        for (uint32_t c = r; c < n; c++) {
            a[(size_t)r * n + c] = a[(size_t)c * n + r] = rnd();
            fro += (r == c ? 1 : 2) * a[(size_t)r * n + c] * a[(size_t)r * n + c];
        }
    fro = sqrt(fro);
    CHECK(prt_cpca_symmetric_eigen(a, n, w, v), "eigen n %u: the solver failed", n);
    double limit = (double)n * n * 0x1p-53 * fro, worst_res = 0, worst_orth = 0;
    int ascending = 1;
    for (uint32_t j = 0; j < n; j++) {
        ascending &= j == 0 || w[j - 1] <= w[j];
        for (uint32_t r = 0; r < n; r++) {
            double s = 0;
            for (uint32_t c = 0; c < n; c++)
                s += a[(size_t)r * n + c] * v[(size_t)c * n + j];
            worst_res = fmax(worst_res, fabs(s - w[j] * v[(size_t)r * n + j]));
        }
        for (uint32_t l = 0; l <= j; l++) {
            double s = 0;
            for (uint32_t r = 0; r < n; r++)
                s += v[(size_t)r * n + j] * v[(size_t)r * n + l];
            worst_orth = fmax(worst_orth, fabs(s - (l == j)));
        }
    }
    CHECK(ascending, "eigen n %u: values not ascending", n);
    CHECK(worst_res <= limit, "eigen n %u: residual %.3g > %.3g", n, worst_res, limit);
    CHECK(worst_orth <= (double)n * n * 0x1p-53, "eigen n %u: orthonormality %.3g", n, worst_orth);
    free(a);
    free(w);
    free(v);
}

int main(void)
{
    /* tile edges (3 x 3 dot products, 6 columns x 2 vectors) and row tails
     * (8 floats, 4 doubles), and the fit's shapes: order 3 and 5 glossy
     * (81, 625 values), order 5 diffuse (25), K (P + 1) = 9 rows */
    static const uint32_t shapes[][3] = {{1, 1, 1}, {2, 5, 7}, {4, 9, 25}, {7, 13, 81}, {64, 9, 625},
                                         {5, 16, 17}, {3, 7, 33}, {13, 4, 200}};
    for (size_t s = 0; s < sizeof shapes / sizeof shapes[0]; s++) {
        check_float(shapes[s][0], shapes[s][1], shapes[s][2]);
        check_double(shapes[s][0], shapes[s][1], shapes[s][2]);
    }
    for (size_t s = 0; s < sizeof shapes / sizeof shapes[0]; s++)
        check_rows(shapes[s][0], shapes[s][1], shapes[s][2]);
    static const uint32_t upper[][2] = {{1, 1}, {2, 7}, {16, 625}, {17, 81}, {5, 25}};
    for (size_t s = 0; s < sizeof upper / sizeof upper[0]; s++)
        check_upper(upper[s][0], upper[s][1]);
    static const uint32_t lengths[] = {1, 7, 8, 9, 25, 81, 625};
    for (size_t s = 0; s < sizeof lengths / sizeof lengths[0]; s++)
        check_kernels(lengths[s]);
    static const uint32_t sizes[] = {1, 2, 16, 33, 100};
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++)
        check_eigen(sizes[s]);
    return prt_test_end("test_cpca_gemm");
}
