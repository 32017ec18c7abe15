#pragma once
/// \file
/// Linear-quadratic regulator (dissertation eq. 3.17-3.20) and the LQR servo with
/// integral action (eq. 3.22-3.23, SPEC section 2), continuous (tfc::lqr, tfc::lqr_servo)
/// and discrete (tfc::dlqr, tfc::dlqr_servo).

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <optional>

#include "tfc/linalg/care.hpp"
#include "tfc/linalg/dare.hpp"

namespace tfc {

template <typename Scalar, int N, int M>
struct LqrResult {
  Matrix<Scalar, M, N> K;  ///< u = -K x
  Matrix<Scalar, N, N> P;  ///< CARE solution
  Vector<std::complex<Scalar>, N> poles;  ///< eig(A - B K)
  Scalar relative_residual = 0;
};

/// K = R^-1 (B^T P + N^T) minimising J = integral of x^T Q x + u^T R u + 2 x^T N u, with P
/// from tfc::care; N (n x m) is the cross weight of MATLAB's lqr(A, B, Q, R, N), empty for
/// none. Sizes and exceptions as tfc::care.
template <typename DA, typename DB, typename DQ, typename DR, typename DN>
auto lqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
         const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
         const Eigen::MatrixBase<DN>& N_cross, const CareOptions& options = {}) {
  using Scalar = typename DA::Scalar;
  constexpr int N = detail::known_size(DA::RowsAtCompileTime, DQ::RowsAtCompileTime);
  constexpr int M = detail::known_size(DB::ColsAtCompileTime, DR::RowsAtCompileTime);
  using MatR = Matrix<Scalar, M, M>;
  auto solution = care(A, B, Q, R, N_cross, options);
  Matrix<Scalar, M, N> BtP_Nt = B.transpose() * solution.P;
  if (N_cross.size() != 0) BtP_Nt += N_cross.transpose();
  LqrResult<Scalar, N, M> result;
  result.K = Eigen::LLT<MatR>(MatR((R + R.transpose()) / Scalar(2))).solve(BtP_Nt);
  result.P = std::move(solution.P);
  result.poles = std::move(solution.closed_loop_poles);
  result.relative_residual = solution.relative_residual;
  return result;
}

template <typename DA, typename DB, typename DQ, typename DR>
auto lqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
         const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
         const CareOptions& options = {}) {
  return lqr(A, B, Q, R, detail::DynamicMatrix<typename DA::Scalar>(), options);
}

/// LQR servo of SPEC section 2: integrator states xi' = r - C x are prepended, the
/// design is done on A_aug = [[0, -C], [0, A]], B_aug = [0; B], and
/// u = -K [xi; x] = -Ki xi - Kx x.
template <typename Scalar, int N, int M, int P>
struct LqrServoResult {
  static constexpr int Na = detail::add_sizes(P, N);
  Matrix<Scalar, M, Na> K;   ///< gain on [xi; x]
  Matrix<Scalar, M, P> Ki;   ///< gain on the integrated errors (first p columns of K)
  Matrix<Scalar, M, N> Kx;   ///< gain on the plant states
  Matrix<Scalar, Na, Na> A_aug;
  Matrix<Scalar, Na, M> B_aug;
  Matrix<Scalar, Na, Na> P_riccati;
  Vector<std::complex<Scalar>, Na> poles;
  Scalar relative_residual = 0;
};

namespace detail {
/// The servo's augmented plant: continuous xi' = r - C x, A_aug = [[0, -C], [0, A]];
/// discrete xi[k+1] = xi[k] + Ts (r - C x[k]), A_aug = [[I, -Ts C], [0, A]]; B_aug = [0; B].
/// Designs it with `design(A_aug, B_aug)` and splits the gain.
template <typename DA, typename DB, typename DC, typename DQ, typename DR, typename Design>
auto lqr_servo_design(const char* who, const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                      const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
                      std::optional<typename DA::Scalar> sample_time, Design design) {
  using Scalar = typename DA::Scalar;
  constexpr int N = known_size(DA::RowsAtCompileTime, DC::ColsAtCompileTime);
  constexpr int M = known_size(DB::ColsAtCompileTime, DR::RowsAtCompileTime);
  constexpr int P = DC::RowsAtCompileTime;
  using Result = LqrServoResult<Scalar, N, M, P>;
  const Eigen::Index n = A.rows(), m = B.cols(), p = C.rows();
  require_shape("A", A, n, n, "A must be square");
  require_shape("B", B, n, m, "B needs one row per state of A");
  require_shape("C", C, p, n, "C needs one column per state of A");
  require_shape("Q", Q, p + n, p + n, "Q weights the augmented states [xi; x]");
  // Before augmenting: a NaN in C is C's, not an entry of the augmented A.
  require_finite("A", A, "B", B, "C", C, "Q", Q, "R", R);
  if (sample_time && !(*sample_time > 0 && std::isfinite(*sample_time)))
    throw InputError(ErrorCode::invalid_argument, concat(who, ": the sample time must be positive, not ", *sample_time));

  Result result;
  result.A_aug.setZero(p + n, p + n);
  result.A_aug.topRightCorner(p, n) = sample_time ? Matrix<Scalar, P, N>(-*sample_time * C) : Matrix<Scalar, P, N>(-C);
  if (sample_time) result.A_aug.topLeftCorner(p, p).setIdentity();
  result.A_aug.bottomRightCorner(n, n) = A;
  result.B_aug.setZero(p + n, m);
  result.B_aug.bottomRows(n) = B;
  auto gain = design(result.A_aug, result.B_aug);
  result.K = gain.K;
  result.Ki = gain.K.leftCols(p);
  result.Kx = gain.K.rightCols(n);
  result.P_riccati = std::move(gain.P);
  result.poles = std::move(gain.poles);
  result.relative_residual = gain.relative_residual;
  return result;
}
}  // namespace detail

/// Sizes: A n x n, B n x m, C p x n (the tracked outputs), Q (p+n) x (p+n) over
/// [xi; x], R m x m. Throws as tfc::care; an augmented system that is not
/// stabilisable (e.g. a plant zero at s = 0) is reported with the offending eigenvalue.
template <typename DA, typename DB, typename DC, typename DQ, typename DR>
auto lqr_servo(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
               const Eigen::MatrixBase<DC>& C, const Eigen::MatrixBase<DQ>& Q,
               const Eigen::MatrixBase<DR>& R, const CareOptions& options = {}) {
  return detail::lqr_servo_design("tfc::lqr_servo", A, B, C, Q, R, std::nullopt,
                                  [&](const auto& A_aug, const auto& B_aug) { return lqr(A_aug, B_aug, Q, R, options); });
}

/// Discrete LQR: K = (R + B^T P B)^-1 (B^T P A + N^T) minimising the sum of
/// x^T Q x + u^T R u + 2 x^T N u for x[k+1] = A x[k] + B u[k], u = -K x, with P from
/// tfc::dare. Sizes and exceptions as tfc::dare (R may be singular).
template <typename DA, typename DB, typename DQ, typename DR, typename DN>
auto dlqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DQ>& Q,
          const Eigen::MatrixBase<DR>& R, const Eigen::MatrixBase<DN>& N_cross, const DareOptions& options = {}) {
  using Scalar = typename DA::Scalar;
  constexpr int N = detail::known_size(DA::RowsAtCompileTime, DQ::RowsAtCompileTime);
  constexpr int M = detail::known_size(DB::ColsAtCompileTime, DR::RowsAtCompileTime);
  using MatR = Matrix<Scalar, M, M>;
  auto solution = dare(A, B, Q, R, N_cross, options);
  const Matrix<Scalar, M, N> BtP = B.transpose() * solution.P;
  Matrix<Scalar, M, N> BtPA_Nt = BtP * A;
  if (N_cross.size() != 0) BtPA_Nt += N_cross.transpose();
  LqrResult<Scalar, N, M> result;
  result.K = Eigen::PartialPivLU<MatR>(MatR(R + BtP * B)).solve(BtPA_Nt);  // nonsingular, as tfc::dare checked
  result.P = std::move(solution.P);
  result.poles = std::move(solution.closed_loop_poles);
  result.relative_residual = solution.relative_residual;
  return result;
}

template <typename DA, typename DB, typename DQ, typename DR>
auto dlqr(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DQ>& Q,
          const Eigen::MatrixBase<DR>& R, const DareOptions& options = {}) {
  return dlqr(A, B, Q, R, detail::DynamicMatrix<typename DA::Scalar>(), options);
}

/// Discrete LQR servo: the sampled plant x[k+1] = A x[k] + B u[k] (A, B already
/// discretised) with integrators xi[k+1] = xi[k] + Ts (r - C x[k]) prepended, designed with
/// tfc::dlqr; u = -Ki xi - Kx x. Sizes as tfc::lqr_servo; poles inside the unit circle.
template <typename DA, typename DB, typename DC, typename DQ, typename DR>
auto dlqr_servo(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DC>& C,
                const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R, typename DA::Scalar sample_time,
                const DareOptions& options = {}) {
  return detail::lqr_servo_design("tfc::dlqr_servo", A, B, C, Q, R, std::optional(sample_time),
                                  [&](const auto& A_aug, const auto& B_aug) { return dlqr(A_aug, B_aug, Q, R, options); });
}

}  // namespace tfc
