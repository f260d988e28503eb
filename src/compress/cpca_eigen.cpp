// The CPCA fit's symmetric eigenproblems (cpca_eigen.h) through Eigen's
// SelfAdjointEigenSolver (Householder tridiagonalisation, then implicit
// symmetric QR). Built scalar (EIGEN_DONT_VECTORIZE) with -ffp-contract=off
// (src/compress/meson.build): every operation in a fixed order, so the
// pairs depend on the matrix alone, not on the CPU, its vector width or a
// BLAS chosen at load time (LAPACK's dsyevr calls OpenBLAS's per-CPU
// kernels, which moved the fit's output in its last bits).
#include "compress/cpca_eigen.h"

#include <Eigen/Eigenvalues>
#include <new>

extern "C" bool prt_cpca_symmetric_eigen(const double *a, uint32_t n, double *values, double *vectors)
{
    try {
        using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
        Eigen::Map<const Matrix> m(a, n, n);
        // The lower triangle is the one Eigen reads: mirror the upper (the
        // callers' products fill both, equal up to rounding).
        Matrix s = m.triangularView<Eigen::Upper>();
        s.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
        Eigen::SelfAdjointEigenSolver<Matrix> solver(s, Eigen::ComputeEigenvectors);
        if (solver.info() != Eigen::Success)
            return false;
        for (uint32_t j = 0; j < n; j++)
            values[j] = solver.eigenvalues()[j];
        Eigen::Map<Matrix>(vectors, n, n) = solver.eigenvectors();
        return true;
    } catch (const std::bad_alloc &) {
        return false;
    }
}
