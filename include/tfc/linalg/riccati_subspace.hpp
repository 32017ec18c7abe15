#pragma once
/// \file
/// What the CARE and DARE solvers share: the extended (2n + m) pencil compressed to 2n
/// without R^-1 (Van Dooren 1981, the method of SLICOT's SB02OD), the verdict on the
/// spectrum of a Hamiltonian or symplectic problem, and the solution X = U21 U11^-1 from
/// a basis [U11; U21] of its stable subspace.

#include <Eigen/LU>
#include <Eigen/QR>
#include <complex>
#include <limits>
#include <string>

#include "tfc/core/error.hpp"
#include "tfc/core/state_space.hpp"
#include "tfc/core/types.hpp"
#include "tfc/linalg/ordered_qz.hpp"
#include "tfc/linalg/riccati_doubling.hpp"
#include "tfc/linalg/riccati.hpp"

namespace tfc::detail {

/// The scale SB02OD gives the weights: ||Q||_1 + ||R||_1 + ||N||_1 (1 if all vanish).
template <typename Scalar>
Scalar weight_scale(const DynamicMatrix<Scalar>& Q, const DynamicMatrix<Scalar>& R, const DynamicMatrix<Scalar>& N) {
  const auto norm1 = [](const DynamicMatrix<Scalar>& M) {
    return M.size() ? M.cwiseAbs().colwise().sum().maxCoeff() : Scalar(0);
  };
  const Scalar s = norm1(Q) + norm1(R) + norm1(N);
  return s > 0 ? s : Scalar(1);
}

template <typename Scalar>
struct Pencil {
  DynamicMatrix<Scalar> A, E;  ///< A - lambda E, 2n x 2n
};

/// The extended pencil of the CARE (discrete = false) or the DARE (discrete = true),
///   continuous  [A 0 B; -Q -A^T -N; N^T B^T R] - s [I 0 0; 0 I 0; 0 0 0],
///   discrete    [A 0 B; -Q I -N; N^T 0 R]      - z [I 0 0; 0 A^T 0; 0 -B^T 0],
/// compressed to 2n: an orthogonal W with W [B; -N; R] = [0; *] removes the input
/// columns, so R is used as it is, never inverted. An empty N is none.
/// Q, R and N enter divided by `weight_scale` (X scales with them: the solution of the
/// pencil is X / weight_scale), as SB02OD scales them to unit total 1-norm.
template <typename Scalar>
Pencil<Scalar> compressed_riccati_pencil(bool discrete, const DynamicMatrix<Scalar>& A,
                                         const DynamicMatrix<Scalar>& B, const DynamicMatrix<Scalar>& Q,
                                         const DynamicMatrix<Scalar>& R, const DynamicMatrix<Scalar>& N,
                                         Scalar weight_scale) {
  using Mat = DynamicMatrix<Scalar>;
  const Eigen::Index n = A.rows(), m = B.cols();
  const Scalar w = Scalar(1) / weight_scale;
  Mat inputs(2 * n + m, m);
  inputs << B, (N.size() ? Mat(-w * N) : Mat::Zero(n, m)), w * R;
  Mat L = Mat::Zero(2 * n + m, 2 * n), M = Mat::Zero(2 * n + m, 2 * n);
  L.topLeftCorner(n, n) = A;
  L.block(n, 0, n, n) = -w * Q;
  if (N.size()) L.bottomLeftCorner(m, n) = w * N.transpose();
  M.topLeftCorner(n, n).setIdentity();
  if (discrete) {
    L.block(n, n, n, n).setIdentity();
    M.block(n, n, n, n) = A.transpose();
    M.bottomRightCorner(m, n) = -B.transpose();
  } else {
    L.block(n, n, n, n) = -A.transpose();
    L.bottomRightCorner(m, n) = B.transpose();
    M.block(n, n, n, n).setIdentity();
  }
  // Householder QR of the input columns: rows m.. of Q^T annihilate them.
  const Eigen::HouseholderQR<Mat> qr(inputs);
  L.applyOnTheLeft(qr.householderQ().transpose());
  M.applyOnTheLeft(qr.householderQ().transpose());
  return {L.bottomRows(2 * n), M.bottomRows(2 * n)};
}

/// The PBH diagnosis behind every refusal: throws not_stabilisable, naming the mode, if
/// (A, B) has an uncontrollable eigenvalue with Re >= 0 (continuous) or |z| >= 1 (discrete).
template <typename MatA, typename MatB>
void require_stabilisable(const MatA& A, const MatB& B, bool discrete) {
  using Scalar = typename MatA::Scalar;
  const auto modes = uncontrollable_modes<Scalar>(A, B, !discrete, default_rank_tolerance<Scalar>(A.rows()));
  for (const auto& mode : modes) {
    if (discrete && std::abs(mode.eigenvalue) < Scalar(1) - default_rank_tolerance<Scalar>(A.rows())) continue;
    throw RiccatiError(ErrorCode::not_stabilisable,
                       concat("(A, B) is not stabilisable: the eigenvalue ", mode.eigenvalue.real(),
                              (mode.eigenvalue.imag() < 0 ? " - " : " + "), std::abs(mode.eigenvalue.imag()),
                              "i of A has ", discrete ? "|z| >= 1" : "Re >= 0",
                              " and is uncontrollable (PBH: sigma_min([A - lambda I, B]) / ||[A B]|| = ",
                              mode.relative_singular_value, ")"));
  }
}

template <typename MatA, typename MatB>
[[noreturn]] void throw_no_stabilising_solution(const MatA& A, const MatB& B, bool discrete, const std::string& why) {
  require_stabilisable(A, B, discrete);
  throw RiccatiError(ErrorCode::no_stabilising_solution,
                     concat(discrete ? "the DARE" : "the CARE", " has no stabilising solution: ", why));
}

/// The verdict on the 2n eigenvalues of a Hamiltonian (continuous) or symplectic
/// (discrete) problem, ordered with the `selected` stable ones first: none may lie within
/// `boundary` of the stability boundary, and exactly n must be stable.
template <typename Scalar, typename Eigenvalues, typename MatA, typename MatB>
void require_stable_split(const Eigenvalues& lambda, int selected, bool discrete, Scalar boundary, const MatA& A,
                          const MatB& B) {
  const Eigen::Index n = A.rows();
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    const std::complex<Scalar> z = lambda(i);
    const Scalar distance = discrete ? std::abs(std::abs(z) - Scalar(1)) : std::abs(z.real());
    if (distance <= boundary)
      throw_no_stabilising_solution(
          A, B, discrete,
          concat(discrete ? "the symplectic pencil" : "the Hamiltonian", " has the eigenvalue ", z.real(), " + ",
                 z.imag(), "i on (or within ", boundary, " of) the ", discrete ? "unit circle" : "imaginary axis",
                 "; typically (Q, A) has an unobservable mode there"));
  }
  if (selected != n)
    throw_no_stabilising_solution(A, B, discrete,
                                  concat("it has ", selected, " stable eigenvalues, not ", n));
}

/// X = U21 U11^-1 (symmetrised) from the basis [U11; U21] of the stable subspace. A U11
/// that is numerically singular leaves X undetermined to working precision.
template <typename Scalar>
DynamicMatrix<Scalar> solution_from_subspace(const DynamicMatrix<Scalar>& U1, const DynamicMatrix<Scalar>& A,
                                             const DynamicMatrix<Scalar>& B, bool discrete) {
  const char* equation = discrete ? "DARE" : "CARE";
  const Eigen::Index n = U1.cols();
  const Eigen::PartialPivLU<DynamicMatrix<Scalar>> lu(U1.topRows(n).transpose());
  const Scalar rcond = lu.rcond();
  if (!(rcond > Scalar(10) * std::numeric_limits<Scalar>::epsilon())) {
    require_stabilisable(A, B, discrete);  // an uncontrollable unstable mode makes U11 singular
    throw RiccatiError(ErrorCode::inaccurate_solution,
                       concat("the ", equation,
                              " solution cannot be computed to working precision: the stable subspace is "
                              "numerically not a graph (rcond(U11) = ",
                              rcond, "); the problem is too ill-conditioned"));
  }
  const DynamicMatrix<Scalar> X = lu.solve(U1.bottomRows(n).transpose()).transpose();
  return (X + X.transpose()) / Scalar(2);
}

/// Q + K^T R K - N K - K^T N^T: the weight of x in the cost of the loop u = -K x, the
/// constant term of a Newton step's Lyapunov (CARE) or Stein (DARE) equation.
template <typename Scalar>
DynamicMatrix<Scalar> closed_loop_cost_weight(const DynamicMatrix<Scalar>& Q, const DynamicMatrix<Scalar>& R,
                                              const DynamicMatrix<Scalar>& N, const DynamicMatrix<Scalar>& K) {
  DynamicMatrix<Scalar> C = Q + K.transpose() * R * K;
  if (N.size()) {
    const DynamicMatrix<Scalar> NK = N * K;
    C -= NK + NK.transpose();
  }
  return C;
}

/// The 2n generalised eigenvalues of an ordered QZ form, in its order (a 2 x 2 block's
/// pair as conjugates).
template <typename Qz>
Vector<std::complex<typename Qz::RealMatrix::Scalar>, Eigen::Dynamic> qz_eigenvalues(const Qz& qz) {
  const Eigen::Index size = qz.S.rows();
  Vector<std::complex<typename Qz::RealMatrix::Scalar>, Eigen::Dynamic> lambda(size);
  for (Eigen::Index i = 0; i < size;) {
    const Eigen::Index block = schur_block_size(qz.S, i);
    lambda(i) = qz_block_eigenvalue(qz.S, qz.T, i, block);
    if (block == 2) lambda(i + 1) = std::conj(lambda(i));
    i += block;
  }
  return lambda;
}

/// Van Dooren's method for the CARE (discrete = false) or the DARE (true): the weights
/// scaled, the extended pencil compressed, its QZ form ordered stable first (Re s < 0 or
/// |z| < 1), the verdict on its spectrum, P = U21 U11^-1 scaled back, and the closed-loop
/// poles. The residual and the refinement are the caller's.
template <typename Scalar>
RiccatiResult<Scalar, Eigen::Dynamic> solve_by_pencil(bool discrete, const DynamicMatrix<Scalar>& A,
                                                      const DynamicMatrix<Scalar>& B, const DynamicMatrix<Scalar>& Q,
                                                      const DynamicMatrix<Scalar>& R, const DynamicMatrix<Scalar>& N,
                                                      Scalar imaginary_axis_tolerance) {
  const Eigen::Index n = A.rows();
  const Scalar scale_weights = weight_scale(Q, R, N);
  const Pencil<Scalar> pencil = compressed_riccati_pencil<Scalar>(discrete, A, B, Q, R, N, scale_weights);
  const auto qz = ordered_qz(pencil.A, pencil.E, [discrete](const std::complex<Scalar>& z) {
    return discrete ? std::abs(z) < Scalar(1) : z.real() < Scalar(0);
  });
  const Vector<std::complex<Scalar>, Eigen::Dynamic> lambda = qz_eigenvalues(qz);
  // The boundary: on the unit circle the distance ||z| - 1| is already relative (2n times
  // the tolerance); off the imaginary axis Re s is measured against ||A_p|| / ||E_p||.
  const auto norm_inf = [](const DynamicMatrix<Scalar>& M) { return M.cwiseAbs().rowwise().sum().maxCoeff(); };
  const Scalar scale = discrete ? Scalar(2 * n)
                                : norm_inf(pencil.A) / std::max(norm_inf(pencil.E), std::numeric_limits<Scalar>::min());
  require_stable_split(lambda, qz.selected, discrete, imaginary_axis_tolerance * scale, A, B);
  RiccatiResult<Scalar, Eigen::Dynamic> result;
  result.method = RiccatiMethod::extended_pencil;
  result.P = scale_weights * solution_from_subspace<Scalar>(DynamicMatrix<Scalar>(qz.Z.leftCols(n)), A, B, discrete);
  result.closed_loop_poles = lambda.head(n);
  return result;
}

[[noreturn]] inline void throw_inaccurate(const char* equation, double residual, double tolerance) {
  throw RiccatiError(ErrorCode::inaccurate_solution,
                     concat("the ", equation, " solution is inaccurate: relative residual ", residual,
                            " exceeds the tolerance ", tolerance,
                            " (the problem is ill-conditioned: check for nearly uncontrollable modes or widely "
                            "scaled Q and R)"));
}

/// The end of every method's X: a Newton step (refine(result)) when options.refine asks
/// for one, except on a doubling X already at rounding level (the limit of a converged
/// iteration, where a step adds nothing); then the refusal of an inaccurate X.
template <typename Scalar, typename Refine>
void finish_solution(RiccatiResult<Scalar, Eigen::Dynamic>& result, RiccatiMethod method,
                     const RiccatiOptions& options, const char* equation, Refine&& refine) {
  const bool at_rounding = method == RiccatiMethod::doubling &&
                           result.relative_residual <= riccati_rounding_level<Scalar>(result.P.rows());
  if (options.refine && !at_rounding) refine(result);
  if (!result.P.allFinite() || !(result.relative_residual <= Scalar(options.residual_tolerance)))
    throw_inaccurate(equation, double(result.relative_residual), options.residual_tolerance);
}

[[noreturn]] inline void throw_no_convergence(const char* equation) {
  throw RiccatiError(ErrorCode::solver_failure,
                     concat("the ", equation, " doubling iteration did not reach a stabilising solution in ",
                            doubling_max_iterations,
                            " steps (eigenvalues near the stability boundary, or none that stabilises); the "
                            "method 'automatic' then uses the Schur or QZ methods, which give the verdict"));
}

// Compiled once with the CARE solver (TFC_PRECOMPILED_RICCATI, tfc/linalg/care.hpp); the
// DARE's unit shares it.
#if defined(TFC_PRECOMPILED_RICCATI) && !defined(TFC_RICCATI_UNIT_CARE)
extern template RiccatiResult<double, Eigen::Dynamic> solve_by_pencil<double>(
    bool, const DynamicMatrix<double>&, const DynamicMatrix<double>&, const DynamicMatrix<double>&,
    const DynamicMatrix<double>&, const DynamicMatrix<double>&, double);
#endif

}  // namespace tfc::detail
