#pragma once
/// \file
/// A point mass as a follower, in the plane or in space: the double integrator with its
/// thrust limit (tfc/models/point_mass.hpp) under a PD on its tensegrity point
/// (tfc/guidance/point_tracking.hpp). Its heading and flight-path angle are those of its
/// velocity (the frame of a link hung on it). States [x, y, z, vx, vy, vz].

#include <algorithm>
#include <cmath>
#include <limits>

#include "tfc/formation/follower.hpp"
#include "tfc/models/point_mass.hpp"

namespace tfc {

struct PointMassFollowerConfig {
  PointMass body;
  PdTracking tracking;
  /// [m/s]: a point mass is bound by its thrust, not a speed (summary.json: null)
  double top_speed = std::numeric_limits<double>::infinity();
  double radius = 1;  ///< [m]: a small vehicle's (a 2 m wingspan)
};

class PointMassFollower final : public Follower {
 public:
  explicit PointMassFollower(PointMassFollowerConfig c) : c_(c) {
    c_.body.check();
    c_.tracking.check();
    if (!(c_.radius > 0) || !std::isfinite(c_.radius))
      throw InputError(ErrorCode::invalid_argument, detail::concat("point mass follower: radius must be > 0 m, got ", c_.radius));
  }

  std::string model() const override { return "point_mass"; }
  int states() const override { return PointMass::states; }
  double top_speed() const override { return c_.top_speed; }
  double radius() const override { return c_.radius; }

  void initial_state(const VehiclePose& start, double* x) const override {
    const Point3 p = start.position, v = start.velocity;
    const double init[] = {p.x, p.y, p.z, v.x, v.y, v.z};
    std::copy(init, init + PointMass::states, x);
  }
  void derivatives(const TrackingTarget& target, const double* x, double* dx) const override {
    const Point3 f = force(target, x);
    const double F[] = {f.x, f.y, f.z};
    c_.body.derivatives(x, F, dx);
  }
  void coast(const Surroundings&, const double* x, double* dx) const override {
    const double none[3] = {0, 0, 0};
    c_.body.derivatives(x, none, dx);
  }
  VehiclePose pose(const double* x, const double* dx) const override {
    return moving_pose({x[0], x[1], x[2]}, {x[3], x[4], x[5]}, {dx[3], dx[4], dx[5]});
  }
  std::vector<std::string> actuator_names() const override { return {"force_n"}; }
  void actuators(const TrackingTarget& target, const double* x, double* out) const override {
    const Point3 f = force(target, x);
    out[0] = norm(c_.body.force_scale(f.x, f.y, f.z) * f);
  }
  bool saturated(const TrackingTarget& target, const double* x) const override {
    const Point3 f = force(target, x);
    return norm(f) >= c_.body.force_limit;
  }

  bool commands_acceleration() const override { return true; }
  Point3 tracking_acceleration(const TrackingTarget& target, const double* x) const override {
    const Point3 f = force(target, x);
    return (c_.body.force_scale(f.x, f.y, f.z) / c_.body.mass) * f;
  }
  double acceleration_limit() const override { return c_.body.force_limit / c_.body.mass; }
  void derivatives_under(const Point3& a, const double* x, double* dx) const override {
    const double F[] = {c_.body.mass * a.x, c_.body.mass * a.y, c_.body.mass * a.z};
    c_.body.derivatives(x, F, dx);
  }
  void actuators_under(const Point3& a, const double*, double* out) const override { out[0] = c_.body.mass * norm(a); }

 private:
  Point3 force(const TrackingTarget& target, const double* x) const {
    return c_.body.mass * c_.tracking.acceleration(target, {x[0], x[1], x[2]}, {x[3], x[4], x[5]});
  }
  PointMassFollowerConfig c_;
};

}  // namespace tfc
