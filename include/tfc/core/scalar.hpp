#pragma once
/// \file
/// A model's equations written once for any scalar: double in a run, a dual number
/// (Eigen's AutoDiffScalar) where a block takes its exact linearisation
/// (tfc/models/model_blocks.hpp). For double every helper is the function the equations
/// called before (std::clamp, std::hypot), so a run's arithmetic is unchanged bit for bit.

#include <cmath>
#include <type_traits>

namespace tfc::detail {

/// T, in a parameter that takes no part in deducing T (std::type_identity_t, C++20): a
/// model's templated derivatives then accept a plain double (or 0) for its inputs.
template <typename T>
struct identity {
  using type = T;
};
template <typename T>
using scalar_t = typename identity<T>::type;

/// std::clamp for any scalar: the bound itself (its derivative zero) outside [lo, hi].
template <typename T>
T clip(const T& v, double lo, double hi) {
  if (v < lo) return T(lo);
  if (hi < v) return T(hi);
  return v;
}

/// sqrt(a^2 + b^2): std::hypot for double, the plain formula for a dual number.
template <typename T>
T hypot(const T& a, const T& b) {
  if constexpr (std::is_same_v<T, double>) {
    return std::hypot(a, b);
  } else {
    using std::sqrt;
    return sqrt(a * a + b * b);
  }
}

}  // namespace tfc::detail
