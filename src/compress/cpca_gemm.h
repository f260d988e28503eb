/* The CPCA fit's matrix products, in a fixed order of our own instead of
 * BLAS: OpenBLAS picks its kernels (and with them the order of every
 * sum) by CPU model, so products through it, the assignment's distances and
 * the bases' subspace steps, rounded differently from one CPU to the next
 * and moved ties, hence the output. Here every element of a product is a
 * fixed function of its two rows (a dot product in FIXED_LANES-wide
 * partial sums combined by a fixed tree) or of its column and the other
 * operand (a sum in row order): not of the tile, the thread, the CPU or the
 * vector width the kernel was compiled for (lane-wise IEEE operations; the
 * build's -ffp-contract=off forbids fused multiply-adds). Row-major
 * throughout; every C is overwritten (no accumulation into it). */
#ifndef PRT_COMPRESS_CPCA_GEMM_H
#define PRT_COMPRESS_CPCA_GEMM_H

#include <stddef.h>
#include <stdint.h>

/* C[i][j] = sum_e A[i][e] B[j][e]: m x n from rows of length k. */
void prt_cpca_gemm_nt_f(uint32_t m, uint32_t n, uint32_t k, const float *A, size_t lda, const float *B, size_t ldb,
                        float *C, size_t ldc);
void prt_cpca_gemm_nt_d(uint32_t m, uint32_t n, uint32_t k, const double *A, size_t lda, const double *B,
                        size_t ldb, double *C, size_t ldc);

/* C[r][j] = sum_e A[r][e] B[j][e] for the m rows r = rows[0 .. m-1] of A
 * and C alone (the others are neither read nor written): the same values as
 * prt_cpca_gemm_nt_* gives for those rows. */
void prt_cpca_gemm_nt_rows_f(uint32_t m, uint32_t n, uint32_t k, const uint32_t *rows, const float *A, size_t lda,
                             const float *B, size_t ldb, float *C, size_t ldc);
void prt_cpca_gemm_nt_rows_d(uint32_t m, uint32_t n, uint32_t k, const uint32_t *rows, const double *A, size_t lda,
                             const double *B, size_t ldb, double *C, size_t ldc);

/* The upper triangle (j >= i) of A A^T (m x m, rows of length k), the same
 * values as prt_cpca_gemm_nt_* gives there (x y = y x, summed alike); some
 * entries below the diagonal are written, the others left as they were. */
void prt_cpca_gemm_nt_upper_f(uint32_t m, uint32_t k, const float *A, size_t lda, float *C, size_t ldc);
void prt_cpca_gemm_nt_upper_d(uint32_t m, uint32_t k, const double *A, size_t lda, double *C, size_t ldc);

/* C[j][e] = sum_r a(r, j) B[r][e] summed over r = 0 .. rows-1 in order, for
 * j < n, e < k; a(r, j) = A[r * a_row + j * a_col]: A^T B with
 * (a_row, a_col) = (lda, 1), A B with (1, lda). */
void prt_cpca_gemm_tn_f(uint32_t rows, uint32_t n, uint32_t k, const float *A, size_t a_row, size_t a_col,
                        const float *B, size_t ldb, float *C, size_t ldc);
void prt_cpca_gemm_tn_d(uint32_t rows, uint32_t n, uint32_t k, const double *A, size_t a_row, size_t a_col,
                        const double *B, size_t ldb, double *C, size_t ldc);

#endif
