#pragma once
/// \file
/// User-facing argument checks shared by the design functions. Each throws
/// tfc::InputError naming the matrix and what is wrong with it.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <string>

#include "tfc/core/error.hpp"

namespace tfc::detail {

inline std::string shape(Eigen::Index rows, Eigen::Index cols) {
  return concat(rows, "x", cols);
}

/// Eigen's Schur and eigenvalue iterations can fail to converge (NaN-free input that
/// needs more sweeps than allowed): never use their output unchecked.
inline void require_converged(Eigen::ComputationInfo info, const char* what) {
  if (info != Eigen::Success)
    throw RiccatiError(ErrorCode::solver_failure, concat(what, ": the Schur iteration did not converge"));
}

template <typename Derived>
void require_shape(const char* name, const Eigen::MatrixBase<Derived>& m, Eigen::Index rows,
                   Eigen::Index cols, const char* why) {
  if (m.rows() != rows || m.cols() != cols)
    throw InputError(ErrorCode::dimension_mismatch,
                     concat("dimension mismatch: ", name, " is ", shape(m.rows(), m.cols()),
                            " but must be ", shape(rows, cols), " (", why, ")"));
}

template <typename Derived>
void require_finite(const char* name, const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (!std::isfinite(m(i, j)))
        throw InputError(ErrorCode::non_finite, concat("non-finite entry in ", name, "(", i, ",",
                                                       j, ") = ", m(i, j)));
}

/// Several at once: require_finite("A", A, "B", B, ...).
template <typename Derived, typename... Rest>
void require_finite(const char* name, const Eigen::MatrixBase<Derived>& m, const char* next, const Rest&... rest) {
  require_finite(name, m);
  require_finite(next, rest...);
}

/// Relative tolerance for symmetry and definiteness tests.
template <typename Scalar>
Scalar definiteness_tolerance(Eigen::Index n) {
  return Scalar(100) * Scalar(n) * std::numeric_limits<Scalar>::epsilon();
}

template <typename Derived>
void require_symmetric(const char* name, const Eigen::MatrixBase<Derived>& m, ErrorCode code,
                       const char* kind) {
  using Scalar = typename Derived::Scalar;
  const Scalar scale = m.cwiseAbs().maxCoeff();
  const Scalar asym = (m - m.transpose()).cwiseAbs().maxCoeff();
  if (asym > definiteness_tolerance<Scalar>(m.rows()) * scale)
    throw InputError(code, concat(name, " is not symmetric (max |", name, " - ", name,
                                  "^T| = ", asym, "); it must be symmetric ", kind));
}

/// Throws unless m is symmetric positive semidefinite (within rounding).
template <typename Derived>
void require_psd(const char* name, const Eigen::MatrixBase<Derived>& m) {
  using Scalar = typename Derived::Scalar;
  require_symmetric(name, m, ErrorCode::not_positive_semidefinite, "positive semidefinite");
  if (m.rows() == 0) return;
  using Plain = typename Derived::PlainObject;
  const Plain sym = (m + m.transpose()) / Scalar(2);
  // A diagonal weight (the usual case) needs no eigen-decomposition.
  const bool diagonal = (sym - Plain(sym.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0;
  const Scalar min_eig = diagonal ? sym.diagonal().minCoeff()
                                  : Eigen::SelfAdjointEigenSolver<Plain>(sym, Eigen::EigenvaluesOnly)
                                        .eigenvalues()
                                        .minCoeff();
  const Scalar scale = sym.cwiseAbs().maxCoeff();
  if (min_eig < -definiteness_tolerance<Scalar>(m.rows()) * scale)
    throw InputError(ErrorCode::not_positive_semidefinite,
                     concat(name, " is not positive semidefinite: its smallest eigenvalue is ",
                            min_eig));
}

/// Throws unless m is symmetric positive definite.
template <typename Derived>
void require_spd(const char* name, const Eigen::MatrixBase<Derived>& m) {
  using Scalar = typename Derived::Scalar;
  require_symmetric(name, m, ErrorCode::not_positive_definite, "positive definite");
  using Plain = typename Derived::PlainObject;
  const Plain sym = (m + m.transpose()) / Scalar(2);
  Eigen::LLT<Plain> llt(sym);
  const Scalar scale = sym.cwiseAbs().maxCoeff();
  const Scalar min_diag = llt.info() == Eigen::Success && m.rows() > 0
                              ? llt.matrixLLT().diagonal().cwiseAbs2().minCoeff()
                              : Scalar(0);
  if (llt.info() != Eigen::Success || !(scale > 0) ||
      min_diag <= definiteness_tolerance<Scalar>(m.rows()) * scale)
    throw InputError(ErrorCode::not_positive_definite,
                     concat(name, " is not positive definite (Cholesky factorisation failed or "
                                  "nearly singular)"));
}

}  // namespace tfc::detail
