#pragma once
/// \file
/// Differential-drive tricycle (two driven wheels, a caster) with LEGO NXT motors
/// (SPEC section 5). Each motor's wheel speed answers its power command in percent
/// with a first-order lag; speed is linear in power (the dissertation reads power as
/// percent of top speed). States [x, y, heading, left rim speed, right rim speed].

#include <cmath>

#include "tfc/core/angles.hpp"
#include "tfc/core/scalar.hpp"

namespace tfc {

/// An NXT servo motor: top speed at 100 % power, first-order speed response.
struct NxtMotor {
  double top_speed_rpm = 170;
  double time_constant = 0.1;  ///< [s]; not in the dissertation
  double top_speed_rad_s() const { return top_speed_rpm * 2 * pi / 60; }
};

struct DifferentialDrive {
  double wheel_diameter = 0.056;  ///< [m], the NXT kit's wheels
  double track = 0.12;            ///< distance between the driven wheels [m]
  NxtMotor motor;
  /// Speed of each wheel relative to the nominal motor (1 = ideal): equal power need
  /// not give equal speed (friction, wear).
  double left_efficiency = 1, right_efficiency = 1;

  static constexpr int states = 5;
  /// Rim speed at 100 % power [m/s].
  double top_speed() const { return motor.top_speed_rad_s() * wheel_diameter / 2; }
  template <typename T = double>
  static T speed(const T* x) { return (x[3] + x[4]) / 2; }
  template <typename T = double>
  T yaw_rate(const T* x) const { return (x[4] - x[3]) / track; }

  /// Powers in percent (the caller clips them). T: double, or a dual number for the exact
  /// linearisation (tfc/core/scalar.hpp).
  template <typename T = double>
  void derivatives(const T* x, detail::scalar_t<T> left_pct, detail::scalar_t<T> right_pct, T* dx) const {
    using std::cos, std::sin;
    const T v = speed(x);
    dx[0] = v * cos(x[2]);
    dx[1] = v * sin(x[2]);
    dx[2] = yaw_rate(x);
    dx[3] = (left_efficiency * top_speed() * left_pct / 100 - x[3]) / motor.time_constant;
    dx[4] = (right_efficiency * top_speed() * right_pct / 100 - x[4]) / motor.time_constant;
  }
};

}  // namespace tfc
