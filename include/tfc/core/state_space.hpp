#pragma once
/// \file
/// Linear time-invariant state-space model x' = A x + B u, y = C x + D u, with
/// the structural checks a designer needs before an LQR: controllability matrix
/// and rank, and the PBH (Hautus) stabilisability test naming the offending mode. It is a
/// block (tfc/sim/block.hpp): input port "u", output ports "y" and "x" (the state, for a
/// state feedback), its A, B, C, D declared, so that a diagram of StateSpace blocks is
/// known to be linear.

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <vector>

#include "tfc/core/checks.hpp"
#include "tfc/core/types.hpp"
#include "tfc/sim/block.hpp"

namespace tfc {

/// Relative tolerance of the rank decisions: singular values below
/// rank_tolerance * (largest singular value) count as zero.
template <typename Scalar>
Scalar default_rank_tolerance(Eigen::Index n) {
  return Scalar(1000) * Scalar(n > 0 ? n : 1) * std::numeric_limits<Scalar>::epsilon();
}

/// A mode of A that B cannot move (PBH rank test failed).
template <typename Scalar>
struct UncontrollableMode {
  std::complex<Scalar> eigenvalue;
  Scalar relative_singular_value;  ///< sigma_min([A - lambda I, B]) / ||[A B]||_F
};

namespace detail {
/// An upper bound on sigma_min([T - lambda I, Bt]) for T upper triangular (A's Schur
/// form, Bt = Z^H B): the columns of Bt rotated into T - lambda I (Givens, from the bottom
/// row up: an upper triangular R with the same singular values, O(n^2 m)), then inverse
/// iteration on R^H R by triangular solves (O(n^2) each). Each estimate
/// 1 / ||R^-H x|| with ||x|| = 1 is >= sigma_min; for a mode B barely moves, sigma_min is
/// far below the next singular value and the iteration converges at once.
template <typename Scalar>
Scalar pbh_upper_bound(const Eigen::Matrix<std::complex<Scalar>, Eigen::Dynamic, Eigen::Dynamic>& T,
                       const Eigen::Matrix<std::complex<Scalar>, Eigen::Dynamic, Eigen::Dynamic>& Bt,
                       std::complex<Scalar> lambda) {
  using Complex = std::complex<Scalar>;
  using ComplexMatrix = Eigen::Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic>;
  using ComplexVector = Eigen::Matrix<Complex, Eigen::Dynamic, 1>;
  const Eigen::Index n = T.rows();
  ComplexMatrix R = T.template triangularView<Eigen::Upper>();
  R.diagonal().array() -= lambda;
  ComplexMatrix W = Bt;
  for (Eigen::Index c = 0; c < W.cols(); ++c)
    for (Eigen::Index i = n - 1; i >= 0; --i) {  // [a b] G = [r 0] on row i, columns i of R and c of W
      const Complex a = R(i, i), b = W(i, c);
      const Scalar r = std::hypot(std::abs(a), std::abs(b));
      if (!(r > 0)) continue;
      for (Eigen::Index row = 0; row <= i; ++row) {
        const Complex x = R(row, i), y = W(row, c);
        R(row, i) = (x * std::conj(a) + y * std::conj(b)) / r;
        W(row, c) = (y * a - x * b) / r;
      }
    }
  if ((R.diagonal().array() == Complex(0)).any()) return 0;
  const auto upper = R.template triangularView<Eigen::Upper>();
  ComplexVector x = ComplexVector::Ones(n) / std::sqrt(Scalar(n));
  Scalar bound = std::numeric_limits<Scalar>::infinity();
  for (int k = 0; k < 5; ++k) {
    const ComplexVector y = upper.adjoint().solve(x);  // R^-H x
    bound = std::min(bound, Scalar(1) / y.norm());
    x = upper.solve(y);
    const Scalar size = x.norm();
    if (!(size > 0) || !std::isfinite(size)) break;
    x /= size;
  }
  return bound;
}

/// Every eigenvalue lambda of A with sigma_min([A - lambda I, B]) <= tol ||[A B]||_F
/// (only those with Re >= -tol ||[A B]|| if unstable_only). One complex Schur form
/// A = Z T Z^H serves every eigenvalue: an upper bound of each one's sigma_min in O(n^2 m)
/// (pbh_upper_bound) clears the modes B moves, and only the rest (within 100 times the
/// verdict's tolerance) take the SVD that decides, by divide and conquer. O(n^3) in all
/// where few modes are near uncontrollable: at n = 421 (CAREX 4.4) an SVD per eigenvalue
/// took minutes for a refusal. On dynamic matrices, so that one instance serves every size.
template <typename Scalar>
std::vector<UncontrollableMode<Scalar>> uncontrollable_modes(const DynamicMatrix<Scalar>& A,
                                                             const DynamicMatrix<Scalar>& B,
                                                             bool unstable_only, Scalar tol) {
  using Complex = std::complex<Scalar>;
  using ComplexMatrix = Eigen::Matrix<Complex, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = A.rows(), m = B.cols();
  std::vector<UncontrollableMode<Scalar>> modes;
  if (n == 0) return modes;
  // Frobenius norm as the scale: within sqrt(n) of the 2-norm, and one SVD fewer.
  const Scalar scale = std::sqrt(A.squaredNorm() + B.squaredNorm());
  if (!(scale > 0)) return modes;
  const Eigen::ComplexSchur<DynamicMatrix<Scalar>> schur(A, true);
  require_converged(schur.info(), "PBH test: complex Schur form of A");
  const ComplexMatrix T = schur.matrixT();
  const ComplexMatrix Bt = schur.matrixU().adjoint() * B.template cast<Complex>();
  ComplexMatrix pencil(n, n + m);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Complex lambda = T(i, i);
    if (unstable_only && lambda.real() < -tol * scale) continue;
    if (pbh_upper_bound<Scalar>(T, Bt, lambda) > Scalar(100) * tol * scale) continue;  // B moves it
    pencil << A.template cast<Complex>(), B.template cast<Complex>();
    pencil.leftCols(n).diagonal().array() -= lambda;
    // Divide and conquer (Jacobi below 16 columns): at n = 421 0.1 s where Jacobi took 2.4 s.
    const Scalar sigma_min = Eigen::BDCSVD<ComplexMatrix>(pencil).singularValues()(n - 1);
    if (sigma_min <= tol * scale) modes.push_back({lambda, sigma_min / scale});
  }
  return modes;
}

/// Numerical rank of W: singular values above tol * (the largest) count.
template <typename Scalar>
Eigen::Index numerical_rank(const DynamicMatrix<Scalar>& W, Scalar tol) {
  if (W.size() == 0) return 0;
  Eigen::JacobiSVD<DynamicMatrix<Scalar>> svd(W);
  svd.setThreshold(tol);
  return svd.rank();
}
}  // namespace detail

/// x' = A x + B u, y = C x + D u. Nx, Nu, Ny are compile-time sizes or Eigen::Dynamic.
template <typename Scalar, int Nx, int Nu, int Ny>
struct StateSpace : sim::Block {
  Matrix<Scalar, Nx, Nx> A;
  Matrix<Scalar, Nx, Nu> B;
  Matrix<Scalar, Ny, Nx> C;
  Matrix<Scalar, Ny, Nu> D;
  Vector<Scalar, Nx> x0;  ///< the initial state when simulated as a block (zeros)

  StateSpace(Matrix<Scalar, Nx, Nx> a, Matrix<Scalar, Nx, Nu> b, Matrix<Scalar, Ny, Nx> c,
             Matrix<Scalar, Ny, Nu> d)
      : A(std::move(a)), B(std::move(b)), C(std::move(c)), D(std::move(d)), x0(Vector<Scalar, Nx>::Zero(A.rows())) {
    const auto n = A.rows(), m = B.cols(), p = C.rows();
    detail::require_shape("A", A, n, n, "A must be square");
    detail::require_shape("B", B, n, m, "B needs one row per state");
    detail::require_shape("C", C, p, n, "C needs one column per state");
    detail::require_shape("D", D, p, m, "D is outputs x inputs");
    detail::require_finite("A", A, "B", B, "C", C, "D", D);
  }

  Eigen::Index states() const { return A.rows(); }
  Eigen::Index inputs() const { return B.cols(); }
  Eigen::Index outputs() const { return C.rows(); }

  /// [B, AB, A^2 B, ..., A^(n-1) B].
  Matrix<Scalar, Nx, detail::mul_sizes(Nx, Nu)> controllability_matrix() const {
    const auto n = states(), m = inputs();
    Matrix<Scalar, Nx, detail::mul_sizes(Nx, Nu)> W(n, n * m);
    if (n == 0) return W;
    W.leftCols(m) = B;
    for (Eigen::Index k = 1; k < n; ++k) W.middleCols(k * m, m) = A * W.middleCols((k - 1) * m, m);
    return W;
  }

  /// The rank decisions' default tolerance, from the actual number of states (a dynamic
  /// size's compile-time value says nothing).
  Scalar rank_tolerance() const { return default_rank_tolerance<Scalar>(states()); }

  /// Numerical rank of the controllability matrix (SVD, relative tolerance; <= 0: the default).
  Eigen::Index controllability_rank(Scalar tol = 0) const {
    return detail::numerical_rank<Scalar>(controllability_matrix(), tol > 0 ? tol : rank_tolerance());
  }

  bool is_controllable() const { return controllability_rank() == states(); }

  /// Every eigenvalue lambda of A with rank [A - lambda I, B] < n (PBH test).
  std::vector<UncontrollableMode<Scalar>> uncontrollable_modes(Scalar tol = 0) const {
    return detail::uncontrollable_modes<Scalar>(A, B, false, tol > 0 ? tol : rank_tolerance());
  }

  /// The first uncontrollable mode with Re(lambda) >= 0, if any: the reason
  /// no feedback can stabilise the system.
  std::optional<UncontrollableMode<Scalar>> unstabilisable_mode(Scalar tol = 0) const {
    auto modes = detail::uncontrollable_modes<Scalar>(A, B, true, tol > 0 ? tol : rank_tolerance());
    if (modes.empty()) return std::nullopt;
    return modes.front();
  }

  bool is_stabilisable(Scalar tol = 0) const {
    return !unstabilisable_mode(tol).has_value();
  }

  // The block: x' = A x + B u, outputs y = C x + D u and x, in double.
  std::vector<sim::PortInfo> input_ports() const override {
    if (inputs() == 0) return {};
    return {{"u", inputs()}};
  }
  std::vector<sim::PortInfo> output_ports() const override { return {{"y", outputs()}, {"x", states()}}; }
  Eigen::Index state_size() const override { return states(); }
  bool feeds_through() const override { return inputs() > 0 && !D.isZero(Scalar(0)); }
  void initial_state(double* x, double*) const override {
    Eigen::Map<Vector<double, Nx>>(x, states()) = x0.template cast<double>();
  }
  void output(const sim::BlockContext& c, double* y) const override {
    auto out = Eigen::Map<Vector<double, Ny>>(y, outputs());
    out.noalias() = C.template cast<double>() * Eigen::Map<const Vector<double, Nx>>(c.x, states());
    if (inputs() > 0) out.noalias() += D.template cast<double>() * Eigen::Map<const Vector<double, Nu>>(c.u[0], inputs());
    std::copy_n(c.x, states(), y + outputs());
  }
  void derivatives(const sim::BlockContext& c, double* dx) const override {
    auto out = Eigen::Map<Vector<double, Nx>>(dx, states());
    out.noalias() = A.template cast<double>() * Eigen::Map<const Vector<double, Nx>>(c.x, states());
    if (inputs() > 0) out.noalias() += B.template cast<double>() * Eigen::Map<const Vector<double, Nu>>(c.u[0], inputs());
  }
  std::optional<sim::LinearModel> linear() const override {
    const auto n = states(), m = inputs(), p = outputs();
    sim::LinearModel model{A.template cast<double>(), B.template cast<double>(), Eigen::MatrixXd(p + n, n),
                           Eigen::MatrixXd::Zero(p + n, m)};
    model.C << C.template cast<double>(), Eigen::MatrixXd::Identity(n, n);
    model.D.topRows(p) = D.template cast<double>();
    return model;
  }
};

#if defined(TFC_PRECOMPILED_RICCATI) && !defined(TFC_RICCATI_UNIT_CARE)
// Compiled once with the CARE solver (TFC_PRECOMPILED_RICCATI, tfc/linalg/care.hpp).
extern template std::vector<UncontrollableMode<double>> detail::uncontrollable_modes<double>(
    const detail::DynamicMatrix<double>&, const detail::DynamicMatrix<double>&, bool, double);
extern template Eigen::Index detail::numerical_rank<double>(const detail::DynamicMatrix<double>&,
                                                             double);
#endif

/// Deduces the sizes: make_state_space(A, B, C, D).
template <typename DA, typename DB, typename DC, typename DD>
auto make_state_space(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                      const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DD>& D) {
  using Scalar = typename DA::Scalar;
  return StateSpace<Scalar, DA::RowsAtCompileTime, DB::ColsAtCompileTime, DC::RowsAtCompileTime>(
      A, B, C, D);
}

}  // namespace tfc
