#pragma once
/// \file
/// Tracking a moving point (chapter 6 followers, SPEC section 8): the tensegrity point a
/// link gives its follower, p_ref(t) with velocity v_ref(t).
/// - PointPursuit, for vehicles steered by heading and speed (ships, robots): the desired
///   velocity v_ref + (p_ref - p) / approach_time, clipped to the vehicle's top speed. Its
///   direction is the heading command: line-of-sight guidance on the moving point, with a
///   look-ahead of |v_ref| approach_time. Its length, scaled down by the cosine of the
///   heading error, is the speed command, so a vehicle pointing the wrong way turns first;
///   a ship, which turns only under way, is given a least speed (its steerage way).
///   With an integral time T_i it adds the error's integral, v_d += (1 / (T_a T_i)) int e:
///   a steady current then leaves no steady error (e'' + e' / T_a + e / (T_a T_i) = 0,
///   critically damped at T_i = 4 T_a). The integral is held while the command is at a
///   limit (conditional integration, the anti-windup).
/// - PdTracking, for force-commanded vehicles (point masses): a PD on the position error
///   plus the reference's velocity, e'' + 2 zeta wn e' + wn^2 e = 0 while unclipped.

#include <algorithm>
#include <cmath>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"

namespace tfc {

/// What the environment does to a vehicle at an instant (tfc/models/environment.hpp), in
/// the earth frame: the flow of its medium (the current for a ship, the wind for an
/// aircraft) [m/s], and a force on it (the waves' drift on a ship) [N].
struct Surroundings {
  Point3 flow, force;
};

/// The point a follower tracks, and its velocity; and the follower's surroundings.
struct TrackingTarget {
  Point3 position, velocity;
  Surroundings around;
};

struct PointPursuit {
  double approach_time = 5;  ///< [s]: the position error's share of the desired velocity
  double integral_time = 0;  ///< T_i [s]: the integral's; 0: none

  void check() const {
    if (!(approach_time > 0) || !std::isfinite(approach_time))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("pursuit: approach_time must be > 0, got ", approach_time));
    if (!(integral_time >= 0) || !std::isfinite(integral_time))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("pursuit: integral_time must be >= 0 (0: none), got ", integral_time));
  }
  bool integrates() const { return integral_time > 0; }
  /// States of its integral: the error's in x and y.
  int states() const { return integrates() ? 2 : 0; }

  struct Command {
    double heading;        ///< [rad]; the vehicle's own when the desired velocity vanishes
    double speed;          ///< [m/s], >= 0
    bool limited = false;  ///< the desired speed clipped to the top or the least, or turned away by more than 45 deg
  };
  /// The command for a vehicle at `position` heading `heading` whose top speed is
  /// `top_speed`, and which keeps at least `least_speed` while it tracks; `integral`: its
  /// integral's states (states() of them).
  Command command(const TrackingTarget& target, const Point3& position, double heading, double top_speed,
                  double least_speed = 0, const double* integral = nullptr) const {
    const Point3 e = target.position - position;
    double vx = target.velocity.x + e.x / approach_time, vy = target.velocity.y + e.y / approach_time;
    if (integrates() && integral) {
      vx += integral[0] / (approach_time * integral_time);
      vy += integral[1] / (approach_time * integral_time);
    }
    const double v = std::hypot(vx, vy);
    if (!(v > 1e-9)) return {heading, 0.0, least_speed > 0};
    const double desired = std::atan2(vy, vx), turn = std::cos(wrap_angle(desired - heading));
    const double speed = std::min(v, top_speed) * std::max(0.0, turn);
    return {desired, std::max(speed, least_speed), v > top_speed || speed < least_speed || turn < std::sqrt(0.5)};
  }
  /// The integral's rates: the position error, held (0) while the command is limited.
  void integrate(const TrackingTarget& target, const Point3& position, const Command& command, double* d) const {
    if (!integrates()) return;
    d[0] = command.limited ? 0.0 : target.position.x - position.x;
    d[1] = command.limited ? 0.0 : target.position.y - position.y;
  }
};

struct PdTracking {
  double natural_frequency = 1;  ///< wn [rad/s]
  double damping = 1;            ///< zeta

  void check() const {
    if (!(natural_frequency > 0) || !std::isfinite(natural_frequency))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("PD tracking: natural_frequency must be > 0, got ", natural_frequency));
    if (!(damping > 0) || !std::isfinite(damping))
      throw InputError(ErrorCode::invalid_argument, detail::concat("PD tracking: damping must be > 0, got ", damping));
  }
  /// The acceleration command for a vehicle at `position` moving at `velocity`.
  Point3 acceleration(const TrackingTarget& target, const Point3& position, const Point3& velocity) const {
    const double kp = natural_frequency * natural_frequency, kd = 2 * damping * natural_frequency;
    return kp * (target.position - position) + kd * (target.velocity - velocity);
  }
};

}  // namespace tfc
