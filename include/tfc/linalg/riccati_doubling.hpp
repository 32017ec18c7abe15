#pragma once
/// \file
/// The structure-preserving doubling algorithm (SDA) for the CARE and the DARE: no
/// eigenvalue problem, only n x n LU factorisations and products, quadratically
/// convergent, and templated on the storage bound, so that a fixed-size design runs on
/// stack-stored matrices, without the heap. Chu, Fan, Lin & Wang 2004 (DARE) and Chu, Fan & Lin 2005 (CARE, after a Cayley
/// transform). Its answer is only a candidate: it is taken when it converged, its closed
/// loop is stable and its residual is small; otherwise the Schur and QZ methods decide
/// (docs/riccati.md).

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <complex>
#include <optional>

#include "tfc/core/error.hpp"
#include "tfc/core/types.hpp"
#include "tfc/linalg/ordered_schur.hpp"
#include "tfc/linalg/riccati.hpp"
#include "tfc/linalg/riccati_problem.hpp"

namespace tfc::detail {

/// Iterations of the doubling before it is given up: each doubles the number of steps of
/// the underlying fixed-point iteration, so 2^60 steps; a spectrum that needs more is
/// within rounding of the stability boundary, for the Schur methods to judge.
inline constexpr int doubling_max_iterations = 60;

/// Whether an LU factorisation is usable: its smallest pivot above n eps times its largest
/// (far cheaper than a condition estimate, and enough to keep a breakdown from passing).
template <typename Lu>
bool nonsingular_lu(const Lu& lu) {
  using Scalar = typename Lu::Scalar;
  const auto pivots = lu.matrixLU().diagonal().cwiseAbs();
  return pivots.minCoeff() > Scalar(lu.rows()) * std::numeric_limits<Scalar>::epsilon() * pivots.maxCoeff();
}

/// Twice a compile-time bound (Eigen::Dynamic stays unbounded).
constexpr int twice(int n) { return n == Eigen::Dynamic ? Eigen::Dynamic : 2 * n; }

/// V <- W^-1 [E G] (V: n x 2n) by Gaussian elimination with partial pivoting, in plain
/// loops, for the stack-stored sizes: at n <= 16 Eigen's blocked LU and triangular solves
/// cost more than their arithmetic (the link servo's doubling step, n = 3, went from
/// 0.3 us). False where a pivot is below n eps times the largest (as nonsingular_lu).
template <typename Mat, typename Wide>
bool solve_small(Mat W, const Mat& E, const Mat& G, Wide& V) {
  using Scalar = typename Mat::Scalar;
  const Eigen::Index n = W.rows();
  V.resize(n, 2 * n);
  V.leftCols(n) = E;
  V.rightCols(n) = G;
  Scalar largest = 0, smallest = std::numeric_limits<Scalar>::infinity();
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index p = k;
    for (Eigen::Index i = k + 1; i < n; ++i)
      if (std::abs(W(i, k)) > std::abs(W(p, k))) p = i;
    if (p != k) {
      W.row(k).swap(W.row(p));
      V.row(k).swap(V.row(p));
    }
    const Scalar pivot = W(k, k);
    largest = std::max(largest, std::abs(pivot));
    smallest = std::min(smallest, std::abs(pivot));
    if (!(pivot != 0)) return false;
    for (Eigen::Index i = k + 1; i < n; ++i) {
      const Scalar l = W(i, k) / pivot;
      if (l == 0) continue;
      for (Eigen::Index j = k + 1; j < n; ++j) W(i, j) -= l * W(k, j);
      for (Eigen::Index j = 0; j < 2 * n; ++j) V(i, j) -= l * V(k, j);
    }
  }
  if (!(smallest > Scalar(n) * std::numeric_limits<Scalar>::epsilon() * largest)) return false;
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    for (Eigen::Index j = 0; j < 2 * n; ++j) {
      Scalar v = V(k, j);
      for (Eigen::Index i = k + 1; i < n; ++i) v -= W(k, i) * V(i, j);
      V(k, j) = v / W(k, k);
    }
  }
  return true;
}

/// The doubling on a symplectic pencil in standard form, [E 0; -H I] - z [I G; 0 E^T]:
///   E <- E (I + G H)^-1 E,  G <- G + E (I + G H)^-1 G E^T,  H <- H + E^T H (I + G H)^-1 E.
/// H converges to the stabilising solution X (E to 0). False if I + G H becomes singular
/// or H does not settle to rounding within doubling_max_iterations.
template <typename Mat>
bool structured_doubling(Mat E, Mat G, Mat& H) {
  using Scalar = typename Mat::Scalar;
  const Scalar eps = std::numeric_limits<Scalar>::epsilon();
  const Eigen::Index n = E.rows();
  Scalar last_change = std::numeric_limits<Scalar>::infinity();
  for (int k = 0; k < doubling_max_iterations; ++k) {
    Mat W = Mat::Identity(n, n);
    W.noalias() += G * H;
    // V = W^-1 [E G], one solve with 2n right-hand sides (no inverse, no two products).
    Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, Mat::MaxRowsAtCompileTime,
                  twice(Mat::MaxRowsAtCompileTime)>
        V;
    if constexpr (Mat::MaxRowsAtCompileTime != Eigen::Dynamic) {
      if (!solve_small(W, E, G, V)) return false;
    } else {
      const Eigen::PartialPivLU<Mat> lu(W);
      if (!nonsingular_lu(lu)) return false;
      Mat EG(n, 2 * n);
      EG << E, G;
      V.noalias() = lu.solve(EG);
    }
    const auto V1 = V.leftCols(n), V2 = V.rightCols(n);
    const Mat dH = E.transpose() * (H * V1);
    G.noalias() += E * V2 * E.transpose();
    E = E * V1;
    H += dH;
    if (!H.allFinite()) return false;
    // Settled: the change (largest entry) is at rounding, or the next one, (change / last
    // change)^2 times this one by the quadratic convergence, would be; or the change
    // stopped falling once it was small (the rounding floor of an ill-conditioned X is
    // above eps ||X||). G and H are symmetric in exact arithmetic; H is made so at the end.
    const Scalar change = dH.cwiseAbs().maxCoeff(), size = H.cwiseAbs().maxCoeff(),
                 floor = Scalar(n) * eps * size;
    const bool settled = change <= floor || (k > 0 && change < last_change && change * (change / last_change) <= floor) ||
                         (change >= last_change && change <= std::sqrt(eps) * size);
    if (settled) {
      H = (H + H.transpose()).eval() / Scalar(2);
      return true;
    }
    last_change = change;
  }
  return false;
}

/// The relative residual of a solution at rounding level, below which a Newton step is
/// not tried: 10 n eps (the residual of a backward-stable method grows with n).
template <typename Scalar>
Scalar riccati_rounding_level(Eigen::Index n) {
  return Scalar(10) * Scalar(std::max<Eigen::Index>(n, 1)) * std::numeric_limits<Scalar>::epsilon();
}


/// The Cayley parameter gamma for the CARE's doubling: the geometric mean of the moduli of
/// the Hamiltonian's eigenvalues, |det H|^(1/2n), the value that best contracts a spectrum
/// spread evenly on a logarithmic scale ((lambda + gamma) / (lambda - gamma) maps the
/// left half-plane into the unit disc). Zero if H is singular (an eigenvalue at 0).
template <typename Mat>
typename Mat::Scalar cayley_parameter(const Mat& A, const Mat& G, const Mat& H) {
  using Scalar = typename Mat::Scalar;
  using Hamiltonian = WorkMatrix<Scalar, twice(Mat::MaxRowsAtCompileTime)>;
  const Eigen::Index n = A.rows();
  Hamiltonian hamiltonian(2 * n, 2 * n);
  hamiltonian << A, -G, -H, -A.transpose();
  const Eigen::PartialPivLU<Hamiltonian> lu(hamiltonian);
  Scalar log_det = 0;
  for (Eigen::Index i = 0; i < 2 * n; ++i) {
    const Scalar u = std::abs(lu.matrixLU()(i, i));
    if (!(u > 0)) return 0;
    log_det += std::log(u);
  }
  return std::exp(log_det / Scalar(2 * n));
}

/// The CARE A^T X + X A - X G X + H = 0 as a symplectic pencil in standard form: the
/// Cayley transform (Ham + gamma)(Ham - gamma)^-1 of its Hamiltonian, with
/// A_g = A - gamma I and W = A_g^T + H A_g^-1 G,
///   E0 = I + 2 gamma W^-T,  G0 = 2 gamma A_g^-1 G W^-1,  H0 = 2 gamma W^-1 H A_g^-1.
/// False if A_g or W is numerically singular.
template <typename Mat>
bool cayley_standard_form(const Mat& A, const Mat& G, const Mat& H, typename Mat::Scalar gamma, Mat& E0, Mat& G0,
                          Mat& H0) {
  using Scalar = typename Mat::Scalar;
  const Eigen::Index n = A.rows();
  const Mat I = Mat::Identity(n, n);
  const Mat A_g = A - gamma * I;
  const Eigen::PartialPivLU<Mat> lu_a(A_g);
  if (!nonsingular_lu(lu_a)) return false;
  const Mat Ag_inv = lu_a.inverse();
  const Mat Ag_inv_G = Ag_inv * G;
  const Mat W = A_g.transpose() + H * Ag_inv_G;
  const Eigen::PartialPivLU<Mat> lu_w(W);
  if (!nonsingular_lu(lu_w)) return false;
  const Mat W_inv = lu_w.inverse();
  E0 = I + Scalar(2) * gamma * W_inv.transpose();
  G0 = Scalar(2) * gamma * Ag_inv_G * W_inv;
  H0 = Scalar(2) * gamma * W_inv * H * Ag_inv;
  G0 = (G0 + G0.transpose()).eval() / Scalar(2);
  H0 = (H0 + H0.transpose()).eval() / Scalar(2);
  return true;
}

/// A - B R^-1 N^T, Q - N R^-1 N^T and B R^-1 B^T: the cross weight folded into A and Q.
template <typename Problem>
void fold_cross_weight(const Problem& p, const Eigen::LLT<typename Problem::WeightMatrix>& R_chol,
                       typename Problem::StateMatrix& A, typename Problem::StateMatrix& Q,
                       typename Problem::StateMatrix& G) {
  using StateMatrix = typename Problem::StateMatrix;
  A = p.A;
  Q = p.Q;
  if (p.N.size() != 0) {
    const auto Rinv_Nt = R_chol.solve(p.N.transpose()).eval();
    A -= p.B * Rinv_Nt;
    Q -= p.N * Rinv_Nt;
    Q = (Q + Q.transpose()).eval() / typename StateMatrix::Scalar(2);
  }
  G = p.B * R_chol.solve(p.B.transpose());
  G = (G + G.transpose()).eval() / typename StateMatrix::Scalar(2);
}

/// A solution by doubling, on the work matrices of the problem.
template <typename Scalar, int MaxSize>
struct DoublingSolution {
  WorkMatrix<Scalar, MaxSize> P;
  Eigen::Matrix<std::complex<Scalar>, Eigen::Dynamic, 1, Eigen::ColMajor, MaxSize, 1> closed_loop_poles;
  Scalar relative_residual = 0;

  /// As the result of tfc::care / tfc::dare, of N states (fixed or Eigen::Dynamic).
  template <int N>
  RiccatiResult<Scalar, N> result() const {
    return RiccatiResult<Scalar, N>{P, closed_loop_poles, relative_residual, false, RiccatiMethod::doubling};
  }
};

/// The doubling's X, checked: finite, a closed loop A - B K(X) strictly stable
/// (Re lambda < -boundary, or |lambda| < 1 - boundary); with its relative residual.
/// Nothing when the check fails.
template <typename Problem, typename Scalar = typename Problem::StateMatrix::Scalar,
          int MaxSize = Problem::StateMatrix::MaxRowsAtCompileTime>
std::optional<DoublingSolution<Scalar, MaxSize>> checked_doubling_solution(const Problem& p,
                                                                          const typename Problem::StateMatrix& X,
                                                                          bool discrete, Scalar boundary) {
  using StateMatrix = typename Problem::StateMatrix;
  if (!X.allFinite()) return std::nullopt;
  DoublingSolution<Scalar, MaxSize> solution;
  solution.P = X;
  const StateMatrix closed_loop = p.A - p.B * p.gain(X);
  if (!schur_eigenvalues(closed_loop, solution.closed_loop_poles)) return std::nullopt;
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const auto z = solution.closed_loop_poles(i);
    if (discrete ? !(std::abs(z) < Scalar(1) - boundary) : !(z.real() < -boundary)) return std::nullopt;
  }
  solution.relative_residual = p.relative_residual(X);
  return solution;
}

/// The CARE by doubling; nothing if the doubling breaks down, does not converge, or its X
/// does not stabilise the loop.
template <typename Scalar, int MaxSize>
std::optional<DoublingSolution<Scalar, MaxSize>> care_by_doubling(const CareProblem<Scalar, MaxSize>& p,
                                                                  Scalar imaginary_axis_tolerance) {
  using StateMatrix = typename CareProblem<Scalar, MaxSize>::StateMatrix;
  StateMatrix A, Q, G;
  fold_cross_weight(p, p.R_chol, A, Q, G);
  const Scalar gamma = cayley_parameter(A, G, Q);
  if (!(gamma > 0) || !std::isfinite(gamma)) return std::nullopt;
  StateMatrix E0, G0, X;
  // gamma may be an eigenvalue of A (a = sqrt(a^2 + q) for q = 0): then twice it.
  if (!cayley_standard_form(A, G, Q, gamma, E0, G0, X) && !cayley_standard_form(A, G, Q, 2 * gamma, E0, G0, X))
    return std::nullopt;
  if (!structured_doubling(E0, G0, X)) return std::nullopt;
  const auto norm1 = [](const StateMatrix& M) { return M.cwiseAbs().colwise().sum().maxCoeff(); };
  const Scalar h_norm = std::max(norm1(A) + norm1(G), norm1(Q) + norm1(A));
  return checked_doubling_solution(p, X, false, imaginary_axis_tolerance * h_norm);
}

/// The DARE by doubling (R positive definite: G = B R^-1 B^T is formed); nothing as for the
/// CARE.
template <typename Scalar, int MaxSize>
std::optional<DoublingSolution<Scalar, MaxSize>> dare_by_doubling(const DareProblem<Scalar, MaxSize>& p,
                                                                  const Eigen::LLT<WorkMatrix<Scalar, MaxSize>>& R_chol,
                                                                  Scalar imaginary_axis_tolerance) {
  using StateMatrix = typename DareProblem<Scalar, MaxSize>::StateMatrix;
  StateMatrix A, X, G;
  fold_cross_weight(p, R_chol, A, X, G);
  if (!structured_doubling(A, G, X)) return std::nullopt;
  try {
    return checked_doubling_solution(p, X, true, imaginary_axis_tolerance * Scalar(2 * p.A.rows()));
  } catch (const RiccatiError&) {  // R + B^T X B singular: not a solution
    return std::nullopt;
  }
}

/// The largest fixed size solved on the stack (16 states and 16 inputs).
inline constexpr int bounded_size = 16;
template <typename Scalar>
using BoundedMatrix = WorkMatrix<Scalar, bounded_size>;

/// The heap-free path of tfc::care and tfc::dare for fixed sizes up to bounded_size: the
/// value checks that need no decomposition, then the doubling, on stack-stored matrices; one instance for every size.
/// The solution is returned only when it is final: R well conditioned, a stabilising X
/// whose residual is within the tolerance and, when a Newton step is asked for, already at
/// rounding level. Otherwise nothing, and the dynamic-size solver (doubling, Schur, QZ,
/// Newton) decides. An empty N is none.
template <typename Scalar>
std::optional<DoublingSolution<Scalar, bounded_size>> riccati_by_bounded_doubling(
    bool discrete, const BoundedMatrix<Scalar>& A, const BoundedMatrix<Scalar>& B,
    const BoundedMatrix<Scalar>& Q_in, const BoundedMatrix<Scalar>& R_in, const BoundedMatrix<Scalar>& N_in,
    const RiccatiOptions& options) {
  using Mat = BoundedMatrix<Scalar>;
  if (options.method != RiccatiMethod::automatic && options.method != RiccatiMethod::doubling) return std::nullopt;
  // The checks that need no decomposition; R's definiteness is the Cholesky factorisation
  // below (when it fails, the dynamic solver's checks give the error).
  require_finite("A", A, "B", B, "Q", Q_in, "R", R_in, "N", N_in);
  require_symmetric("Q", Q_in, ErrorCode::invalid_argument, "(it may be indefinite)");
  require_symmetric("R", R_in, discrete ? ErrorCode::not_positive_semidefinite : ErrorCode::not_positive_definite,
                    discrete ? "positive semidefinite" : "positive definite");
  const Mat Q = (Q_in + Q_in.transpose()) / Scalar(2), R = (R_in + R_in.transpose()) / Scalar(2);
  const Mat N = N_in.size() ? N_in : Mat(Mat::Zero(A.rows(), B.cols()));
  const Eigen::LLT<Mat> R_chol(R);
  if (R_chol.info() != Eigen::Success || !(R_chol.rcond() >= Scalar(options.pencil_below_rcond))) return std::nullopt;
  const Scalar tol = Scalar(options.imaginary_axis_tolerance);
  const auto solution = discrete ? dare_by_doubling(DareProblem<Scalar, bounded_size>{{A, B, Q, R, N}}, R_chol, tol)
                                 : care_by_doubling(CareProblem<Scalar, bounded_size>{{A, B, Q, R, N}, R_chol}, tol);
  if (!solution || !(solution->relative_residual <= Scalar(options.residual_tolerance)) ||
      (options.refine && solution->relative_residual > riccati_rounding_level<Scalar>(A.rows())))
    return std::nullopt;
  return solution;
}

/// The front ends' fixed-size path: the doubling on the stack for fixed sizes within
/// bounded_size, nothing (the dynamic solver's turn) otherwise.
template <int N, int M, typename DA, typename DB, typename DQ, typename DR, typename DN>
std::optional<RiccatiResult<typename DA::Scalar, N>> riccati_fixed_size(
    bool discrete, const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DQ>& Q,
    const Eigen::MatrixBase<DR>& R, const Eigen::MatrixBase<DN>& N_cross, const RiccatiOptions& options) {
  using Scalar = typename DA::Scalar;
  if constexpr (N != Eigen::Dynamic && M != Eigen::Dynamic && N <= bounded_size && M <= bounded_size) {
    using Mat = BoundedMatrix<Scalar>;
    if (auto s = riccati_by_bounded_doubling<Scalar>(discrete, Mat(A), Mat(B), Mat(Q), Mat(R), Mat(N_cross), options))
      return s->template result<N>();
  } else {
    (void)discrete, (void)A, (void)B, (void)Q, (void)R, (void)N_cross, (void)options;
  }
  return std::nullopt;
}

// TFC_PRECOMPILED_RICCATI: compiled once (src/riccati_doubling.cpp), as care_solve.
#if defined(TFC_PRECOMPILED_RICCATI) && !defined(TFC_RICCATI_UNIT_DOUBLING)
extern template std::optional<DoublingSolution<double, bounded_size>> riccati_by_bounded_doubling<double>(
    bool, const BoundedMatrix<double>&, const BoundedMatrix<double>&, const BoundedMatrix<double>&,
    const BoundedMatrix<double>&, const BoundedMatrix<double>&, const RiccatiOptions&);
#endif

}  // namespace tfc::detail
