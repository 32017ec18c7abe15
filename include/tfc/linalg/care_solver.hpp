#pragma once
/// \file
/// The CARE solver behind tfc::care: the stabilising solution from the stable invariant
/// subspace of the Hamiltonian matrix (Laub's Schur method, real Schur form reordered)
/// or from the stable deflating subspace of the extended pencil (ordered QZ, no R^-1),
/// with symplectic balancing and an optional Newton-Kleinman step. Works on dynamic
/// matrices, so that one instance serves every size (docs/riccati.md).

#include <Eigen/Cholesky>
#include <cmath>
#include <complex>
#include <limits>

#include "tfc/core/checks.hpp"
#include "tfc/core/error.hpp"
#include "tfc/core/types.hpp"
#include "tfc/linalg/care.hpp"
#include "tfc/linalg/lyapunov.hpp"
#include "tfc/linalg/ordered_schur.hpp"
#include "tfc/linalg/riccati_doubling.hpp"
#include "tfc/linalg/riccati_problem.hpp"
#include "tfc/linalg/riccati_subspace.hpp"

namespace tfc {

namespace detail {

/// Powers of two d with diag(D, D^-1) balancing H = [[A, -G], [-Q, -A^T]]: raising d_i
/// by f scales column i of A and of Q up and row i of A and of G down (Parlett-Reinsch on
/// the Hamiltonian's structure, Benner 1998), Q_ii by f^2 and G_ii by f^-2. A scaling is
/// taken only when it lowers the sum of the two norms by 5 %, so the sweeps end.
template <typename MatA>
Vector<typename MatA::Scalar, MatA::RowsAtCompileTime> symplectic_balance(const MatA& A, const MatA& G,
                                                                          const MatA& Q) {
  using Scalar = typename MatA::Scalar;
  const Eigen::Index n = A.rows();
  Vector<Scalar, MatA::RowsAtCompileTime> d = Vector<Scalar, MatA::RowsAtCompileTime>::Ones(n);
  MatA a = A, g = G, q = Q;
  for (int sweep = 0; sweep < 40; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Scalar qii = std::abs(q(i, i)), gii = std::abs(g(i, i));
      const Scalar up = a.col(i).cwiseAbs().sum() - std::abs(a(i, i)) + q.col(i).cwiseAbs().sum() - qii;
      const Scalar down = a.row(i).cwiseAbs().sum() - std::abs(a(i, i)) + g.row(i).cwiseAbs().sum() - gii;
      if (!(up + qii > 0) || !(down + gii > 0)) continue;
      int e = 0;
      std::frexp(std::sqrt((down + gii) / (up + qii)), &e);
      if (e >= -1 && e <= 1) continue;  // already within a factor of about two
      const Scalar f = std::ldexp(Scalar(1), e);
      if (!(up * f + qii * f * f + down / f + gii / (f * f) < Scalar(0.95) * (up + qii + down + gii))) continue;
      a.col(i) *= f;
      a.row(i) /= f;
      q.col(i) *= f;
      q.row(i) *= f;
      g.col(i) /= f;
      g.row(i) /= f;
      d(i) *= f;
      changed = true;
    }
    if (!changed) break;
  }
  return d;
}

/// Laub's method: the 2n x 2n Hamiltonian of A - B R^-1 N^T and Q - N R^-1 N^T (the cross
/// weight folded in), balanced, its real Schur form ordered stable first.
template <typename Scalar>
RiccatiResult<Scalar, Eigen::Dynamic> care_by_hamiltonian(const CareProblem<Scalar>& p,
                                                          const RiccatiOptions& options) {
  using Mat = DynamicMatrix<Scalar>;
  const Eigen::Index n = p.A.rows();
  Mat A = p.A, Q = p.Q;
  if (p.N.size() != 0) {
    const Mat RinvNt = p.R_chol.solve(p.N.transpose());
    A -= p.B * RinvNt;
    Q -= p.N * RinvNt;
    Q = (Q + Q.transpose()) / Scalar(2);
  }
  const Mat G = p.B * p.R_chol.solve(p.B.transpose());
  Vector<Scalar, Eigen::Dynamic> d = Vector<Scalar, Eigen::Dynamic>::Ones(n);
  if (options.balance) d = symplectic_balance(A, G, Q);
  const auto Dinv = d.cwiseInverse().asDiagonal();
  Mat H(2 * n, 2 * n);
  H << Dinv * A * d.asDiagonal(), -(Dinv * G * Dinv), -(d.asDiagonal() * Q * d.asDiagonal()),
      -(Dinv * A * d.asDiagonal()).transpose();
  const Scalar h_norm = H.cwiseAbs().rowwise().sum().maxCoeff();

  const auto schur = ordered_schur(H, [](const std::complex<Scalar>& z) { return z.real() < 0; });
  Vector<std::complex<Scalar>, Eigen::Dynamic> lambda(2 * n);
  for (Eigen::Index i = 0; i < 2 * n; ++i) lambda(i) = schur.eigenvalue(i);
  require_stable_split(lambda, schur.selected, false, Scalar(options.imaginary_axis_tolerance) * h_norm, p.A, p.B);

  RiccatiResult<Scalar, Eigen::Dynamic> result;
  result.method = RiccatiMethod::hamiltonian;
  result.P = Dinv * solution_from_subspace<Scalar>(schur.U.leftCols(n), p.A, p.B, false) * Dinv;
  result.closed_loop_poles = lambda.head(n);
  return result;
}

/// One Newton-Kleinman step from X: the cost of the closed loop A - B K(X),
/// (A - BK)^T X1 + X1 (A - BK) + Q + K^T R K - N K - K^T N^T = 0. Kept when it lowers the
/// residual and keeps A - B K(X1) Hurwitz.
template <typename Scalar>
void refine_care(const CareProblem<Scalar>& p, RiccatiResult<Scalar, Eigen::Dynamic>& result) {
  using Mat = DynamicMatrix<Scalar>;
  const Mat K = p.gain(result.P);
  const Mat C = closed_loop_cost_weight(p.Q, p.R, p.N, K);
  const Mat X1 = lyapunov(Mat(p.A - p.B * K), C);
  const Scalar residual1 = p.relative_residual(X1);
  if (!(residual1 < result.relative_residual)) return;
  Vector<std::complex<Scalar>, Eigen::Dynamic> poles;
  if (!schur_eigenvalues(Mat(p.A - p.B * p.gain(X1)), poles) || !(poles.real().array() < Scalar(0)).all()) return;
  result.P = X1;
  result.relative_residual = residual1;
  result.closed_loop_poles = poles;
  result.refined = true;
}

}  // namespace detail

// GCC 12 reports a false -Warray-bounds on Eigen's vectorised loads for 1x1 fixed-size
// matrices (the scalar CARE); the loads are guarded by Eigen's size logic.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif

namespace detail {

/// The solver behind tfc::care, on dynamic matrices: one instance serves every size, so a
/// unit that designs at three sizes compiles the Eigen decompositions once, not three times.
/// Shapes are checked by the front end; here the values are checked and the CARE solved.
/// Declared `extern` when TFC_PRECOMPILED_RICCATI is defined (tfc/linalg/care.hpp).
template <typename Scalar>
RiccatiResult<Scalar, Eigen::Dynamic> care_solve(const DynamicMatrix<Scalar>& A, const DynamicMatrix<Scalar>& B,
                                                 const DynamicMatrix<Scalar>& Q_in, const DynamicMatrix<Scalar>& R_in,
                                                 const DynamicMatrix<Scalar>& N, const RiccatiOptions& options) {
  using Mat = DynamicMatrix<Scalar>;
  require_riccati_values(false, A, B, Q_in, R_in, N);
  const Mat Q = (Q_in + Q_in.transpose()) / Scalar(2), R = (R_in + R_in.transpose()) / Scalar(2);
  const CareProblem<Scalar> problem{{A, B, Q, R, N}, Eigen::LLT<Mat>(R)};
  const Scalar axis_tolerance = Scalar(options.imaginary_axis_tolerance);

  const auto solve_by = [&](RiccatiMethod method) {
    RiccatiResult<Scalar, Eigen::Dynamic> result;
    if (method == RiccatiMethod::doubling) {
      auto doubled = care_by_doubling(problem, axis_tolerance);
      if (!doubled) throw_no_convergence("CARE");
      result = doubled->template result<Eigen::Dynamic>();
    } else {
      result = method == RiccatiMethod::extended_pencil ? solve_by_pencil(false, A, B, Q, R, N, axis_tolerance)
                                                        : care_by_hamiltonian(problem, options);
      result.relative_residual = problem.relative_residual(result.P);
    }
    finish_solution(result, method, options, "CARE", [&](auto& r) { refine_care(problem, r); });
    return result;
  };
  if (options.method != RiccatiMethod::automatic) return solve_by(options.method);
  // Automatic: the doubling (the fastest) and then the Hamiltonian when R is well
  // conditioned; the pencil when it is not, or when the Hamiltonian's answer is inaccurate
  // (a bad scaling that balancing cannot mend, CAREX 2.6). The doubling gives no verdict:
  // where it fails the Schur methods judge. A verdict on the spectrum (not stabilisable,
  // eigenvalues on the axis) is a property of the problem, not of the method: no retry.
  if (problem.R_chol.rcond() < Scalar(options.pencil_below_rcond)) return solve_by(RiccatiMethod::extended_pencil);
  try {
    return solve_by(RiccatiMethod::doubling);
  } catch (const RiccatiError&) {
  }
  try {
    return solve_by(RiccatiMethod::hamiltonian);
  } catch (const RiccatiError& e) {
    if (e.code() != ErrorCode::inaccurate_solution && e.code() != ErrorCode::solver_failure) throw;
    require_stabilisable(A, B, false);
    const RiccatiError first = e;
    try {
      return solve_by(RiccatiMethod::extended_pencil);
    } catch (const RiccatiError& second) {
      if (second.code() == ErrorCode::solver_failure) throw first;  // the more telling of the two
      throw;
    }
  }
}

}  // namespace detail

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace tfc
