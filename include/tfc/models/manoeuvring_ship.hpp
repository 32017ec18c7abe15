#pragma once
/// \file
/// A ship that manoeuvres as ships do, in the plane. Its yaw is Nomoto's first-order model
/// in Norrbin's nonlinear form, with nondimensional constants so that they scale with the
/// ship's speed U and length L (K = K' U / L, T = T' L / U, n3 = n3' (L / U)^2):
///   T r' + r + n3 r^3 = K delta.
/// Its rudder is behind a servo: first order, angle and rate limited, the Mariner's form.
/// Its surge is first order under a throttle (tfc/models/surge.hpp).
///
/// Why each part:
/// - The cubic yaw damping bounds the turn rate. Without it the linear model turns the
///   Mariner ten times faster than the ship at full rudder (docs/mariner.md).
/// - The rudder's force goes as U^2, so at zero speed the ship cannot steer.
/// - The servo bounds how fast the rudder moves.
///
/// The defaults are the Mariner's, fitted to the nonlinear ship (SPEC section 7):
/// - K' = 3.858 and T' = 5.146 come from its linear Nomoto constants at 7.7175 m/s
///   (K = 0.185 1/s, T = T1 + T2 - T3 = 107.3 s).
/// - n3' = 68.4 is the least-squares fit, in log, of the steady turn rate r' = r L / U
///   to the nonlinear ship's at 5, 20 and 35 deg of rudder, each at the speed it slows to.
///   It is within 7 % of them from 1 to 35 deg.
///
/// tests/test_mariner.cpp holds the model's 35 deg turning circle and its 10/10 zig-zag
/// against the nonlinear ship. The cubic term is taken at no less than steerage_speed,
/// where the quasi-steady model ends.
///
/// States [psi, r, delta, x, y, u].

#include <algorithm>
#include <cmath>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"
#include "tfc/core/scalar.hpp"
#include "tfc/models/nomoto.hpp"
#include "tfc/models/surge.hpp"

namespace tfc {

/// A rudder servo: first order towards the command (clipped to the limit), rate limited.
struct RudderServo {
  double time_constant = 1;          ///< [s]
  double limit = deg2rad(35);        ///< [rad]
  double rate_limit = deg2rad(5);    ///< [rad/s]

  void check() const {
    if (!(time_constant > 0) || !(limit > 0) || !(rate_limit > 0) || !std::isfinite(time_constant + limit + rate_limit))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("rudder servo: the time constant, limit and rate limit must be > 0, got ",
                                      time_constant, " s, ", rad2deg(limit), " deg, ", rad2deg(rate_limit), " deg/s"));
  }
  template <typename T = double>
  T rate(T rudder, detail::scalar_t<T> command) const {
    const T target = detail::clip<T>(command, -limit, limit);
    return detail::clip<T>((target - rudder) / time_constant, -rate_limit, rate_limit);
  }
};

struct ManoeuvringShip {
  double length = 160.93;  ///< L [m]
  double K = 3.858;        ///< K' (nondimensional)
  double T = 5.146;        ///< T'
  double n3 = 68.4;        ///< n3', Norrbin's cubic yaw damping
  RudderServo rudder{1, deg2rad(40), deg2rad(5)};
  FirstOrderSurge surge;  ///< the Mariner's: 7.7175 m/s, 95.2 s
  /// [m/s]: the cubic damping is taken at no less than this speed (the model is
  /// quasi-steady; a ship at rest has no yaw damping to speak of, nor any rudder force).
  double steerage_speed = 0.5;

  static constexpr int states = 6;
  enum : int { psi, r, delta, px, py, u };

  /// The Mariner's form at `length` [m] and `top_speed` [m/s], its servo and surge scaled
  /// by Froude's time scale sqrt(L / 160.93 m): a 2 m hull's rudder moves at 45 deg/s.
  static ManoeuvringShip mariner_form(double length, double top_speed) {
    ManoeuvringShip s;
    const double time = std::sqrt(length / s.length);
    s.length = length;
    s.rudder = {1 * time, deg2rad(40), deg2rad(5) / time};
    s.surge = {top_speed, 95.2 * time};
    s.steerage_speed *= time;
    return s;
  }

  void check() const {
    const auto positive = [](double v) { return v > 0 && std::isfinite(v); };
    if (!positive(length) || !positive(K) || !positive(T) || !(n3 >= 0) || !positive(steerage_speed))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("manoeuvring ship: length, K', T' and the steerage speed must be > 0 and n3' >= 0, "
                                      "got L = ", length, " m, K' = ", K, ", T' = ", T, ", n3' = ", n3, ", ",
                                      steerage_speed, " m/s"));
    rudder.check();
    surge.check();
  }

  /// Its linear Nomoto model at speed U [m/s] (the small-rudder limit): K' U / L, T' L / U.
  NomotoFirstOrder linear_at(double U) const { return {K * U / length, T * length / U}; }

  /// r' at speed U [m/s] for yaw rate r and rudder angle delta (Nomoto sign).
  template <typename T_ = double>
  T_ yaw_acceleration(T_ U, T_ yaw_rate, T_ rudder_angle) const {
    const T_ s = U / length;  // 1 / the time scale L / U
    const T_ held = detail::clip<T_>(U, steerage_speed, 1e300) / length;
    return (K * s * s * rudder_angle - s * yaw_rate) / T - n3 / (T * held) * yaw_rate * yaw_rate * yaw_rate;
  }

  /// x' for a rudder command [rad] and a throttle in [0, 1] (clipped). T_: double, or a dual
  /// number for the exact linearisation (tfc/core/scalar.hpp).
  template <typename T_ = double>
  void derivatives(const T_* x, detail::scalar_t<T_> rudder_command, detail::scalar_t<T_> throttle, T_* dx) const {
    using std::cos, std::sin;
    const T_ U = detail::clip<T_>(x[u], 0.0, 1e300);
    dx[psi] = x[r];
    dx[r] = yaw_acceleration<T_>(U, x[r], x[delta]);
    dx[delta] = rudder.rate<T_>(x[delta], rudder_command);
    dx[px] = x[u] * cos(x[psi]);
    dx[py] = x[u] * sin(x[psi]);
    dx[u] = surge.acceleration<T_>(x[u], throttle);
  }
};

}  // namespace tfc
