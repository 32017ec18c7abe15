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
/// The servo form (lqg_servo_controller) puts an LQR servo's gains (tfc::lqr_servo,
/// u = -Ki xi - Kx x, xi' = r - Cs x) on the estimate: from (r, y) to u, with the states
/// (xi, x_hat) and xi' = r - Cs x_hat (the discrete servo: xi[k+1] = xi[k] + Ts (r - Cs x_hat)).

#include <optional>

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

/// The LQR servo on an estimator: a controller from (r, y) to u with the states (xi, x_hat),
///   xi' = r - Cs x_hat,  x_hat' = A x_hat + B u + L (y - C x_hat - D u),  u = -Ki xi - Kx x_hat;
/// `servo` a tfc::lqr_servo design on (A, B, Cs) (its Ki, Kx); with a sample time, the
/// discrete forms of tfc::dlqr_servo and tfc::dlqe (xi[k+1] = xi[k] + Ts (r - Cs x_hat[k])).
template <typename DA, typename DB, typename DC, typename DD, typename DS, typename Servo, typename DL>
auto lqg_servo_controller(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C,
                          const Eigen::MatrixBase<DD>& D, const Eigen::MatrixBase<DS>& Cs, const Servo& servo,
                          const Eigen::MatrixBase<DL>& L, std::optional<typename DA::Scalar> sample_time = std::nullopt) {
  using Scalar = typename DA::Scalar;
  using Dyn = detail::DynamicMatrix<Scalar>;
  const Eigen::Index n = A.rows(), m = B.cols(), p = C.rows(), r = Cs.rows();
  const char* who = "tfc::lqg_servo_controller";
  detail::require_shape("A", A, n, n, "tfc::lqg_servo_controller: A must be square");
  detail::require_shape("B", B, n, m, "tfc::lqg_servo_controller: B needs one row per state");
  detail::require_shape("C", C, p, n, "tfc::lqg_servo_controller: C needs one column per state");
  detail::require_shape("D", D, p, m, "tfc::lqg_servo_controller: D is outputs x inputs");
  detail::require_shape("Cs", Cs, r, n, "tfc::lqg_servo_controller: Cs, the tracked outputs, has one column per state");
  detail::require_shape("Ki", servo.Ki, m, r, "tfc::lqg_servo_controller: the servo's Ki is inputs x tracked outputs");
  detail::require_shape("Kx", servo.Kx, m, n, "tfc::lqg_servo_controller: the servo's Kx is inputs x states");
  detail::require_shape("L", L, n, p, "tfc::lqg_servo_controller: L is states x outputs");
  if (sample_time && !(*sample_time > 0))
    throw InputError(ErrorCode::invalid_argument, detail::concat(who, ": the sample time must be > 0, got ", *sample_time));
  const Dyn Bu = B - L * D;  // how u enters the estimate
  Dyn Ac = Dyn::Zero(r + n, r + n), Bc = Dyn::Zero(r + n, r + p), Cc(m, r + n);
  const Scalar ts = sample_time ? *sample_time : Scalar(1);
  if (sample_time) Ac.topLeftCorner(r, r).setIdentity();
  Ac.topRightCorner(r, n) = -ts * Cs;
  Ac.bottomLeftCorner(n, r) = -Bu * servo.Ki;
  Ac.bottomRightCorner(n, n) = A - L * C - Bu * servo.Kx;
  Bc.topLeftCorner(r, r).setIdentity();
  Bc.topLeftCorner(r, r) *= ts;
  Bc.bottomRightCorner(n, p) = L;
  Cc << -servo.Ki, -servo.Kx;
  return StateSpace<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>(Ac, Bc, Cc, Dyn::Zero(m, r + p));
}

}  // namespace tfc
