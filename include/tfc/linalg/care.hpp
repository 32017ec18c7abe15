#pragma once
/// \file
/// Continuous-time algebraic Riccati equation A^T P + P A - P B R^-1 B^T P + Q = 0
/// (dissertation eq. 3.20): tfc::care, its options and its result. The solver itself is
/// in tfc/linalg/care_solver.hpp (Laub's Schur method on the Hamiltonian, symplectic
/// balancing, one Newton-Kleinman step), included at the end of this header unless the
/// project compiles it once (TFC_PRECOMPILED_RICCATI, below).

#include <complex>

#include "tfc/core/checks.hpp"
#include "tfc/core/types.hpp"

namespace tfc {

struct CareOptions {
  /// Symplectic diagonal scaling of the Hamiltonian (powers of two, exact).
  bool balance = true;
  /// One Newton-Kleinman step, kept only when it lowers the residual.
  bool refine = true;
  /// Hamiltonian eigenvalues with |Re| <= this * ||H|| count as on the imaginary axis.
  double imaginary_axis_tolerance = 1e-7;
  /// A solution whose relative residual exceeds this is refused (RiccatiError).
  double residual_tolerance = 1e-8;
};

template <typename Scalar, int N>
struct CareResult {
  Matrix<Scalar, N, N> P;                          ///< stabilising solution, symmetric
  Vector<std::complex<Scalar>, N> closed_loop_poles;  ///< eig(A - B K), K = R^-1 (B^T P + N^T)
  Scalar relative_residual = 0;  ///< ||Res||_F / (2||A^T P||_F + ||P G P||_F + ||Q||_F)
  bool refined = false;          ///< whether the Kleinman step was taken
};

namespace detail {
/// The solver behind tfc::care, on dynamic matrices (tfc/linalg/care_solver.hpp).
template <typename Scalar>
CareResult<Scalar, Eigen::Dynamic> care_solve(const DynamicMatrix<Scalar>& A, const DynamicMatrix<Scalar>& B,
                                              const DynamicMatrix<Scalar>& Q, const DynamicMatrix<Scalar>& R,
                                              const DynamicMatrix<Scalar>& N, const CareOptions& options);
}  // namespace detail

// TFC_PRECOMPILED_RICCATI: the solver is compiled once, in a unit that defines
// TFC_INSTANTIATE_RICCATI and instantiates it (tfc's own tests and programs link the
// CMake target tfc_riccati); every other unit only declares it. Without the macro, as
// for any user of the header-only library, each unit instantiates it where it is used.
#if defined(TFC_PRECOMPILED_RICCATI) && !defined(TFC_INSTANTIATE_RICCATI)
extern template CareResult<double, Eigen::Dynamic> detail::care_solve<double>(
    const detail::DynamicMatrix<double>&, const detail::DynamicMatrix<double>&,
    const detail::DynamicMatrix<double>&, const detail::DynamicMatrix<double>&,
    const detail::DynamicMatrix<double>&, const CareOptions&);
#endif

namespace detail {
template <typename DA, typename DB, typename DQ, typename DR>
void require_care_shapes(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
                         const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R) {
  constexpr int N = known_size(DA::RowsAtCompileTime, DQ::RowsAtCompileTime);
  constexpr int M = known_size(DB::ColsAtCompileTime, DR::RowsAtCompileTime);
  static_assert(same_size(DA::RowsAtCompileTime, DA::ColsAtCompileTime) && same_size(N, DB::RowsAtCompileTime) &&
                    same_size(N, DQ::RowsAtCompileTime) && same_size(N, DQ::ColsAtCompileTime) &&
                    same_size(M, DB::ColsAtCompileTime) && same_size(M, DR::RowsAtCompileTime) &&
                    same_size(M, DR::ColsAtCompileTime),
                "tfc::care: the fixed sizes of A (n x n), B (n x m), Q (n x n) and R (m x m) disagree");
  const Eigen::Index n = A.rows(), m = B.cols();
  require_shape("A", A, n, n, "A must be square");
  require_shape("B", B, n, m, "B needs one row per state of A");
  require_shape("Q", Q, n, n, "Q weights the states of A");
  require_shape("R", R, m, m, "R weights the inputs, the columns of B");
}
}  // namespace detail

/// Stabilising solution of A^T P + P A - P B R^-1 B^T P + Q = 0.
///
/// Sizes: A n x n, B n x m (a column vector for one input), Q n x n symmetric (positive
/// semidefinite or not: the verdict comes from the Hamiltonian), R m x m symmetric
/// positive definite (1 x 1 for one input).
/// Fixed-size and dynamic Eigen matrices are accepted alike; the result has the sizes of
/// the arguments, the work is done on dynamic matrices (see detail::care_solve).
/// Throws InputError for bad arguments (dimension mismatch, non-finite entry, R not
/// SPD, Q not symmetric) and RiccatiError when (A, B) is not stabilisable (naming the
/// eigenvalue), when the Hamiltonian has eigenvalues on the imaginary axis, or when
/// the solution's relative residual exceeds options.residual_tolerance.
///
/// With a cross weight N (n x m, the term 2 x^T N u of the cost, as MATLAB's lqr and
/// python-control): A^T P + P A - (P B + N) R^-1 (B^T P + N^T) + Q = 0. An empty N is none.
template <typename DA, typename DB, typename DQ, typename DR, typename DN>
auto care(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const Eigen::MatrixBase<DN>& N_cross, const CareOptions& options = {}) {
  using Scalar = typename DA::Scalar;
  constexpr int N = detail::known_size(DA::RowsAtCompileTime, DQ::RowsAtCompileTime);
  detail::require_care_shapes(A, B, Q, R);
  if (N_cross.size() != 0)
    detail::require_shape("N", N_cross, A.rows(), B.cols(), "the cross weight N is n x m, as B");
  auto solution = detail::care_solve<Scalar>(A, B, Q, R, N_cross, options);
  return CareResult<Scalar, N>{std::move(solution.P), std::move(solution.closed_loop_poles),
                               solution.relative_residual, solution.refined};
}

template <typename DA, typename DB, typename DQ, typename DR>
auto care(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const CareOptions& options = {}) {
  return care(A, B, Q, R, detail::DynamicMatrix<typename DA::Scalar>(), options);
}


}  // namespace tfc

#if !defined(TFC_PRECOMPILED_RICCATI) || defined(TFC_INSTANTIATE_RICCATI)
#include "tfc/linalg/care_solver.hpp"
#endif
