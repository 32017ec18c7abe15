#pragma once
/// \file
/// The DARE solver behind tfc::dare: the stabilising solution from the stable deflating
/// subspace of the symplectic extended pencil (Van Dooren 1981, SLICOT's SB02OD), ordered
/// QZ, weights scaled to unit norm, and an optional Newton-Hewer step. Works on dynamic
/// matrices, so that one instance serves every size (docs/riccati.md).

#include <Eigen/LU>
#include <complex>
#include <limits>

#include "tfc/core/checks.hpp"
#include "tfc/core/error.hpp"
#include "tfc/core/types.hpp"
#include "tfc/linalg/dare.hpp"
#include "tfc/linalg/lyapunov.hpp"
#include "tfc/linalg/riccati_doubling.hpp"
#include "tfc/linalg/riccati_problem.hpp"
#include "tfc/linalg/riccati_subspace.hpp"

namespace tfc::detail {

/// One Newton-Hewer step; false if it was not kept.
template <typename Scalar>
bool newton_hewer_step(const DareProblem<Scalar>& p, RiccatiResult<Scalar, Eigen::Dynamic>& result) {
  using Mat = DynamicMatrix<Scalar>;
  const Mat K = p.gain(result.P);
  const Mat C = closed_loop_cost_weight(p.Q, p.R, p.N, K);
  const Mat X1 = stein(Mat(p.A - p.B * K), C);
  if (!X1.allFinite()) return false;
  Scalar residual1;
  Mat K1;
  try {
    residual1 = p.relative_residual(X1);
    K1 = p.gain(X1);
  } catch (const RiccatiError&) {
    return false;
  }
  if (!(residual1 < result.relative_residual)) return false;
  Vector<std::complex<Scalar>, Eigen::Dynamic> poles;
  if (!schur_eigenvalues(Mat(p.A - p.B * K1), poles) || !(poles.cwiseAbs().array() < Scalar(1)).all()) return false;
  result.P = X1;
  result.relative_residual = residual1;
  result.closed_loop_poles = poles;
  result.refined = true;
  return true;
}

/// Newton-Hewer steps from X: the cost of the closed loop A - B K(X),
/// (A - BK)^T X1 (A - BK) - X1 + Q + K^T R K - N K - K^T N^T = 0. A step is kept when it
/// lowers the residual and keeps A - B K(X1) Schur stable; steps are repeated while the
/// residual falls and is above rounding, at most 20 (a badly scaled problem, DAREX 2.5,
/// starts far from X and needs several; a small residual alone does not show that).
template <typename Scalar>
void refine_dare(const DareProblem<Scalar>& p, RiccatiResult<Scalar, Eigen::Dynamic>& result) {
  for (int step = 0; step < 20; ++step) {
    if (!newton_hewer_step(p, result)) return;  // not kept: the residual did not fall
    if (result.relative_residual <= Scalar(100) * std::numeric_limits<Scalar>::epsilon()) return;
  }
}

// GCC 12 reports a false -Warray-bounds on Eigen's vectorised loads for 1x1 fixed-size
// matrices (the scalar DARE); the loads are guarded by Eigen's size logic.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif

/// The solver behind tfc::dare, on dynamic matrices. Declared `extern` when
/// TFC_PRECOMPILED_RICCATI is defined (tfc/linalg/dare.hpp).
template <typename Scalar>
RiccatiResult<Scalar, Eigen::Dynamic> dare_solve(const DynamicMatrix<Scalar>& A, const DynamicMatrix<Scalar>& B,
                                                 const DynamicMatrix<Scalar>& Q_in, const DynamicMatrix<Scalar>& R_in,
                                                 const DynamicMatrix<Scalar>& N, const RiccatiOptions& options) {
  using Mat = DynamicMatrix<Scalar>;
  require_riccati_values(true, A, B, Q_in, R_in, N);
  if (options.method == RiccatiMethod::hamiltonian)
    throw InputError(ErrorCode::invalid_argument,
                     "tfc::dare: the method 'hamiltonian' is for the CARE; the DARE is solved by doubling or on its pencil");
  const Mat Q = (Q_in + Q_in.transpose()) / Scalar(2), R = (R_in + R_in.transpose()) / Scalar(2);
  const DareProblem<Scalar> problem{{A, B, Q, R, N}};
  const Scalar axis_tolerance = Scalar(options.imaginary_axis_tolerance);
  const Eigen::LLT<Mat> R_chol(R);  // the doubling's R^-1; R may be singular for the pencil

  const auto solve_by = [&](RiccatiMethod method) {
    RiccatiResult<Scalar, Eigen::Dynamic> result;
    if (method == RiccatiMethod::doubling) {
      if (R_chol.info() != Eigen::Success)
        throw InputError(ErrorCode::not_positive_definite,
                         "tfc::dare: the method 'doubling' forms R^-1, and R is singular; use 'extended_pencil'");
      auto doubled = dare_by_doubling(problem, R_chol, axis_tolerance);
      if (!doubled) throw_no_convergence("DARE");
      result = doubled->template result<Eigen::Dynamic>();
    } else {
      result = solve_by_pencil(true, A, B, Q, R, N, axis_tolerance);
      result.relative_residual = problem.relative_residual(result.P);
    }
    finish_solution(result, method, options, "DARE", [&](auto& r) { refine_dare(problem, r); });
    return result;
  };
  if (options.method != RiccatiMethod::automatic) return solve_by(options.method);
  // Automatic: the doubling when R is well conditioned, else or where it fails the pencil,
  // which also gives the verdict on the spectrum.
  if (R_chol.info() == Eigen::Success && R_chol.rcond() >= Scalar(options.pencil_below_rcond)) {
    try {
      return solve_by(RiccatiMethod::doubling);
    } catch (const RiccatiError&) {
    }
  }
  return solve_by(RiccatiMethod::extended_pencil);
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace tfc::detail
