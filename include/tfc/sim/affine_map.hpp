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

/// M of an affine f: R^cols -> R^rows, f(const double* x, double* out) (either size
/// Eigen::Dynamic, given at run time). Column j is (f(s e_j) - f(-s e_j)) / 2s with
/// s = 2^20: a power of two scales exactly, and the rounding of f's constant term shrinks
/// by s.
template <int Rows, int N, typename F>
Eigen::Matrix<double, Rows, N> linear_part(const F& f, Eigen::Index rows = Rows, Eigen::Index cols = N) {
  constexpr double s = 1048576;  // 2^20
  Eigen::Matrix<double, Rows, N> M;
  Eigen::Matrix<double, Rows, 1> up, down;
  M.resize(rows, cols);  // a no-op at a fixed size
  up.resize(rows);
  down.resize(rows);
  for (Eigen::Index j = 0; j < cols; ++j) {
    Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero(cols);
    x(j) = s;
    f(x.data(), up.data());
    x(j) = -s;
    f(x.data(), down.data());
    M.col(j) = (up - down) / (2 * s);
  }
  return M;
}

/// Up to this many states, difference_jacobian keeps its vectors on the stack.
inline constexpr int max_difference_states = 16;

namespace detail {
template <typename Vector, typename F>
void difference_jacobian_with(const F& f, const double* x, int n, double* J) {
  Vector at = Eigen::Map<const Eigen::VectorXd>(x, n), base(n), moved(n);
  f(at.data(), base.data());
  const double root_eps = std::sqrt(std::numeric_limits<double>::epsilon());
  for (int j = 0; j < n; ++j) {
    const double saved = at(j), inc = root_eps * std::max(std::abs(saved), 1.0);
    at(j) = saved + inc;
    f(at.data(), moved.data());
    at(j) = saved;
    Eigen::Map<Eigen::VectorXd>(J + std::size_t(j) * std::size_t(n), n) = (moved - base) / inc;
  }
}
}  // namespace detail

/// The Jacobian of a smooth f: R^n -> R^n at x by forward differences, column-major into
/// J: increments sqrt(eps) max(|x_j|, 1), as CVODE's own. Any n; up to
/// max_difference_states without a heap allocation.
template <typename F>
void difference_jacobian(const F& f, const double* x, int n, double* J) {
  if (n < 0) throw InputError(ErrorCode::dimension_mismatch, tfc::detail::concat("difference_jacobian: ", n, " states"));
  if (n <= max_difference_states)
    detail::difference_jacobian_with<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, max_difference_states, 1>>(f, x, n, J);
  else
    detail::difference_jacobian_with<Eigen::VectorXd>(f, x, n, J);
}

/// m = f(0) of an affine f: R^cols -> R^rows; rows f leaves unwritten are zero (a padded
/// system's).
template <int Rows, int N, typename F>
Eigen::Matrix<double, Rows, 1> constant_part(const F& f, Eigen::Index rows = Rows, Eigen::Index cols = N) {
  const Eigen::Matrix<double, N, 1> zero = Eigen::Matrix<double, N, 1>::Zero(cols);
  Eigen::Matrix<double, Rows, 1> m = Eigen::Matrix<double, Rows, 1>::Zero(rows);
  f(zero.data(), m.data());
  return m;
}

}  // namespace tfc::sim
