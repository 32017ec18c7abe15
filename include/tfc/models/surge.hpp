#pragma once
/// \file
/// A ship's surge speed under its own thrust (chapter 6 followers, SPEC section 8): first
/// order, u' = (top_speed * throttle - u) / time_constant, the throttle ahead only, in
/// [0, 1]. The speed limit is the ship's, never the link's. Defaults: the Mariner's service
/// speed, and the time constant of its surge derivatives, (m' - X'u.) / (-X'u) * L / U0 =
/// 840 / 184 * 160.93 m / 7.72 m/s = 95 s (tfc/models/mariner.hpp).

#include <algorithm>
#include <cmath>

#include "tfc/core/error.hpp"
#include "tfc/core/scalar.hpp"

namespace tfc {

struct FirstOrderSurge {
  double top_speed = 7.7175;    ///< [m/s], at full throttle
  double time_constant = 95.2;  ///< [s]

  /// A hull of the Mariner's form, `length` [m] long, at `speed` [m/s]: the time constant
  /// scales with length / speed (Froude similarity), 95.2 s at the Mariner's.
  static FirstOrderSurge mariner_form(double length, double speed, double top_speed) {
    return {top_speed, 95.2 * (length / speed) / (160.93 / 7.7175)};
  }

  void check() const {
    if (!(top_speed > 0) || !std::isfinite(top_speed))
      throw InputError(ErrorCode::invalid_argument, detail::concat("surge: top_speed must be > 0, got ", top_speed));
    if (!(time_constant > 0) || !std::isfinite(time_constant))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("surge: time_constant must be > 0, got ", time_constant));
  }
  /// u' at speed u for a throttle in [0, 1] (clipped).
  template <typename T = double>
  T acceleration(detail::scalar_t<T> u, detail::scalar_t<T> throttle) const {
    return (top_speed * detail::clip<T>(throttle, 0.0, 1.0) - u) / time_constant;
  }
  /// The throttle (unclipped) that brings u to `command` as a first-order lag of
  /// `response_time` [s]: feed-forward of the command plus a proportional term.
  double throttle_for(double command, double u, double response_time) const {
    return (command + time_constant / response_time * (command - u)) / top_speed;
  }
};

}  // namespace tfc
