#pragma once
/// \file
/// The follower's light-tracking pair (SPEC section 5): two light sensors side by
/// side on the head, a small wall between them, looking at a light source on the
/// leader. Each reads ambient light plus the source's light, which falls with the
/// square of the distance and with the angle off the sensor's axis; the wall hides
/// the source from a sensor once it is on the far side of the wall, which is what
/// makes the head react to small turns of a close leader. Readings are whole percent.

#include <algorithm>
#include <cmath>
#include <utility>

#include "tfc/core/angles.hpp"

namespace tfc::nxt {

struct LightSensorPair {
  double ambient_pct = 10;         ///< reading with the source off
  double source_pct = 40;          ///< source contribution on axis at reference_distance
  double reference_distance = 0.4; ///< [m]
  double axis_offset = deg2rad(20);///< each sensor's axis is turned this far out from the head's
  double wall_angle = deg2rad(5);  ///< the source is hidden beyond this angle on the far side
  double lobe_exponent = 2;        ///< response cos^p of the angle off the sensor axis

  /// One sensor's reading; `off_axis` is the source's bearing from the sensor axis and
  /// `beyond_wall` whether the wall hides it.
  double reading(double distance, double off_axis, bool beyond_wall) const {
    double light = ambient_pct;
    if (!beyond_wall && std::abs(off_axis) < pi / 2) {
      const double fall = std::pow(reference_distance / std::max(distance, 0.05), 2);
      light += source_pct * fall * std::pow(std::cos(off_axis), lobe_exponent);
    }
    return std::round(std::clamp(light, 0.0, 100.0));
  }

  /// (left, right) readings for a head at `at` pointing along `direction` and a source at `source`.
  std::pair<double, double> readings(const Point& at, double direction, const Point& source) const {
    const double dx = source.x - at.x, dy = source.y - at.y;
    const double distance = std::hypot(dx, dy);
    const double bearing = wrap_angle(std::atan2(dy, dx) - direction);  // > 0: source to the left
    return {reading(distance, bearing - axis_offset, bearing < -wall_angle),
            reading(distance, bearing + axis_offset, bearing > wall_angle)};
  }
};

}  // namespace tfc::nxt
