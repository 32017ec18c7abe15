#pragma once
/// \file
/// Angles, and points in the plane and in space, shared by the models, guidance, formation
/// and NXT code.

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

/// A point or a vector in space (x east, y north, z up).
struct Point3 {
  double x = 0, y = 0, z = 0;
};
inline Point3 operator+(const Point3& a, const Point3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Point3 operator-(const Point3& a, const Point3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Point3 operator*(double s, const Point3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(const Point3& a, const Point3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(const Point3& a) { return std::sqrt(dot(a, a)); }

}  // namespace tfc
