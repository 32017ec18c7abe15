#pragma once
/// \file
/// Continuous-time algebraic Riccati equation A^T P + P A - P B R^-1 B^T P + Q = 0
/// (dissertation eq. 3.20): tfc::care. The solver is in tfc/linalg/care_solver.hpp
/// (the doubling first, then Laub's Schur method on the Hamiltonian or the extended pencil
/// with an ordered QZ; symplectic balancing; one Newton-Kleinman step), included at the end of this header
/// unless the project compiles it once (TFC_PRECOMPILED_RICCATI, below).

#include "tfc/linalg/riccati.hpp"
#include "tfc/linalg/riccati_doubling.hpp"

namespace tfc {

namespace detail {
/// The solver behind tfc::care, on dynamic matrices (tfc/linalg/care_solver.hpp).
template <typename Scalar>
RiccatiResult<Scalar, Eigen::Dynamic> care_solve(const DynamicMatrix<Scalar>& A, const DynamicMatrix<Scalar>& B,
                                                 const DynamicMatrix<Scalar>& Q, const DynamicMatrix<Scalar>& R,
                                                 const DynamicMatrix<Scalar>& N, const RiccatiOptions& options);
}  // namespace detail

// TFC_PRECOMPILED_RICCATI: the solvers are compiled once, in the units of src/ (CMake
// target tfc_riccati, installed as tfc::riccati): each defines TFC_INSTANTIATE_RICCATI (it
// sees the solvers' bodies) and the one piece it instantiates (TFC_RICCATI_UNIT_CARE,
// _DARE, _DOUBLING); every other unit, and every other piece, is only declared. Without
// the macro, as for a user of the header-only target alone, each unit instantiates them
// where they are used.
#if defined(TFC_PRECOMPILED_RICCATI) && !defined(TFC_RICCATI_UNIT_CARE)
extern template RiccatiResult<double, Eigen::Dynamic> detail::care_solve<double>(
    const detail::DynamicMatrix<double>&, const detail::DynamicMatrix<double>&,
    const detail::DynamicMatrix<double>&, const detail::DynamicMatrix<double>&,
    const detail::DynamicMatrix<double>&, const RiccatiOptions&);
#endif

/// Stabilising solution of A^T P + P A - P B R^-1 B^T P + Q = 0.
///
/// Sizes: A n x n, B n x m (a column vector for one input), Q n x n symmetric (positive
/// semidefinite or not: the verdict comes from the Hamiltonian), R m x m symmetric
/// positive definite (1 x 1 for one input).
/// Fixed-size and dynamic Eigen matrices are accepted alike; the result has the sizes of
/// the arguments. For fixed sizes up to 16 the doubling runs on stack-stored matrices,
/// without the heap; where it gives no final answer, and for dynamic sizes,
/// detail::care_solve works on dynamic matrices (doubling, then the Schur or QZ methods).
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
          const Eigen::MatrixBase<DN>& N_cross, const RiccatiOptions& options = {}) {
  using Scalar = typename DA::Scalar;
  constexpr int N = detail::known_size(DA::RowsAtCompileTime, DQ::RowsAtCompileTime);
  constexpr int M = detail::known_size(DB::ColsAtCompileTime, DR::RowsAtCompileTime);
  detail::require_riccati_shapes(A, B, Q, R);
  detail::require_cross_weight_shape(A, B, N_cross);
  if (auto solution = detail::riccati_fixed_size<N, M>(false, A, B, Q, R, N_cross, options)) return *solution;
  return detail::sized<N>(detail::care_solve<Scalar>(A, B, Q, R, N_cross, options));
}

template <typename DA, typename DB, typename DQ, typename DR>
auto care(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B,
          const Eigen::MatrixBase<DQ>& Q, const Eigen::MatrixBase<DR>& R,
          const RiccatiOptions& options = {}) {
  return care(A, B, Q, R, detail::DynamicMatrix<typename DA::Scalar>(), options);
}

}  // namespace tfc

#if !defined(TFC_PRECOMPILED_RICCATI) || defined(TFC_INSTANTIATE_RICCATI)
#include "tfc/linalg/care_solver.hpp"
#endif
