#pragma once
/// \file
/// The matrix and the constant of an affine map f(x) = M x + m, read off f itself, for
/// the exact engines: no system writes its matrices by hand, so they cannot disagree with
/// its equations.

#include <Eigen/Core>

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
