#pragma once
/// \file
/// The matrix and the constant of an affine map f(x) = M x + m, read off f itself, for
/// the exact engines and the Jacobians of linear subsystems: no system writes its matrices
/// by hand, so they cannot disagree with its equations. For a smooth f that is not affine,
/// its Jacobian at a point by differences.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

#include "tfc/core/error.hpp"

namespace tfc::sim {

/// M of an affine f: R^N -> R^rows, f(const double* x, double* out). Column j is
/// (f(s e_j) - f(-s e_j)) / 2s with s = 2^20: a power of two scales exactly, and the
/// rounding of f's constant term shrinks by s.
template <int Rows, int N, typename F>
Eigen::Matrix<double, Rows, N> linear_part(const F& f, Eigen::Index rows = Rows) {
  constexpr double s = 1048576;  // 2^20
  Eigen::Matrix<double, Rows, N> M;
  Eigen::Matrix<double, Rows, 1> up, down;
  M.resize(rows, N);  // a no-op at a fixed size
  up.resize(rows);
  down.resize(rows);
  for (int j = 0; j < N; ++j) {
    Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero();
    x(j) = s;
    f(x.data(), up.data());
    x(j) = -s;
    f(x.data(), down.data());
    M.col(j) = (up - down) / (2 * s);
  }
  return M;
}

/// The most states difference_jacobian takes (its vectors live on the stack).
inline constexpr int max_difference_states = 16;

/// The Jacobian of a smooth f: R^n -> R^n (n <= 16) at x by forward differences,
/// column-major into J: increments sqrt(eps) max(|x_j|, 1), as CVODE's own.
template <typename F>
void difference_jacobian(const F& f, const double* x, int n, double* J) {
  if (n < 0 || n > max_difference_states)
    throw InputError(ErrorCode::dimension_mismatch,
                     tfc::detail::concat("difference_jacobian: ", n, " states, at most ", max_difference_states));
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 16, 1>;  // on the stack
  Vector at = Eigen::Map<const Vector>(x, n), base(n), moved(n);
  f(at.data(), base.data());
  const double root_eps = std::sqrt(std::numeric_limits<double>::epsilon());
  for (int j = 0; j < n; ++j) {
    const double saved = at(j), inc = root_eps * std::max(std::abs(saved), 1.0);
    at(j) = saved + inc;
    f(at.data(), moved.data());
    at(j) = saved;
    Eigen::Map<Vector>(J + std::size_t(j) * std::size_t(n), n) = (moved - base) / inc;
  }
}

/// m = f(0) of an affine f: R^N -> R^rows.
template <int Rows, int N, typename F>
Eigen::Matrix<double, Rows, 1> constant_part(const F& f, Eigen::Index rows = Rows) {
  const Eigen::Matrix<double, N, 1> zero = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, Rows, 1> m;
  m.resize(rows);
  f(zero.data(), m.data());
  return m;
}

}  // namespace tfc::sim
