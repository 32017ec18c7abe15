#pragma once
/// \file
/// Linear-quadratic estimators (the Kalman filter's steady-state gain), continuous
/// (tfc::lqe) and discrete (tfc::dlqe), with python-control's conventions: for
///   x' = A x + B u + G w,  y = C x + D u + v,  E[w w^T] = QN, E[v v^T] = RN, E[w v^T] = NN,
/// the estimator x_hat' = A x_hat + B u + L (y - C x_hat - D u). Each is the regulator of the
/// dual pair (A^T, C^T) with the weights G QN G^T, RN and the cross weight G NN:
/// - lqe:  A P + P A^T - (P C^T + G NN) RN^-1 (C P + NN^T G^T) + G QN G^T = 0,
///         L = (P C^T + G NN) RN^-1;
/// - dlqe: the DARE of the dual pair, L = (A P C^T + G NN) (C P C^T + RN)^-1 (the predictor
///         form's gain, as python-control's dlqe; its x_hat[k+1] = A x_hat[k] + B u[k] +
///         L (y[k] - C x_hat[k] - D u[k])).
/// The poles are eig(A - L C). The covariances are checked first (QN, RN symmetric, QN
/// positive semidefinite, RN positive definite) and an undetectable pair is refused naming
/// the mode that no output sees.

#include <Eigen/Eigenvalues>
#include <complex>
#include <string>

#include "tfc/control/lqr.hpp"
#include "tfc/core/checks.hpp"
#include "tfc/core/state_space.hpp"

namespace tfc {

template <typename Scalar, int N, int Ny>
struct LqeResult {
  Matrix<Scalar, N, Ny> L;                 ///< the estimator's gain
  Matrix<Scalar, N, N> P;                 ///< the estimation error's covariance (steady state)
  Vector<std::complex<Scalar>, N> poles;  ///< eig(A - L C)
  Scalar relative_residual = 0;           ///< the Riccati equation's
};

namespace detail {

/// The covariances' checks (tfc/core/checks.hpp: finite, square, symmetric, QN positive
/// semidefinite, RN positive definite), their messages prefixed by the design's name.
template <typename DQ, typename DR>
void require_covariances(const Eigen::MatrixBase<DQ>& QN, const Eigen::MatrixBase<DR>& RN, const char* who) {
  try {
    require_finite("QN", QN, "RN", RN);
    require_psd("QN", QN);
    require_spd("RN", RN);
  } catch (const InputError& e) {
    throw InputError(e.code(), concat(who, ": ", e.what()));
  }
}

/// Throws RiccatiError(not_stabilisable) naming the mode if (A, C) is not detectable: an
/// eigenvalue of A on or past the stability boundary that no output sees (PBH on the dual).
template <typename DA, typename DC>
void require_detectable(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DC>& C, bool discrete, const char* who) {
  using Scalar = typename DA::Scalar;
  const DynamicMatrix<Scalar> At = A.transpose(), Ct = C.transpose();
  const Scalar tol = default_rank_tolerance<Scalar>(A.rows());
  for (const auto& mode : uncontrollable_modes<Scalar>(At, Ct, !discrete, tol)) {
    if (discrete && std::abs(mode.eigenvalue) < Scalar(1) - tol) continue;
    throw RiccatiError(ErrorCode::not_stabilisable,
                       concat(who, ": (A, C) is not detectable: the eigenvalue ", mode.eigenvalue.real(),
                              (mode.eigenvalue.imag() < 0 ? " - " : " + "), std::abs(mode.eigenvalue.imag()), "i of A has ",
                              discrete ? "|z| >= 1" : "Re >= 0",
                              " and is unobservable (PBH: sigma_min([A^T - lambda I, C^T]) / ||[A C]|| = ",
                              mode.relative_singular_value, ")"));
  }
}

template <bool Discrete, typename DA, typename DG, typename DC, typename DQ, typename DR, typename DN>
auto estimator(const char* who, const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DG>& G,
               const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DQ>& QN, const Eigen::MatrixBase<DR>& RN,
               const Eigen::MatrixBase<DN>& NN) {
  using Scalar = typename DA::Scalar;
  constexpr int N = known_size(DA::RowsAtCompileTime, DG::RowsAtCompileTime);
  constexpr int Ny = known_size(DC::RowsAtCompileTime, DR::RowsAtCompileTime);
  const Eigen::Index n = A.rows(), p = C.rows(), w = G.cols();
  if (A.cols() != n || G.rows() != n || C.cols() != n)
    throw InputError(ErrorCode::dimension_mismatch,
                     concat(who, ": A is ", n, " x ", A.cols(), ", G ", G.rows(), " x ", w, ", C ", p, " x ", C.cols(),
                            ": A square, G and C^T with A's rows"));
  if (QN.rows() != w || QN.cols() != w)
    throw InputError(ErrorCode::dimension_mismatch, concat(who, ": QN must be ", w, " x ", w, " (G's columns), got ",
                                                            QN.rows(), " x ", QN.cols()));
  if (RN.rows() != p || RN.cols() != p)
    throw InputError(ErrorCode::dimension_mismatch, concat(who, ": RN must be ", p, " x ", p, " (C's rows), got ",
                                                            RN.rows(), " x ", RN.cols()));
  if (NN.size() != 0 && (NN.rows() != w || NN.cols() != p))
    throw InputError(ErrorCode::dimension_mismatch,
                     concat(who, ": NN must be ", w, " x ", p, " (G's columns by C's rows), got ", NN.rows(), " x ", NN.cols()));
  require_covariances(QN, RN, who);
  require_detectable(A, C, Discrete, who);
  const Matrix<Scalar, N, N> At = A.transpose(), W = G * QN * G.transpose();
  const Matrix<Scalar, N, Ny> Ct = C.transpose();
  const Matrix<Scalar, Ny, Ny> R = RN;
  DynamicMatrix<Scalar> cross;
  if (NN.size() != 0) cross = G * NN;
  const auto dual = [&] {
    if constexpr (Discrete) return dlqr(At, Ct, W, R, cross);
    else return lqr(At, Ct, W, R, cross);
  }();
  LqeResult<Scalar, N, Ny> result;
  result.L = dual.K.transpose();
  result.P = dual.P;
  result.poles = dual.poles;  // eig(A^T - C^T K) = eig(A - L C)
  result.relative_residual = dual.relative_residual;
  return result;
}

}  // namespace detail

/// The continuous steady-state Kalman filter's gain (python-control's lqe(A, G, C, QN, RN,
/// NN)): NN the cross-covariance of w and v (G's columns by C's rows).
template <typename DA, typename DG, typename DC, typename DQ, typename DR, typename DN>
auto lqe(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DG>& G, const Eigen::MatrixBase<DC>& C,
         const Eigen::MatrixBase<DQ>& QN, const Eigen::MatrixBase<DR>& RN, const Eigen::MatrixBase<DN>& NN) {
  return detail::estimator<false>("tfc::lqe", A, G, C, QN, RN, NN);
}
template <typename DA, typename DG, typename DC, typename DQ, typename DR>
auto lqe(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DG>& G, const Eigen::MatrixBase<DC>& C,
         const Eigen::MatrixBase<DQ>& QN, const Eigen::MatrixBase<DR>& RN) {
  return lqe(A, G, C, QN, RN, detail::DynamicMatrix<typename DA::Scalar>());
}

/// The discrete steady-state Kalman filter's gain, predictor form (python-control's dlqe).
template <typename DA, typename DG, typename DC, typename DQ, typename DR, typename DN>
auto dlqe(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DG>& G, const Eigen::MatrixBase<DC>& C,
          const Eigen::MatrixBase<DQ>& QN, const Eigen::MatrixBase<DR>& RN, const Eigen::MatrixBase<DN>& NN) {
  return detail::estimator<true>("tfc::dlqe", A, G, C, QN, RN, NN);
}
template <typename DA, typename DG, typename DC, typename DQ, typename DR>
auto dlqe(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DG>& G, const Eigen::MatrixBase<DC>& C,
          const Eigen::MatrixBase<DQ>& QN, const Eigen::MatrixBase<DR>& RN) {
  return dlqe(A, G, C, QN, RN, detail::DynamicMatrix<typename DA::Scalar>());
}

}  // namespace tfc
