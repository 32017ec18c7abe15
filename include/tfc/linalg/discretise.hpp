#pragma once
/// \file
/// A continuous model sampled every T, exactly, each by one matrix exponential of a block
/// matrix (Eigen's MatrixFunctions: Higham's scaling and squaring with Pade):
///  - the input held over the period (a zero-order hold), x[k+1] = Phi x[k] + Gamma u[k]:
///    exp([A B; 0 0] T) = [Phi Gamma; 0 I];
///  - white noise of intensity W (E[w(t) w(s)^T] = W delta(t - s)) through x' = A x + w: the
///    covariance it adds over a period, Qd = int_0^T e^{A s} W e^{A^T s} ds, by Van Loan's
///    method ("Computing integrals involving the matrix exponential", IEEE TAC 23, 1978):
///    exp([-A W; 0 A^T] T) = [. Phi^-1 Qd; 0 Phi^T].

#include <Eigen/Core>

#include "tfc/core/checks.hpp"

namespace tfc {

struct Sampled {
  Eigen::MatrixXd Phi, Gamma;
};

/// Phi = e^{A T}, Gamma = int_0^T e^{A s} ds B (B may have no columns).
Sampled sample_hold(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double T);
/// Qd = int_0^T e^{A s} W e^{A^T s} ds, symmetrised (W: the noise's intensity, n x n).
Eigen::MatrixXd sampled_noise(const Eigen::MatrixXd& A, const Eigen::MatrixXd& W, double T);

}  // namespace tfc

// Compiled once with the engines (TFC_PRECOMPILED_ENGINES, src/engines.cpp): the matrix
// exponential's instantiation costs every unit that includes this some seconds.
#if !defined(TFC_PRECOMPILED_ENGINES) || defined(TFC_INSTANTIATE_ENGINES)
#include <unsupported/Eigen/MatrixFunctions>
#ifdef TFC_INSTANTIATE_ENGINES
#define TFC_DISCRETISE_INLINE
#else
#define TFC_DISCRETISE_INLINE inline
#endif
namespace tfc {

TFC_DISCRETISE_INLINE Sampled sample_hold(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double T) {
  const Eigen::Index n = A.rows(), m = B.cols();
  detail::require_shape("A", A, n, n, "A must be square");
  detail::require_shape("B", B, n, m, "B needs one row per state");
  if (!(T > 0) || !std::isfinite(T))
    throw InputError(ErrorCode::invalid_argument, detail::concat("sample_hold: the period must be > 0, got ", T));
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * T;
  M.topRightCorner(n, m) = B * T;
  const Eigen::MatrixXd E = M.exp();
  return {E.topLeftCorner(n, n), E.topRightCorner(n, m)};
}

TFC_DISCRETISE_INLINE Eigen::MatrixXd sampled_noise(const Eigen::MatrixXd& A, const Eigen::MatrixXd& W, double T) {
  const Eigen::Index n = A.rows();
  detail::require_shape("W", W, n, n, "the noise's intensity is states x states");
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -A * T;
  M.topRightCorner(n, n) = W * T;
  M.bottomRightCorner(n, n) = A.transpose() * T;
  const Eigen::MatrixXd E = M.exp();
  const Eigen::MatrixXd Qd = E.bottomRightCorner(n, n).transpose() * E.topRightCorner(n, n);
  return (Qd + Qd.transpose()) / 2;
}

}  // namespace tfc
#undef TFC_DISCRETISE_INLINE
#endif
