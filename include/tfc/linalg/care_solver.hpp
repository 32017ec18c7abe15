#pragma once
/// \file
/// The CARE solver behind tfc::care: the stabilising solution from the stable invariant
/// subspace of the Hamiltonian matrix (Laub's Schur method) with symplectic balancing and
/// an optional Newton-Kleinman refinement step. Works on dynamic matrices, so that one
/// instance serves every size (docs/riccati.md, docs/development.md).

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <complex>
#include <limits>

#include "tfc/core/checks.hpp"
#include "tfc/core/error.hpp"
#include "tfc/core/state_space.hpp"
#include "tfc/core/types.hpp"
#include "tfc/linalg/care.hpp"
#include "tfc/linalg/lyapunov.hpp"
#include "tfc/linalg/ordered_schur.hpp"

namespace tfc {

namespace detail {

template <typename MatA, typename MatP>
typename MatA::Scalar care_relative_residual(const MatA& A, const MatA& G, const MatA& Q,
                                             const MatP& P) {
  using Scalar = typename MatA::Scalar;
  const MatA AtP = A.transpose() * P;
  const MatA PGP = P * G * P;
  const Scalar denom = Scalar(2) * AtP.norm() + PGP.norm() + Q.norm();
  const Scalar res = (AtP + AtP.transpose() - PGP + Q).norm();
  return denom > 0 ? res / denom : res;
}

/// Powers of two d with diag(D, D^-1) balancing H = [[A, -G], [-Q, -A^T]]: raising d_i
/// scales column i of A and of Q up and row i of A and of G down (Parlett-Reinsch on
/// the Hamiltonian's structure, Benner 1998).
template <typename MatA>
Vector<typename MatA::Scalar, MatA::RowsAtCompileTime> symplectic_balance(const MatA& A,
                                                                          const MatA& G,
                                                                          const MatA& Q) {
  using Scalar = typename MatA::Scalar;
  const Eigen::Index n = A.rows();
  Vector<Scalar, MatA::RowsAtCompileTime> d = Vector<Scalar, MatA::RowsAtCompileTime>::Ones(n);
  MatA a = A, g = G, q = Q;
  for (int sweep = 0; sweep < 40; ++sweep) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Scalar up = a.col(i).cwiseAbs().sum() - std::abs(a(i, i)) + q.col(i).cwiseAbs().sum();
      const Scalar down = a.row(i).cwiseAbs().sum() - std::abs(a(i, i)) + g.row(i).cwiseAbs().sum();
      if (!(up > 0) || !(down > 0)) continue;
      int e = 0;
      std::frexp(std::sqrt(down / up), &e);
      if (e >= -1 && e <= 1) continue;  // already within a factor of about two
      const Scalar f = std::ldexp(Scalar(1), e);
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

template <typename MatA, typename MatB>
[[noreturn]] void throw_no_stabilising_solution(const MatA& A, const MatB& B,
                                                const std::string& why) {
  using Scalar = typename MatA::Scalar;
  const auto modes = uncontrollable_modes<Scalar>(A, B, true, default_rank_tolerance<Scalar>(A.rows()));
  if (!modes.empty()) {
    const auto& mode = modes.front();
    throw RiccatiError(ErrorCode::not_stabilisable,
                       concat("(A, B) is not stabilisable: the eigenvalue ", mode.eigenvalue.real(),
                              (mode.eigenvalue.imag() < 0 ? " - " : " + "),
                              std::abs(mode.eigenvalue.imag()),
                              "i of A has Re >= 0 and is uncontrollable (PBH: sigma_min([A - "
                              "lambda I, B]) / ||[A B]|| = ",
                              mode.relative_singular_value, ")"));
  }
  throw RiccatiError(ErrorCode::no_stabilising_solution,
                     concat("the CARE has no stabilising solution: ", why));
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
/// Declared `extern` when TFC_PRECOMPILED_RICCATI is defined (end of this file).
template <typename Scalar>
CareResult<Scalar, Eigen::Dynamic> care_solve(const DynamicMatrix<Scalar>& A_in,
                                              const DynamicMatrix<Scalar>& B,
                                              const DynamicMatrix<Scalar>& Q_in,
                                              const DynamicMatrix<Scalar>& R_in,
                                              const DynamicMatrix<Scalar>& N_in,
                                              const CareOptions& options) {
  using MatN = DynamicMatrix<Scalar>;
  using Complex = std::complex<Scalar>;

  const Eigen::Index n = A_in.rows();
  detail::require_finite("A", A_in, "B", B, "Q", Q_in, "R", R_in, "N", N_in);
  // Q need only be symmetric: positive semidefiniteness is sufficient for a stabilising
  // solution, not necessary (an H-infinity problem's Q is indefinite). The verdict comes
  // from the Hamiltonian's spectrum and its stable subspace below.
  detail::require_symmetric("Q", Q_in, ErrorCode::invalid_argument, "(it may be indefinite)");
  detail::require_spd("R", R_in);

  const MatN R = (R_in + R_in.transpose()) / Scalar(2);
  const Eigen::LLT<MatN> R_chol(R);
  // A cross weight x^T N u (MATLAB's lqr) is the CARE of A - B R^-1 N^T and
  // Q - N R^-1 N^T: the same P, with K = R^-1 (B^T P + N^T).
  MatN A = A_in, Q = (Q_in + Q_in.transpose()) / Scalar(2);
  if (N_in.size() != 0) {
    const MatN RinvNt = R_chol.solve(N_in.transpose());
    A -= B * RinvNt;
    Q -= N_in * RinvNt;
    Q = (Q + Q.transpose()) / Scalar(2);
  }
  const MatN G = B * R_chol.solve(B.transpose());
  Vector<Scalar, Eigen::Dynamic> d = Vector<Scalar, Eigen::Dynamic>::Ones(n);
  if (options.balance) d = detail::symplectic_balance(A, G, Q);
  const auto Dinv = d.cwiseInverse().asDiagonal();
  const MatN Ab = Dinv * A * d.asDiagonal();
  const MatN Gb = Dinv * G * Dinv;
  const MatN Qb = d.asDiagonal() * Q * d.asDiagonal();

  MatN H(2 * n, 2 * n);
  H << Ab, -Gb, -Qb, -Ab.transpose();
  const Scalar h_norm = H.cwiseAbs().rowwise().sum().maxCoeff();

  const auto schur = ordered_schur(H, [](const Complex& z) { return z.real() < 0; });
  const Scalar axis = Scalar(options.imaginary_axis_tolerance) * h_norm;
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    const Complex z = schur.T(i, i);
    if (std::abs(z.real()) <= axis)
      detail::throw_no_stabilising_solution(
          A, B,
          detail::concat("the Hamiltonian matrix has the eigenvalue ", z.real(), " + ", z.imag(),
                         "i on (or within ", options.imaginary_axis_tolerance,
                         " ||H|| of) the imaginary axis; typically (Q, A) has an unobservable "
                         "mode on the imaginary axis"));
  }
  if (schur.selected != n)
    detail::throw_no_stabilising_solution(
        A, B, detail::concat("the Hamiltonian has ", schur.selected, " stable eigenvalues, not ", n));

  using ComplexN = Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic>;
  const ComplexN U11 = schur.U.topLeftCorner(n, n);
  const ComplexN U21 = schur.U.bottomLeftCorner(n, n);
  const Eigen::PartialPivLU<ComplexN> lu(U11.transpose());
  const Scalar rcond = lu.rcond();
  if (!(rcond > Scalar(10) * std::numeric_limits<Scalar>::epsilon()))
    detail::throw_no_stabilising_solution(
        A, B, detail::concat("the stable invariant subspace is not a graph (rcond(U11) = ", rcond,
                             ")"));
  const MatN Pb = lu.solve(U21.transpose()).transpose().real();

  CareResult<Scalar, Eigen::Dynamic> result;
  result.P = Dinv * ((Pb + Pb.transpose()) / Scalar(2)) * Dinv;
  result.closed_loop_poles = schur.T.diagonal().head(n);
  result.relative_residual = detail::care_relative_residual(A, G, Q, result.P);

  if (options.refine) {
    const MatN Acl = A - G * result.P;
    const MatN P1 = lyapunov(Acl, MatN(Q + result.P * G * result.P));
    const Scalar residual1 = detail::care_relative_residual(A, G, Q, P1);
    if (residual1 < result.relative_residual) {
      // Kept only if it is still the stabilising solution: A - G P1 Hurwitz. The poles
      // reported are then those of the refined P.
      Eigen::ComplexEigenSolver<MatN> poles(MatN(A - G * P1), false);
      if (poles.info() == Eigen::Success && (poles.eigenvalues().real().array() < Scalar(0)).all()) {
        result.P = P1;
        result.relative_residual = residual1;
        result.closed_loop_poles = poles.eigenvalues();
        result.refined = true;
      }
    }
  }
  if (!result.P.allFinite() || !(result.relative_residual <= Scalar(options.residual_tolerance)))
    throw RiccatiError(ErrorCode::inaccurate_solution,
                       detail::concat("the CARE solution is inaccurate: relative residual ",
                                      result.relative_residual, " exceeds the tolerance ",
                                      options.residual_tolerance,
                                      " (the problem is ill-conditioned: check for nearly "
                                      "uncontrollable modes or widely scaled Q and R)"));
  return result;
}

}  // namespace detail

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace tfc
