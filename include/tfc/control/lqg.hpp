#pragma once
/// \file
/// The LQG controller: a regulator's gain K (tfc::lqr, u = -K x) on an estimator's state
/// (tfc::lqe, gain L), for x' = A x + B u, y = C x + D u (or their discrete forms, the
/// estimator in its predictor form):
///   x_hat' = A x_hat + B u + L (y - C x_hat - D u),  u = -K x_hat,
/// that is, a state-space controller from y to u with the matrices
///   (A - B K - L C + L D K,  L,  -K,  0).
/// By the separation principle the closed loop's poles are eig(A - B K) and eig(A - L C)
/// (tests/test_lqr.cpp).

#include "tfc/core/checks.hpp"
#include "tfc/core/state_space.hpp"

namespace tfc {

template <typename DA, typename DB, typename DC, typename DD, typename DK, typename DL>
auto lqg_controller(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C,
                    const Eigen::MatrixBase<DD>& D, const Eigen::MatrixBase<DK>& K, const Eigen::MatrixBase<DL>& L) {
  using Scalar = typename DA::Scalar;
  using Dyn = detail::DynamicMatrix<Scalar>;
  const Eigen::Index n = A.rows(), m = B.cols(), p = C.rows();
  detail::require_shape("A", A, n, n, "tfc::lqg_controller: A must be square");
  detail::require_shape("B", B, n, m, "tfc::lqg_controller: B needs one row per state");
  detail::require_shape("C", C, p, n, "tfc::lqg_controller: C needs one column per state");
  detail::require_shape("D", D, p, m, "tfc::lqg_controller: D is outputs x inputs");
  detail::require_shape("K", K, m, n, "tfc::lqg_controller: K is inputs x states (u = -K x)");
  detail::require_shape("L", L, n, p, "tfc::lqg_controller: L is states x outputs");
  const Dyn Ac = A - B * K - L * C + L * D * K;
  return StateSpace<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>(Ac, Dyn(L), Dyn(-K), Dyn::Zero(m, p));
}

/// The same without a feedthrough (D = 0).
template <typename DA, typename DB, typename DC, typename DK, typename DL>
auto lqg_controller(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C,
                    const Eigen::MatrixBase<DK>& K, const Eigen::MatrixBase<DL>& L) {
  using Dyn = detail::DynamicMatrix<typename DA::Scalar>;
  return lqg_controller(A, B, C, Dyn(Dyn::Zero(C.rows(), B.cols())), K, L);
}

}  // namespace tfc
