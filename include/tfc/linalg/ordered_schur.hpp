#pragma once
/// \file
/// Real Schur decomposition M = U T U^T with its eigenvalues reordered by a predicate.
/// Eigen computes the real Schur form but cannot reorder it; adjacent diagonal blocks
/// (1 x 1 for a real eigenvalue, 2 x 2 for a complex pair) are swapped here by orthogonal
/// transformations, the direct swapping method of Bai and Demmel that LAPACK's dtrexc
/// (dlaexc) uses: a Sylvester equation for the block pair, then a QR factorisation.

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <complex>
#include <limits>

#include "tfc/core/checks.hpp"
#include "tfc/core/error.hpp"

namespace tfc {

template <typename Scalar, int N>
struct OrderedSchur {
  using RealMatrix = Eigen::Matrix<Scalar, N, N>;
  RealMatrix T;      ///< quasi upper triangular (1 x 1 and 2 x 2 diagonal blocks), M = U T U^T
  RealMatrix U;      ///< orthogonal Schur vectors
  int selected = 0;  ///< how many eigenvalues satisfied the predicate (they lead T's diagonal)

  /// Eigenvalue at diagonal position i (the pair of a 2 x 2 block, by the sign of i's place).
  std::complex<Scalar> eigenvalue(Eigen::Index i) const;
};

namespace detail {

/// Size (1 or 2) of the diagonal block of a quasi-triangular T that starts at row i.
template <typename Mat>
Eigen::Index schur_block_size(const Mat& T, Eigen::Index i) {
  return (i + 1 < T.rows() && T(i + 1, i) != typename Mat::Scalar(0)) ? 2 : 1;
}

/// Eigenvalues of the 2 x 2 pencil (S, T) (T = I for a standard block), upper one first.
template <typename Scalar, typename Block>
std::complex<Scalar> block_eigenvalue(const Block& S, bool upper) {
  const Scalar half_trace = (S(0, 0) + S(1, 1)) / Scalar(2);
  const Scalar half_diff = (S(0, 0) - S(1, 1)) / Scalar(2);
  const Scalar disc = half_diff * half_diff + S(0, 1) * S(1, 0);
  if (disc >= 0) return {half_trace + (upper ? 1 : -1) * std::sqrt(disc), Scalar(0)};
  return {half_trace, (upper ? 1 : -1) * std::sqrt(-disc)};
}

/// The eigenvalues of M, read off its real Schur form. Eigen::EigenSolver computes the
/// same form and also compiles the eigenvectors (twice the compile time for nothing here).
/// False when the Schur iteration does not converge.
template <typename Mat, typename Vec>
bool schur_eigenvalues(const Mat& M, Vec& lambda) {
  using Scalar = typename Mat::Scalar;
  const Eigen::RealSchur<Mat> schur(M, false);
  if (schur.info() != Eigen::Success) return false;
  const Mat& T = schur.matrixT();
  lambda.resize(M.rows());
  for (Eigen::Index i = 0; i < M.rows(); i += schur_block_size(T, i)) {
    if (schur_block_size(T, i) == 1) {
      lambda(i) = T(i, i);
    } else {
      lambda(i) = block_eigenvalue<Scalar>(T.block(i, i, 2, 2), true);
      lambda(i + 1) = block_eigenvalue<Scalar>(T.block(i, i, 2, 2), false);
    }
  }
  return true;
}

/// Small dense matrices of the block swaps (at most 4 x 4, 8 x 8): fixed capacity, no heap.
template <typename Scalar, int Max>
using SmallMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, 0, Max, Max>;

/// Orthogonal Q (k x k, k = rows of Y) whose first columns span the columns of Y.
template <typename Scalar>
SmallMatrix<Scalar, 4> orthonormal_completion(const SmallMatrix<Scalar, 4>& Y) {
  Eigen::HouseholderQR<SmallMatrix<Scalar, 4>> qr(Y);
  SmallMatrix<Scalar, 4> Q = SmallMatrix<Scalar, 4>::Identity(Y.rows(), Y.rows());
  Q.applyOnTheLeft(qr.householderQ());
  return Q;
}

/// Swaps the adjacent diagonal blocks of T at rows j (size p) and j + p (size q), keeping
/// M = U T U^T. Returns false, changing nothing, when the blocks' eigenvalues are too close
/// for a stable swap (LAPACK's dlaexc refuses them likewise).
template <typename Mat>
bool swap_schur_blocks(Mat& T, Mat& U, Eigen::Index j, Eigen::Index p, Eigen::Index q) {
  using Scalar = typename Mat::Scalar;
  using Small = SmallMatrix<Scalar, 4>;
  const Eigen::Index k = p + q;
  const Small T11 = T.block(j, j, p, p), T22 = T.block(j + p, j + p, q, q), T12 = T.block(j, j + p, p, q);
  // T11 X - X T22 = T12 as (I (x) T11 - T22^T (x) I) vec(X) = vec(T12).
  Small K = Small::Zero(p * q, p * q);
  for (Eigen::Index c = 0; c < q; ++c)
    for (Eigen::Index r = 0; r < q; ++r) {
      if (r == c) K.block(c * p, c * p, p, p) += T11;
      K.block(c * p, r * p, p, p) -= T22(r, c) * Small::Identity(p, p);
    }
  const Eigen::FullPivLU<Small> lu(K);
  if (!lu.isInvertible()) return false;
  using SmallVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, 0, 4, 1>;
  const SmallVector x = lu.solve(SmallVector(Eigen::Map<const SmallVector>(T12.data(), p * q)));
  // [-X; I] spans the invariant subspace of T22's eigenvalues.
  Small Y(k, q);
  Y.topRows(p) = -Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>>(x.data(), p, q);
  Y.bottomRows(q).setIdentity();
  const Small Q = orthonormal_completion<Scalar>(Y);
  const Scalar scale = T.block(j, j, k, k).cwiseAbs().maxCoeff();
  Small swapped = Q.transpose() * T.block(j, j, k, k) * Q;
  if (!(swapped.bottomLeftCorner(p, q).cwiseAbs().maxCoeff() <=
        Scalar(10) * std::numeric_limits<Scalar>::epsilon() * scale))
    return false;
  const Eigen::Index n = T.rows();
  T.middleRows(j, k).rightCols(n - j).applyOnTheLeft(Q.transpose());
  T.middleCols(j, k).topRows(j + k).applyOnTheRight(Q);
  U.middleCols(j, k).applyOnTheRight(Q);
  T.block(j + q, j, p, q).setZero();
  return true;
}

/// Moves the selected diagonal blocks of a quasi-triangular form to its leading positions,
/// in order, by adjacent swaps (the loop of LAPACK's dtrsen / dtgsen over dtrexc /
/// dtgexc). `T` gives the block structure, `eigenvalue(i, size)` a block's eigenvalue and
/// `swap(j, p, q)` swaps the blocks at j (size p) and j + p (size q), false if refused.
/// Returns how many eigenvalues were selected; throws RiccatiError if a swap is refused.
template <typename Mat, typename Eigenvalue, typename Swap, typename Predicate>
int reorder_blocks(const Mat& T, Eigenvalue eigenvalue, Swap swap, Predicate select, const char* form) {
  using Scalar = typename Mat::Scalar;
  const Eigen::Index n = T.rows();
  Eigen::Index next = 0;  // first row not yet holding a selected eigenvalue
  for (Eigen::Index i = 0; i < n;) {
    const Eigen::Index size = schur_block_size(T, i);
    const std::complex<Scalar> lambda = eigenvalue(i, size);
    if (!select(lambda)) {
      i += size;
      continue;
    }
    Eigen::Index here = i;  // bubble the block up past the unselected ones before it
    while (here > next) {
      const Eigen::Index before = (here - 2 >= next && T(here - 1, here - 2) != Scalar(0)) ? 2 : 1;
      if (!swap(here - before, before, size))
        throw RiccatiError(ErrorCode::solver_failure,
                           concat(form, ": the eigenvalue ", lambda.real(), " + ", lambda.imag(),
                                  "i is too close to a neighbour to be swapped stably"));
      here -= before;
    }
    next += size;
    i += size;
  }
  return static_cast<int>(next);
}

/// reorder_blocks for a real Schur form M = U T U^T.
template <typename Mat, typename Predicate>
int reorder_schur(Mat& T, Mat& U, Predicate select) {
  using Scalar = typename Mat::Scalar;
  return reorder_blocks(
      T,
      [&](Eigen::Index i, Eigen::Index size) {
        return size == 1 ? std::complex<Scalar>(T(i, i)) : block_eigenvalue<Scalar>(T.block(i, i, 2, 2), true);
      },
      [&](Eigen::Index j, Eigen::Index p, Eigen::Index q) { return swap_schur_blocks(T, U, j, p, q); }, select,
      "ordered Schur form");
}

}  // namespace detail

template <typename Scalar, int N>
std::complex<Scalar> OrderedSchur<Scalar, N>::eigenvalue(Eigen::Index i) const {
  if (i + 1 < T.rows() && T(i + 1, i) != Scalar(0)) return detail::block_eigenvalue<Scalar>(T.block(i, i, 2, 2), true);
  if (i > 0 && T(i, i - 1) != Scalar(0)) return detail::block_eigenvalue<Scalar>(T.block(i - 1, i - 1, 2, 2), false);
  return {T(i, i), Scalar(0)};
}

/// Real Schur form of a real square matrix M with the eigenvalues for which
/// `select(lambda)` is true moved, in order, to the leading diagonal positions (a complex
/// pair is selected or not as one). Cost O(n^3); the transformations are orthogonal, so
/// the reordered form is backward stable.
template <typename Derived, typename Predicate>
auto ordered_schur(const Eigen::MatrixBase<Derived>& M, Predicate select) {
  using Scalar = typename Derived::Scalar;
  constexpr int N = Derived::RowsAtCompileTime;
  using Plain = Eigen::Matrix<Scalar, N, N>;
  OrderedSchur<Scalar, N> out;
  Eigen::RealSchur<Plain> schur(Plain(M), true);
  tfc::detail::require_converged(schur.info(), "ordered_schur: real Schur form");
  out.T = schur.matrixT();
  out.U = schur.matrixU();
  out.selected = detail::reorder_schur(out.T, out.U, select);
  return out;
}

}  // namespace tfc
