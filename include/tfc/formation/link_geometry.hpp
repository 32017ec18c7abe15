#pragma once
/// \file
/// Where a link puts its follower: eq. 4.1 in the plane, and its extension to space for
/// the 3-D formation of chapter 6 (SPEC section 8). Link j places its follower at
/// distance d from the parent along azimuth theta (from the reference heading psi, in the
/// horizontal plane) and elevation phi (positive up), in the frame turned by the heading
/// psi and pitched by the flight-path angle gamma. With phi = gamma = 0 it is eq. 4.1.
/// Axes: x east, y north, z up; psi counter-clockwise from x, as the chapter 3 ship's.

#include <algorithm>
#include <cmath>

#include "tfc/core/angles.hpp"
#include "tfc/guidance/point_tracking.hpp"

namespace tfc {

/// Eq. 4.1: the end of a link of length d at relative orientation theta, reference heading psi.
inline Point link_end(const Point& parent, double d, double theta, double psi) {
  const double angle = theta + psi;
  return {parent.x + d * std::cos(angle), parent.y + d * std::sin(angle)};
}

/// The link's unit direction in space: (cos phi cos theta, cos phi sin theta, sin phi) in
/// the reference's body axes (x along its velocity, z up), pitched by gamma about its
/// lateral axis, then turned by psi about the vertical.
inline Point3 link_direction(double theta, double phi, double psi, double gamma) {
  const double bx = std::cos(phi) * std::cos(theta), by = std::cos(phi) * std::sin(theta), bz = std::sin(phi);
  const double px = bx * std::cos(gamma) - bz * std::sin(gamma), pz = bx * std::sin(gamma) + bz * std::cos(gamma);
  return {px * std::cos(psi) - by * std::sin(psi), px * std::sin(psi) + by * std::cos(psi), pz};
}

/// The end of a link of length d in space (see link_direction).
inline Point3 link_end(const Point3& parent, double d, double theta, double phi, double psi, double gamma) {
  const Point3 u = link_direction(theta, phi, psi, gamma);
  return {parent.x + d * u.x, parent.y + d * u.y, parent.z + d * u.z};
}

/// Where a vehicle is and how it moves: the frame of the link hung on it.
struct VehiclePose {
  Point3 position, velocity;
  double heading = 0, heading_rate = 0;          ///< psi [rad], psi' [rad/s]
  double flight_path = 0, flight_path_rate = 0;  ///< gamma [rad] (climb positive), gamma'
};

/// A pose as a block's signal (tfc/formation/follower_blocks.hpp): position, velocity,
/// heading and its rate, flight-path angle and its rate.
constexpr int pose_signal_size = 10;
inline void write_pose(const VehiclePose& p, double* y) {
  const double v[pose_signal_size] = {p.position.x, p.position.y, p.position.z, p.velocity.x, p.velocity.y,
                                      p.velocity.z, p.heading,    p.heading_rate, p.flight_path, p.flight_path_rate};
  std::copy(v, v + pose_signal_size, y);
}
inline VehiclePose read_pose(const double* y) {
  return {{y[0], y[1], y[2]}, {y[3], y[4], y[5]}, y[6], y[7], y[8], y[9]};
}

/// A link's state as geometry: its length, azimuth and elevation, and their rates.
struct LinkShape {
  double d = 0, d_rate = 0;
  double theta = 0, theta_rate = 0;
  double phi = 0;
};

/// The end of a link hung on `parent`, in the frame of `frame` (the parent itself, or the
/// virtual vehicle for eq. 4.1), and the end's velocity: the follower's tensegrity point.
/// The direction's rate is a central difference along the angles' rates (step 1e-4 s:
/// truncation 1e-8 (rate)^3, rounding 1e-12).
inline TrackingTarget link_target(const VehiclePose& parent, const VehiclePose& frame, const LinkShape& link) {
  const auto direction = [&](double h) {
    return link_direction(link.theta + link.theta_rate * h, link.phi, frame.heading + frame.heading_rate * h,
                          frame.flight_path + frame.flight_path_rate * h);
  };
  constexpr double h = 1e-4;
  const Point3 u = direction(0), du = (0.5 / h) * (direction(h) - direction(-h));
  return {parent.position + link.d * u, parent.velocity + link.d_rate * u + link.d * du, {}};
}

}  // namespace tfc
