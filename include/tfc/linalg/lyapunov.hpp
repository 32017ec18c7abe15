#pragma once
/// \file
/// Continuous Lyapunov equation A^T X + X A + C = 0 and discrete Lyapunov (Stein)
/// equation A^T X A - X + C = 0, by the Bartels-Stewart method on the complex Schur form
/// of A. Used by the Newton refinement of the CARE (Kleinman) and of the DARE (Hewer).

#include <Eigen/Eigenvalues>
#include <complex>

namespace tfc {

/// Solves A^T X + X A + C = 0 for X (C symmetric gives X symmetric).
/// A must have no pair of eigenvalues with lambda_i + conj(lambda_j) = 0
/// (a Hurwitz A always qualifies). O(n^3).
template <typename DA, typename DC>
auto lyapunov(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C) {
  using Scalar = typename DA::Scalar;
  constexpr int N = DA::RowsAtCompileTime;
  using Plain = Eigen::Matrix<Scalar, N, N>;
  using Complex = std::complex<Scalar>;
  using ComplexMatrix = Eigen::Matrix<Complex, N, N>;
  Eigen::ComplexSchur<Plain> schur(Plain(A), true);
  tfc::detail::require_converged(schur.info(), "lyapunov: complex Schur form of A");
  const ComplexMatrix& S = schur.matrixT();
  const ComplexMatrix& V = schur.matrixU();
  // With A = V S V^*: S^* Y + Y S = -V^* C V, X = V Y V^*; solved column by column.
  ComplexMatrix rhs = -(V.adjoint() * C.template cast<Complex>() * V);
  const Eigen::Index n = A.rows();
  ComplexMatrix Y(n, n);
  ComplexMatrix shifted = S.adjoint();  // lower triangular; its diagonal is reset per column
  const Eigen::Matrix<Complex, N, 1> diagonal = shifted.diagonal();
  Eigen::Matrix<Complex, N, 1> col(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    col = rhs.col(j);
    if (j > 0) col.noalias() -= Y.leftCols(j) * S.col(j).head(j);
    shifted.diagonal() = diagonal.array() + S(j, j);
    Y.col(j) = shifted.template triangularView<Eigen::Lower>().solve(col);
  }
  Plain X = (V * Y * V.adjoint()).real();
  return Plain((X + X.transpose()) / Scalar(2));
}

/// Solves A^T X A - X + C = 0 for X (C symmetric gives X symmetric). A must have no pair
/// of eigenvalues with lambda_i conj(lambda_j) = 1 (a Schur-stable A always qualifies). O(n^3).
template <typename DA, typename DC>
auto stein(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C) {
  using Scalar = typename DA::Scalar;
  constexpr int N = DA::RowsAtCompileTime;
  using Plain = Eigen::Matrix<Scalar, N, N>;
  using Complex = std::complex<Scalar>;
  using ComplexMatrix = Eigen::Matrix<Complex, N, N>;
  Eigen::ComplexSchur<Plain> schur(Plain(A), true);
  tfc::detail::require_converged(schur.info(), "stein: complex Schur form of A");
  const ComplexMatrix& S = schur.matrixT();
  const ComplexMatrix& V = schur.matrixU();
  // With A = V S V^*: S^* Y S - Y = -V^* C V, X = V Y V^*. Column j:
  // (S_jj S^* - I) Y_j = -Ct_j - S^* sum_{k<j} Y_k S_kj, a lower-triangular solve.
  const ComplexMatrix rhs = -(V.adjoint() * C.template cast<Complex>() * V);
  const Eigen::Index n = A.rows();
  ComplexMatrix Y(n, n);
  const ComplexMatrix Sh = S.adjoint();
  Eigen::Matrix<Complex, N, 1> col(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    col = rhs.col(j);
    if (j > 0) col.noalias() -= Sh.template triangularView<Eigen::Lower>() * (Y.leftCols(j) * S.col(j).head(j));
    ComplexMatrix M = S(j, j) * Sh;
    M.diagonal().array() -= Complex(1);
    Y.col(j) = M.template triangularView<Eigen::Lower>().solve(col);
  }
  Plain X = (V * Y * V.adjoint()).real();
  return Plain((X + X.transpose()) / Scalar(2));
}

}  // namespace tfc
