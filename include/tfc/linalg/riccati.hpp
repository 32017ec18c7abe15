#pragma once
/// \file
/// What the two algebraic Riccati solvers (tfc::care, tfc::dare) share: their options,
/// their result, the method they report and their shape checks.

#include <complex>

#include "tfc/core/checks.hpp"
#include "tfc/core/types.hpp"

namespace tfc {

/// How the stabilising solution is computed (docs/riccati.md).
enum class RiccatiMethod {
  /// Doubling when R is well conditioned; if it gives no stabilising X at rounding level,
  /// the Hamiltonian (CARE), and the extended pencil when R is ill conditioned or the
  /// Hamiltonian's result is refused. The DARE goes from doubling to its pencil.
  automatic,
  /// The structure-preserving doubling algorithm: LU factorisations and products only,
  /// heap-free for fixed sizes (forms B R^-1 B^T). Gives no verdict on the spectrum: where
  /// it does not converge, it throws RiccatiError (solver_failure).
  doubling,
  /// Laub's Schur method on the 2n x 2n Hamiltonian (forms B R^-1 B^T; CARE only).
  hamiltonian,
  /// Van Dooren's extended (2n + m) pencil, compressed to 2n, ordered QZ: no R^-1 formed.
  extended_pencil,
};

inline const char* to_string(RiccatiMethod method) {
  switch (method) {
    case RiccatiMethod::automatic: return "automatic";
    case RiccatiMethod::doubling: return "doubling";
    case RiccatiMethod::hamiltonian: return "hamiltonian";
    case RiccatiMethod::extended_pencil: return "extended_pencil";
  }
  return "unknown";
}

struct RiccatiOptions {
  RiccatiMethod method = RiccatiMethod::automatic;
  /// automatic: the CARE goes to the extended pencil when rcond(R) is below this.
  double pencil_below_rcond = 1e-6;
  /// Symplectic diagonal scaling of the Hamiltonian (powers of two, exact).
  bool balance = true;
  /// A Newton step (Kleinman for the CARE, Hewer steps for the DARE; none on a doubling X
  /// already at rounding level, 10 n eps), kept only when it
  /// lowers the residual and keeps the closed loop stable.
  bool refine = true;
  /// Eigenvalues with |Re lambda| (CARE) or ||lambda| - 1| (DARE) <= this * ||H|| (the
  /// scaled Hamiltonian, or the compressed pencil) count as on the stability boundary.
  /// The default is the rounding level of a backward-stable Schur form: any larger
  /// distance is a sign the form resolves (CAREX 2.8 has closed-loop poles at -5e-15 +- i).
  double imaginary_axis_tolerance = 2.220446049250313e-16;
  /// A solution whose relative residual exceeds this is refused (RiccatiError).
  double residual_tolerance = 1e-8;
};
using CareOptions = RiccatiOptions;
using DareOptions = RiccatiOptions;

template <typename Scalar, int N>
struct RiccatiResult {
  Matrix<Scalar, N, N> P;                             ///< stabilising solution, symmetric
  Vector<std::complex<Scalar>, N> closed_loop_poles;  ///< eig(A - B K)
  Scalar relative_residual = 0;                       ///< ||Res||_F over the sum of its terms' norms
  bool refined = false;                               ///< whether the Newton step was taken
  RiccatiMethod method = RiccatiMethod::hamiltonian;  ///< the method that gave P
};
template <typename Scalar, int N>
using CareResult = RiccatiResult<Scalar, N>;
template <typename Scalar, int N>
using DareResult = RiccatiResult<Scalar, N>;

namespace detail {
template <typename DA, typename DB, typename DQ, typename DR>
void require_riccati_shapes(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                            const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R) {
  constexpr int N = known_size(DA::RowsAtCompileTime, DQ::RowsAtCompileTime);
  constexpr int M = known_size(DB::ColsAtCompileTime, DR::RowsAtCompileTime);
  static_assert(same_size(DA::RowsAtCompileTime, DA::ColsAtCompileTime) && same_size(N, DB::RowsAtCompileTime) &&
                    same_size(N, DQ::RowsAtCompileTime) && same_size(N, DQ::ColsAtCompileTime) &&
                    same_size(M, DB::ColsAtCompileTime) && same_size(M, DR::RowsAtCompileTime) &&
                    same_size(M, DR::ColsAtCompileTime),
                "tfc::care / tfc::dare: the fixed sizes of A (n x n), B (n x m), Q (n x n) and R (m x m) disagree");
  const Eigen::Index n = A.rows(), m = B.cols();
  require_shape("A", A, n, n, "A must be square");
  require_shape("B", B, n, m, "B needs one row per state of A");
  require_shape("Q", Q, n, n, "Q weights the states of A");
  require_shape("R", R, m, m, "R weights the inputs, the columns of B");
}

template <typename DA, typename DB, typename DN>
void require_cross_weight_shape(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                                const Eigen::MatrixBase<DN>& N) {
  if (N.size() != 0) require_shape("N", N, A.rows(), B.cols(), "the cross weight N is n x m, as B");
}

/// The dynamic-size result as the caller's sizes.
template <int N, typename Scalar>
RiccatiResult<Scalar, N> sized(RiccatiResult<Scalar, Eigen::Dynamic>&& r) {
  return RiccatiResult<Scalar, N>{std::move(r.P), std::move(r.closed_loop_poles), r.relative_residual, r.refined,
                                  r.method};
}
}  // namespace detail

}  // namespace tfc
