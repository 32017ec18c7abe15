#pragma once
/// \file
/// Eigen type aliases and compile-time size arithmetic shared by the whole library.
/// Sizes are `int` template parameters that also accept Eigen::Dynamic.

#include <Eigen/Core>
#include <complex>

namespace tfc {

template <typename Scalar, int Rows, int Cols>
using Matrix = Eigen::Matrix<Scalar, Rows, Cols>;
template <typename Scalar, int Rows>
using Vector = Eigen::Matrix<Scalar, Rows, 1>;

namespace detail {
template <typename Scalar>
using DynamicMatrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

/// a + b at compile time, Dynamic if either is.
constexpr int add_sizes(int a, int b) {
  return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a + b;
}
/// a * b at compile time, Dynamic if either is.
constexpr int mul_sizes(int a, int b) {
  return (a == Eigen::Dynamic || b == Eigen::Dynamic) ? Eigen::Dynamic : a * b;
}
/// Whether two compile-time sizes can be equal (either is Dynamic, or they are).
constexpr bool same_size(int a, int b) { return a == Eigen::Dynamic || b == Eigen::Dynamic || a == b; }
/// The first of two compile-time sizes that is not Dynamic.
constexpr int known_size(int a, int b) { return a != Eigen::Dynamic ? a : b; }
}  // namespace detail

}  // namespace tfc
