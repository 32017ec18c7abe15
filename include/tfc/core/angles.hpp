#pragma once
/// \file
/// Angles and planar points, shared by the models, guidance, formation and NXT code.

#include <cmath>

namespace tfc {

constexpr double pi = 3.14159265358979323846;
inline double deg2rad(double deg) { return deg * pi / 180.0; }
inline double rad2deg(double rad) { return rad * 180.0 / pi; }

/// Wraps an angle into (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2 * pi);  // [-pi, pi]
  return a <= -pi ? a + 2 * pi : a;
}

struct Point {
  double x = 0, y = 0;
};

}  // namespace tfc
