#pragma once
/// \file
/// Discrete-time algebraic Riccati equation
///   A^T P A - P - (A^T P B + N) (R + B^T P B)^-1 (B^T P A + N^T) + Q = 0:
/// tfc::dare. The solver is in tfc/linalg/dare_solver.hpp (the doubling first, then the
/// symplectic extended pencil with an ordered QZ; Newton-Hewer steps), included at the end of this header unless
/// the project compiles it once (TFC_PRECOMPILED_RICCATI, as tfc/linalg/care.hpp).

#include "tfc/linalg/riccati.hpp"
#include "tfc/linalg/riccati_doubling.hpp"

namespace tfc {

namespace detail {
/// The solver behind tfc::dare, on dynamic matrices (tfc/linalg/dare_solver.hpp).
template <typename Scalar>
RiccatiResult<Scalar, Eigen::Dynamic> dare_solve(const DynamicMatrix<Scalar>& A, const DynamicMatrix<Scalar>& B,
                                                 const DynamicMatrix<Scalar>& Q, const DynamicMatrix<Scalar>& R,
                                                 const DynamicMatrix<Scalar>& N, const RiccatiOptions& options);
}  // namespace detail

#if defined(TFC_PRECOMPILED_RICCATI) && !defined(TFC_RICCATI_UNIT_DARE)
extern template RiccatiResult<double, Eigen::Dynamic> detail::dare_solve<double>(
    const detail::DynamicMatrix<double>&, const detail::DynamicMatrix<double>&,
    const detail::DynamicMatrix<double>&, const detail::DynamicMatrix<double>&,
    const detail::DynamicMatrix<double>&, const RiccatiOptions&);
#endif

/// Stabilising solution of the DARE: the P for which A - B K, K = (R + B^T P B)^-1
/// (B^T P A + N^T), has every eigenvalue inside the unit circle.
///
/// Sizes as tfc::care (fixed sizes are solved without the heap where the doubling gives
/// the answer). Q is symmetric (indefinite allowed), R symmetric positive
/// semidefinite: a singular R is solved as long as R + B^T P B is positive definite (the
/// pencil never inverts R). A singular A is fine too. N (n x m) is the cross weight; empty
/// for none. Throws InputError for bad arguments, RiccatiError when (A, B) is not
/// stabilisable (naming the eigenvalue), when the pencil has eigenvalues on the unit
/// circle, or when the relative residual exceeds options.residual_tolerance.
template <typename DA, typename DB, typename DQ, typename DR, typename DN>
auto dare(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DQ>& Q,
          const Eigen::MatrixBase<DR>& R, const Eigen::MatrixBase<DN>& N_cross, const RiccatiOptions& options = {}) {
  using Scalar = typename DA::Scalar;
  constexpr int N = detail::known_size(DA::RowsAtCompileTime, DQ::RowsAtCompileTime);
  constexpr int M = detail::known_size(DB::ColsAtCompileTime, DR::RowsAtCompileTime);
  detail::require_riccati_shapes(A, B, Q, R);
  detail::require_cross_weight_shape(A, B, N_cross);
  if (auto solution = detail::riccati_fixed_size<N, M>(true, A, B, Q, R, N_cross, options)) return *solution;
  return detail::sized<N>(detail::dare_solve<Scalar>(A, B, Q, R, N_cross, options));
}

template <typename DA, typename DB, typename DQ, typename DR>
auto dare(const Eigen::MatrixBase<DA>& A, const Eigen::MatrixBase<DB>& B, const Eigen::MatrixBase<DQ>& Q,
          const Eigen::MatrixBase<DR>& R, const RiccatiOptions& options = {}) {
  return dare(A, B, Q, R, detail::DynamicMatrix<typename DA::Scalar>(), options);
}

}  // namespace tfc

#if !defined(TFC_PRECOMPILED_RICCATI) || defined(TFC_INSTANTIATE_RICCATI)
#include "tfc/linalg/dare_solver.hpp"
#endif
