#pragma once
/// \file
/// The CARE and the DARE as problems: their data, the optimal gain of a candidate X and
/// its relative residual, the terms every method and every check uses. On dynamic-size
/// matrices, unbounded (MaxSize = Eigen::Dynamic) or bounded (stack storage, no heap).

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <limits>

#include "tfc/core/checks.hpp"
#include "tfc/core/error.hpp"
#include "tfc/core/types.hpp"

namespace tfc::detail {

/// Dynamic-size matrices of at most MaxSize rows and columns: stack storage when MaxSize is
/// given, the heap when it is Eigen::Dynamic (DynamicMatrix).
template <typename Scalar, int MaxSize = Eigen::Dynamic>
using WorkMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, MaxSize, MaxSize>;

/// The data of either equation: A, B, Q, R and the cross weight N (empty for none).
template <typename Scalar, int MaxSize = Eigen::Dynamic>
struct RiccatiData {
  using StateMatrix = WorkMatrix<Scalar, MaxSize>;
  using InputMatrix = WorkMatrix<Scalar, MaxSize>;
  using WeightMatrix = WorkMatrix<Scalar, MaxSize>;
  const StateMatrix& A;
  const InputMatrix& B;
  const StateMatrix& Q;
  const WeightMatrix& R;
  const InputMatrix& N;
};

/// A^T X + X A - (X B + N) R^-1 (B^T X + N^T) + Q = 0.
template <typename Scalar, int MaxSize = Eigen::Dynamic>
struct CareProblem : RiccatiData<Scalar, MaxSize> {
  using Mat = WorkMatrix<Scalar, MaxSize>;
  using RiccatiData<Scalar, MaxSize>::A, RiccatiData<Scalar, MaxSize>::B, RiccatiData<Scalar, MaxSize>::Q,
      RiccatiData<Scalar, MaxSize>::N;
  Eigen::LLT<Mat> R_chol;

  /// K = R^-1 (B^T X + N^T), the optimal gain of X.
  Mat gain(const Mat& X) const {
    Mat BtX_Nt = B.transpose() * X;
    if (N.size()) BtX_Nt += N.transpose();
    return R_chol.solve(BtX_Nt);
  }
  /// ||A^T X + X A - (X B + N) K + Q||_F / (2 ||A^T X||_F + ||(X B + N) K||_F + ||Q||_F).
  Scalar relative_residual(const Mat& X) const {
    const Mat AtX = A.transpose() * X;
    Mat XB_N = X * B;
    if (N.size()) XB_N += N;
    const Mat quadratic = XB_N * gain(X);
    const Scalar denom = Scalar(2) * AtX.norm() + quadratic.norm() + Q.norm();
    const Scalar res = (AtX + AtX.transpose() - quadratic + Q).norm();
    return denom > 0 ? res / denom : res;
  }
};

/// A^T X A - X - (A^T X B + N) (R + B^T X B)^-1 (B^T X A + N^T) + Q = 0.
template <typename Scalar, int MaxSize = Eigen::Dynamic>
struct DareProblem : RiccatiData<Scalar, MaxSize> {
  using Mat = WorkMatrix<Scalar, MaxSize>;
  using RiccatiData<Scalar, MaxSize>::A, RiccatiData<Scalar, MaxSize>::B, RiccatiData<Scalar, MaxSize>::Q,
      RiccatiData<Scalar, MaxSize>::R, RiccatiData<Scalar, MaxSize>::N;

  /// K = (R + B^T X B)^-1 (B^T X A + N^T). R + B^T X B need only be nonsingular (it is
  /// indefinite in DAREX 1.2 and 1.4); throws if it is numerically singular.
  Mat gain(const Mat& X) const {
    const Mat BtX = B.transpose() * X;
    Mat BtXA_Nt = BtX * A;
    if (N.size()) BtXA_Nt += N.transpose();
    const Eigen::PartialPivLU<Mat> lu(Mat(R + BtX * B));
    if (B.cols() > 0 && !(lu.rcond() > std::numeric_limits<Scalar>::epsilon()))
      throw RiccatiError(ErrorCode::no_stabilising_solution,
                         concat("the DARE has no stabilising solution: R + B^T P B is singular (rcond ", lu.rcond(), ")"));
    return lu.solve(BtXA_Nt);
  }
  /// ||A^T X A - X - (A^T X B + N) K + Q||_F over the sum of the four terms' norms.
  Scalar relative_residual(const Mat& X) const {
    const Mat AtXA = A.transpose() * X * A;
    Mat AtXB_N = A.transpose() * X * B;
    if (N.size()) AtXB_N += N;
    const Mat quadratic = AtXB_N * gain(X);
    const Scalar denom = AtXA.norm() + X.norm() + quadratic.norm() + Q.norm();
    const Scalar res = (AtXA - X - quadratic + Q).norm();
    return denom > 0 ? res / denom : res;
  }
};

/// The value checks both equations make before any method runs (the shapes are the front
/// ends'): finite entries, Q symmetric (it may be indefinite: positive semidefiniteness is
/// sufficient for a stabilising solution, not necessary, and an H-infinity problem's Q is
/// indefinite; the verdict comes from the spectrum), R positive definite (CARE) or
/// semidefinite (DARE, whose pencil never inverts R).
template <typename DA, typename DB, typename DQ, typename DR, typename DN>
void require_riccati_values(bool discrete, const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                            const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                            const Eigen::MatrixBase<DN>& N) {
  require_finite("A", A, "B", B, "Q", Q, "R", R, "N", N);
  require_symmetric("Q", Q, ErrorCode::invalid_argument, "(it may be indefinite)");
  if (discrete)
    require_psd("R", R);
  else
    require_spd("R", R);
}

}  // namespace tfc::detail
