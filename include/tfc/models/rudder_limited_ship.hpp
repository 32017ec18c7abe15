#pragma once
/// \file
/// A ship steered by a rudder with a limit, at its own speed: the second-order Nomoto
/// model of the sway-yaw dynamics (tfc/models/nomoto.hpp), the rudder clipped to
/// +-rudder_limit, a first-order surge under a throttle in [0, 1]
/// (tfc/models/surge.hpp), and its position on the heading. The plant of the chapter 6
/// ship followers (tfc/formation/ship_follower.hpp). States [psi, r, x3, x, y, u].

#include <cmath>

#include "tfc/core/angles.hpp"
#include "tfc/core/scalar.hpp"
#include "tfc/models/nomoto.hpp"
#include "tfc/models/surge.hpp"

namespace tfc {

struct RudderLimitedShip {
  NomotoSecondOrder ship = NomotoSecondOrder::mariner();
  FirstOrderSurge surge;
  double rudder_limit = deg2rad(35);  ///< [rad]

  static constexpr int states = 6;
  enum : int { psi, r, x3, px, py, u };

  /// x' for a rudder command [rad] (clipped to the limit) and a throttle (clipped to
  /// [0, 1]). T: double, or a dual number for the exact linearisation (tfc/core/scalar.hpp).
  template <typename T = double>
  void derivatives(const T* x, detail::scalar_t<T> rudder, detail::scalar_t<T> throttle, T* dx) const {
    using std::cos, std::sin;
    ship.derivatives<T>(x, detail::clip<T>(rudder, -rudder_limit, rudder_limit), dx);
    dx[px] = x[u] * cos(x[psi]);
    dx[py] = x[u] * sin(x[psi]);
    dx[u] = surge.acceleration<T>(x[u], throttle);
  }
};

}  // namespace tfc
