#pragma once
/// \file
/// Complex Schur decomposition with its eigenvalues reordered by a predicate.
/// Eigen computes the Schur form but cannot reorder it; adjacent diagonal
/// entries are swapped here by unitary Givens-type rotations (as LAPACK's ztrexc).

#include <Eigen/Eigenvalues>
#include <complex>

namespace tfc {

template <typename Scalar, int N>
struct OrderedSchur {
  using Complex = std::complex<Scalar>;
  using ComplexMatrix = Eigen::Matrix<Complex, N, N>;
  ComplexMatrix T;  ///< upper triangular, M = U T U^*
  ComplexMatrix U;  ///< unitary Schur vectors
  int selected = 0; ///< how many eigenvalues satisfied the predicate (they lead T's diagonal)
};

namespace detail {
/// Swaps T(k,k) and T(k+1,k+1) of an upper-triangular T, updating U so that U T U^* is kept.
template <typename ComplexMatrix>
void swap_adjacent(ComplexMatrix& T, ComplexMatrix& U, Eigen::Index k) {
  using Complex = typename ComplexMatrix::Scalar;
  using Scalar = typename Complex::value_type;
  const Complex t11 = T(k, k), t22 = T(k + 1, k + 1);
  // First column of the rotation: the eigenvector of the 2x2 block for t22.
  Complex a = T(k, k + 1), b = t22 - t11;
  const Scalar norm = std::hypot(std::abs(a), std::abs(b));
  if (norm == Scalar(0)) return;  // equal eigenvalues, nothing to swap
  a /= norm;
  b /= norm;
  Eigen::Matrix<Complex, 2, 2> G;
  G << a, -std::conj(b), b, std::conj(a);
  T.middleRows(k, 2).applyOnTheLeft(G.adjoint());
  T.middleCols(k, 2).applyOnTheRight(G);
  U.middleCols(k, 2).applyOnTheRight(G);
  T(k, k) = t22;
  T(k + 1, k + 1) = t11;
  T(k + 1, k) = Complex(0);
}
}  // namespace detail

/// Schur form of a real square matrix M with the eigenvalues for which
/// `select(lambda)` is true moved, in order, to the leading diagonal positions.
/// Cost O(n^3). The rotations are unitary, so the reordered form is backward stable.
template <typename Derived, typename Predicate>
auto ordered_schur(const Eigen::MatrixBase<Derived>& M, Predicate select) {
  using Scalar = typename Derived::Scalar;
  constexpr int N = Derived::RowsAtCompileTime;
  using Plain = Eigen::Matrix<Scalar, N, N>;
  OrderedSchur<Scalar, N> out;
  Eigen::ComplexSchur<Plain> schur(Plain(M), true);
  tfc::detail::require_converged(schur.info(), "ordered_schur: complex Schur form");
  out.T = schur.matrixT();
  out.U = schur.matrixU();
  const Eigen::Index n = M.rows();
  Eigen::Index next = 0;  // first position not yet holding a selected eigenvalue
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!select(out.T(i, i))) continue;
    for (Eigen::Index k = i; k > next; --k) detail::swap_adjacent(out.T, out.U, k - 1);
    ++next;
  }
  out.selected = static_cast<int>(next);
  return out;
}

}  // namespace tfc
