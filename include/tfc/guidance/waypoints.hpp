#pragma once
/// \file
/// Waypoint guidance (dissertation section 3.2, SPEC section 3): the desired heading
/// is atan2(y_wp - y, x_wp - x) — not eq. 3.26's arctan, which turns the wrong way in
/// two quadrants — and heading errors are wrapped into (-pi, pi].

#include <cmath>
#include <vector>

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

/// Desired heading towards `target` from (x, y), and its rate for a vehicle moving
/// with velocity (vx, vy): d/dt atan2(dy, dx) = (dy vx - dx vy) / (dx^2 + dy^2).
struct BearingTo {
  double heading, rate, distance;
};
inline BearingTo bearing_to(const Point& target, double x, double y, double vx, double vy) {
  const double dx = target.x - x, dy = target.y - y;
  const double rho2 = dx * dx + dy * dy;
  return {std::atan2(dy, dx), rho2 > 0 ? (dy * vx - dx * vy) / rho2 : 0.0, std::sqrt(rho2)};
}

}  // namespace tfc
