#pragma once
/// \file
/// Generalised real Schur form (QZ) of a matrix pencil A - lambda B, A = Q S Z^T and
/// B = Q T Z^T, with its eigenvalues reordered by a predicate. Eigen computes the real QZ
/// form (Eigen::RealQZ) but cannot reorder it; adjacent diagonal blocks are swapped here
/// by orthogonal transformations after LAPACK's dtgexc (dtgex2, direct swapping of
/// Kagstrom and Poromaa): a generalised Sylvester equation for the block pair, then QR
/// factorisations for the left and right transformations.

#include <Eigen/Eigenvalues>
#include <complex>
#include <limits>

#include "tfc/linalg/ordered_schur.hpp"

namespace tfc {

template <typename Scalar, int N>
struct OrderedQz {
  using RealMatrix = Eigen::Matrix<Scalar, N, N>;
  RealMatrix S;      ///< quasi upper triangular, A = Q S Z^T
  RealMatrix T;      ///< upper triangular, B = Q T Z^T
  RealMatrix Q;      ///< orthogonal, left
  RealMatrix Z;      ///< orthogonal, right: its leading columns span the selected deflating subspace
  int selected = 0;  ///< how many eigenvalues satisfied the predicate (they lead the diagonal)
};

namespace detail {

/// Generalised eigenvalue of the block at row i (size 1 or 2) of (S, T); an infinite
/// eigenvalue (T(i, i) = 0) is +infinity, which no stability predicate selects.
template <typename Mat>
std::complex<typename Mat::Scalar> qz_block_eigenvalue(const Mat& S, const Mat& T, Eigen::Index i,
                                                       Eigen::Index size) {
  using Scalar = typename Mat::Scalar;
  if (size == 1) {
    if (T(i, i) == Scalar(0)) return {std::numeric_limits<Scalar>::infinity(), Scalar(0)};
    return {S(i, i) / T(i, i), Scalar(0)};
  }
  const Eigen::Matrix<Scalar, 2, 2> Tb = T.block(i, i, 2, 2).template triangularView<Eigen::Upper>();
  const Eigen::Matrix<Scalar, 2, 2> M = Tb.transpose().template triangularView<Eigen::Lower>().solve(
      Eigen::Matrix<Scalar, 2, 2>(S.block(i, i, 2, 2).transpose())).transpose();  // S Tb^-1
  return block_eigenvalue<Scalar>(M, true);
}

/// Makes the 2 x 2 diagonal block of T at row i upper triangular by a rotation of rows
/// i, i + 1 of S and T (columns i on) and of the columns of Q.
template <typename Mat>
void triangularise_qz_block(Mat& S, Mat& T, Mat& Q, Eigen::Index i) {
  using Scalar = typename Mat::Scalar;
  if (T(i + 1, i) == Scalar(0)) return;
  Eigen::JacobiRotation<Scalar> G;
  G.makeGivens(T(i, i), T(i + 1, i));
  const Eigen::Index n = S.cols();
  S.rightCols(n - i).applyOnTheLeft(i, i + 1, G.adjoint());
  T.rightCols(n - i).applyOnTheLeft(i, i + 1, G.adjoint());
  Q.applyOnTheRight(i, i + 1, G);
  T(i + 1, i) = Scalar(0);
}

/// Swaps the adjacent diagonal blocks of (S, T) at rows j (size p) and j + p (size q),
/// keeping A = Q S Z^T and B = Q T Z^T. Returns false, changing nothing, when the swap
/// would not be stable (the blocks' eigenvalues too close).
template <typename Mat>
bool swap_qz_blocks(Mat& S, Mat& T, Mat& Q, Mat& Z, Eigen::Index j, Eigen::Index p, Eigen::Index q) {
  using Scalar = typename Mat::Scalar;
  using Small = SmallMatrix<Scalar, 4>;
  using Kron = SmallMatrix<Scalar, 8>;
  using KronVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1, 0, 8, 1>;
  const Eigen::Index k = p + q, pq = p * q;
  // S11 R - L S22 = -S12, T11 R - L T22 = -T12: then (S, T) [R; I] = [L; I] (S22, T22).
  Kron K = Kron::Zero(2 * pq, 2 * pq);
  KronVector rhs(2 * pq);
  for (int which = 0; which < 2; ++which) {
    const Mat& M = which == 0 ? S : T;
    const Small M11 = M.block(j, j, p, p), M22 = M.block(j + p, j + p, q, q), M12 = M.block(j, j + p, p, q);
    for (Eigen::Index c = 0; c < q; ++c) {
      K.block(which * pq + c * p, c * p, p, p) = M11;
      for (Eigen::Index r = 0; r < q; ++r)
        K.block(which * pq + c * p, pq + r * p, p, p) -= M22(r, c) * Small::Identity(p, p);
      rhs.segment(which * pq + c * p, p) = -M12.col(c);
    }
  }
  const Eigen::FullPivLU<Kron> lu(K);
  if (!lu.isInvertible()) return false;
  const KronVector x = lu.solve(rhs);
  Small right(k, q), left(k, q);
  for (Eigen::Index c = 0; c < q; ++c) {
    right.col(c).head(p) = x.segment(c * p, p);
    left.col(c).head(p) = x.segment(pq + c * p, p);
  }
  right.bottomRows(q).setIdentity();
  left.bottomRows(q).setIdentity();
  const Small Zs = orthonormal_completion<Scalar>(right), Qs = orthonormal_completion<Scalar>(left);
  const Small newS = Qs.transpose() * S.block(j, j, k, k) * Zs;
  const Small newT = Qs.transpose() * T.block(j, j, k, k) * Zs;
  const Scalar eps10 = Scalar(10) * std::numeric_limits<Scalar>::epsilon();
  if (!(newS.bottomLeftCorner(p, q).cwiseAbs().maxCoeff() <= eps10 * S.block(j, j, k, k).cwiseAbs().maxCoeff()) ||
      !(newT.bottomLeftCorner(p, q).cwiseAbs().maxCoeff() <= eps10 * T.block(j, j, k, k).cwiseAbs().maxCoeff()))
    return false;
  const Eigen::Index n = S.rows();
  for (Mat* M : {&S, &T}) {
    M->middleRows(j, k).rightCols(n - j).applyOnTheLeft(Qs.transpose());
    M->middleCols(j, k).topRows(j + k).applyOnTheRight(Zs);
    M->block(j + q, j, p, q).setZero();
  }
  Q.middleCols(j, k).applyOnTheRight(Qs);
  Z.middleCols(j, k).applyOnTheRight(Zs);
  if (q == 2) triangularise_qz_block(S, T, Q, j);
  if (p == 2) triangularise_qz_block(S, T, Q, j + q);
  return true;
}

/// reorder_blocks (tfc/linalg/ordered_schur.hpp) for a QZ form A = Q S Z^T, B = Q T Z^T.
template <typename Mat, typename Predicate>
int reorder_qz(Mat& S, Mat& T, Mat& Q, Mat& Z, Predicate select) {
  return reorder_blocks(
      S, [&](Eigen::Index i, Eigen::Index size) { return qz_block_eigenvalue(S, T, i, size); },
      [&](Eigen::Index j, Eigen::Index p, Eigen::Index q) { return swap_qz_blocks(S, T, Q, Z, j, p, q); }, select,
      "ordered QZ form");
}

}  // namespace detail

/// Generalised real Schur form of the pencil A - lambda B with the eigenvalues for which
/// `select(lambda)` is true moved, in order, to the leading positions (an infinite
/// eigenvalue is passed as +infinity). Cost O(n^3), backward stable.
template <typename DA, typename DB, typename Predicate>
auto ordered_qz(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, Predicate select) {
  using Scalar = typename DA::Scalar;
  constexpr int N = DA::RowsAtCompileTime;
  using Plain = Eigen::Matrix<Scalar, N, N>;
  OrderedQz<Scalar, N> out;
  Eigen::RealQZ<Plain> qz(Plain(A), Plain(B), true);
  tfc::detail::require_converged(qz.info(), "ordered_qz: generalised real Schur form");
  out.S = qz.matrixS();
  out.T = qz.matrixT();
  out.Q = qz.matrixQ();
  out.Z = qz.matrixZ().transpose();  // Eigen: A = Q S Z; here A = Q S Z^T
  out.selected = detail::reorder_qz(out.S, out.T, out.Q, out.Z, select);
  return out;
}

}  // namespace tfc

// TFC_PRECOMPILED_RICCATI (tfc/linalg/care.hpp): the dynamic-size decompositions and block
// swaps are compiled once, in src/decompositions.cpp, not in every unit that reorders a form.
#if defined(TFC_PRECOMPILED_RICCATI) && !defined(TFC_INSTANTIATE_DECOMPOSITIONS)
extern template class Eigen::RealSchur<Eigen::MatrixXd>;
extern template class Eigen::RealQZ<Eigen::MatrixXd>;
extern template class Eigen::EigenSolver<Eigen::MatrixXd>;  // the tests check poles with it
extern template bool tfc::detail::swap_schur_blocks<Eigen::MatrixXd>(Eigen::MatrixXd&, Eigen::MatrixXd&, Eigen::Index,
                                                                     Eigen::Index, Eigen::Index);
extern template bool tfc::detail::swap_qz_blocks<Eigen::MatrixXd>(Eigen::MatrixXd&, Eigen::MatrixXd&, Eigen::MatrixXd&,
                                                                  Eigen::MatrixXd&, Eigen::Index, Eigen::Index,
                                                                  Eigen::Index);
#endif
