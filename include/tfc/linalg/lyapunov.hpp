#pragma once
/// \file
/// Continuous Lyapunov equation A^T X + X A + C = 0 and discrete Lyapunov (Stein)
/// equation A^T X A - X + C = 0, by the Bartels-Stewart method on the complex Schur form
/// of A. Used by the Newton refinement of the CARE (Kleinman) and of the DARE (Hewer).

#include <Eigen/Eigenvalues>
#include <complex>

#include "tfc/core/checks.hpp"

namespace tfc {

namespace detail {
/// Bartels-Stewart on the complex Schur form A = V S V^*: Y = V^* X V solves the
/// transformed equation with right-hand side -V^* C V column by column,
/// `column(j, S, Y, rhs_j)` giving Y_j from the columns before it; X = V Y V^*, symmetric.
template <typename DA, typename DC, typename Column>
auto bartels_stewart(const char* what, const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C,
                     Column column) {
  using Scalar = typename DA::Scalar;
  constexpr int N = DA::RowsAtCompileTime;
  using Plain = Eigen::Matrix<Scalar, N, N>;
  using Complex = std::complex<Scalar>;
  using ComplexMatrix = Eigen::Matrix<Complex, N, N>;
  Eigen::ComplexSchur<Plain> schur(Plain(A), true);
  tfc::detail::require_converged(schur.info(), what);
  const ComplexMatrix& S = schur.matrixT();
  const ComplexMatrix& V = schur.matrixU();
  const ComplexMatrix rhs = -(V.adjoint() * C.template cast<Complex>() * V);
  const Eigen::Index n = A.rows();
  ComplexMatrix Y(n, n);
  for (Eigen::Index j = 0; j < n; ++j) Y.col(j) = column(j, S, Y, Eigen::Matrix<Complex, N, 1>(rhs.col(j)));
  Plain X = (V * Y * V.adjoint()).real();
  return Plain((X + X.transpose()) / Scalar(2));
}
}  // namespace detail

/// Solves A^T X + X A + C = 0 for X (C symmetric gives X symmetric).
/// A must have no pair of eigenvalues with lambda_i + conj(lambda_j) = 0
/// (a Hurwitz A always qualifies). O(n^3).
template <typename DA, typename DC>
auto lyapunov(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C) {
  // S^* Y + Y S = rhs; column j: (S^* + S_jj I) Y_j = rhs_j - sum_{k<j} Y_k S_kj.
  return detail::bartels_stewart("lyapunov: complex Schur form of A", A, C,
                                 [](Eigen::Index j, const auto& S, const auto& Y, auto col) {
                                   if (j > 0) col.noalias() -= Y.leftCols(j) * S.col(j).head(j);
                                   auto M = S.adjoint().eval();
                                   M.diagonal().array() += S(j, j);
                                   return M.template triangularView<Eigen::Lower>().solve(col).eval();
                                 });
}

/// Solves A^T X A - X + C = 0 for X (C symmetric gives X symmetric). A must have no pair
/// of eigenvalues with lambda_i conj(lambda_j) = 1 (a Schur-stable A always qualifies). O(n^3).
template <typename DA, typename DC>
auto stein(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C) {
  // S^* Y S - Y = rhs; column j: (S_jj S^* - I) Y_j = rhs_j - S^* sum_{k<j} Y_k S_kj.
  return detail::bartels_stewart("stein: complex Schur form of A", A, C,
                                 [](Eigen::Index j, const auto& S, const auto& Y, auto col) {
                                   const auto Sh = S.adjoint().eval();
                                   if (j > 0)
                                     col.noalias() -=
                                         Sh.template triangularView<Eigen::Lower>() * (Y.leftCols(j) * S.col(j).head(j));
                                   auto M = (S(j, j) * Sh).eval();
                                   M.diagonal().array() -= 1;
                                   return M.template triangularView<Eigen::Lower>().solve(col).eval();
                                 });
}

}  // namespace tfc
