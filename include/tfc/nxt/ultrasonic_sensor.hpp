#pragma once
/// \file
/// The NXT ultrasonic distance sensor (SPEC section 5): it reads the range to the
/// nearest reflector inside its beam cone along the direction it points, in whole
/// centimetres 0-254, with 255 meaning no echo (nothing in the cone, or out of range).

#include <cmath>
#include <limits>
#include <vector>

#include "tfc/core/angles.hpp"
#include "tfc/sim/random.hpp"

namespace tfc::nxt {

/// Something the sound reflects from: a disc (the leader's back plate, an obstacle).
struct Reflector {
  Point centre;
  double radius = 0;  ///< [m]
};

struct UltrasonicSensor {
  static constexpr int no_echo = 255;
  double cone_half_angle = deg2rad(15);  ///< beam half-width
  double noise_sigma_cm = 0.5;           ///< Gaussian noise before rounding
  double update_interval = 0.03;         ///< [s] between new readings

  /// Range [m] from `at`, pointing along `direction`, to the nearest reflector whose
  /// centre lies inside the cone; infinity if none does.
  double range(const Point& at, double direction, const std::vector<Reflector>& reflectors) const {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& r : reflectors) {
      const double dx = r.centre.x - at.x, dy = r.centre.y - at.y;
      if (std::abs(wrap_angle(std::atan2(dy, dx) - direction)) > cone_half_angle) continue;
      best = std::min(best, std::max(0.0, std::hypot(dx, dy) - r.radius));
    }
    return best;
  }

  /// The value the sensor returns for a true range [m].
  int reading(double range_m, sim::Random& random) const {
    if (!std::isfinite(range_m)) return no_echo;
    const double noise = noise_sigma_cm > 0 ? noise_sigma_cm * random.normal() : 0.0;
    const double cm = std::round(100 * range_m + noise);
    return cm >= no_echo ? no_echo : int(std::max(0.0, cm));
  }
};

}  // namespace tfc::nxt
