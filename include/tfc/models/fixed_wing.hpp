#pragma once
/// \file
/// A kinematic fixed-wing aircraft, the virtual leader of the 3-D formation (SPEC section
/// 8): constant airspeed V, a coordinated turn psi' = (g / V) tan(bank), a climb
/// h' = V sin(gamma), and first-order autopilots that bring the bank angle and the
/// flight-path angle gamma to their commands, each command clipped to its limit. States
/// [psi, bank, gamma, x, y, h] (x east, y north, h up, psi counter-clockwise from east):
/// the heading first and the position at 3 and 4, as the Nomoto virtual vehicle's, so
/// that a tfc::Formation is led by either.
/// Its outer loops (FixedWingAutopilot) make heading and altitude first-order lags.

#include <algorithm>
#include <cmath>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"
#include "tfc/core/scalar.hpp"

namespace tfc {

struct FixedWingKinematics {
  double speed = 25;                      ///< airspeed V [m/s]
  double gravity = 9.81;                  ///< [m/s^2]
  double bank_time_constant = 1;          ///< bank autopilot [s]
  double flight_path_time_constant = 2;   ///< climb autopilot [s]
  double bank_limit = deg2rad(30);        ///< |bank| [rad], < pi/2
  double flight_path_limit = deg2rad(10); ///< |gamma| [rad], < pi/2

  static constexpr int states = 6;
  enum : int { psi, bank, gamma, px, py, h };

  /// Throws InputError naming the first parameter out of range.
  void check() const {
    const auto positive = [](double v, const char* name) {
      if (!(v > 0) || !std::isfinite(v))
        throw InputError(ErrorCode::invalid_argument, detail::concat("fixed wing: ", name, " must be > 0, got ", v));
    };
    positive(speed, "speed");
    positive(gravity, "gravity");
    positive(bank_time_constant, "bank_time_constant");
    positive(flight_path_time_constant, "flight_path_time_constant");
    const auto angle = [](double v, const char* name) {
      if (!(v > 0 && v < pi / 2))
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("fixed wing: ", name, " must be in (0, pi/2) rad, got ", v));
    };
    angle(bank_limit, "bank_limit");
    angle(flight_path_limit, "flight_path_limit");
  }

  /// The turn rate at a bank angle [rad/s].
  template <typename T = double>
  T turn_rate(detail::scalar_t<T> bank) const {
    using std::tan;
    return gravity / speed * tan(bank);
  }
  /// The flight-path angle that climbs at `rate` [m/s] (clipped to the limit).
  double flight_path_for_climb(double rate) const {
    const double s = std::clamp(rate / speed, -1.0, 1.0);
    return std::clamp(std::asin(s), -flight_path_limit, flight_path_limit);
  }

  /// x' for the commanded bank and flight-path angle [rad], each clipped to its limit. T:
  /// double, or a dual number for the exact linearisation (tfc/core/scalar.hpp).
  template <typename T = double>
  void derivatives(const T* x, detail::scalar_t<T> bank_command, detail::scalar_t<T> flight_path_command, T* dx) const {
    using std::cos, std::sin;
    const T heading = x[psi], g = x[gamma];
    dx[px] = speed * cos(g) * cos(heading);
    dx[py] = speed * cos(g) * sin(heading);
    dx[h] = speed * sin(g);
    dx[psi] = turn_rate<T>(x[bank]);
    dx[bank] = (detail::clip<T>(bank_command, -bank_limit, bank_limit) - x[bank]) / bank_time_constant;
    dx[gamma] = (detail::clip<T>(flight_path_command, -flight_path_limit, flight_path_limit) - g) / flight_path_time_constant;
  }
};

/// Heading and altitude holds over the inner loops: the bank that turns at
/// wrap(psi_c - psi) / tau_psi, the flight-path angle that climbs at (h_c - h) / tau_h,
/// each clipped by the aircraft's limits; unclipped, with the inner loops settled, heading
/// and altitude answer their commands as first-order lags.
struct FixedWingAutopilot {
  double heading_time_constant = 5;   ///< tau_psi [s]
  double altitude_time_constant = 10; ///< tau_h [s]
  struct Commands {
    double bank, flight_path;  ///< [rad]
  };
  Commands commands(const FixedWingKinematics& plane, const double* x, double heading, double altitude) const {
    using P = FixedWingKinematics;
    const double turn = wrap_angle(heading - x[P::psi]) / heading_time_constant;
    const double bank = std::atan(turn * plane.speed / plane.gravity);
    return {std::clamp(bank, -plane.bank_limit, plane.bank_limit),
            plane.flight_path_for_climb((altitude - x[P::h]) / altitude_time_constant)};
  }
};

}  // namespace tfc
