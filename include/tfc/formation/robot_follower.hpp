#pragma once
/// \file
/// A differential-drive robot as a follower: the NXT's tricycle and motors
/// (tfc/models/differential_drive.hpp), pure pursuit of its tensegrity point, a yaw-rate
/// command proportional to the heading error, both turned into wheel powers clipped to
/// +-100 %. States [x, y, heading, left rim speed, right rim speed].

#include <algorithm>
#include <cmath>

#include "tfc/formation/follower.hpp"
#include "tfc/models/differential_drive.hpp"

namespace tfc {

struct RobotFollowerConfig {
  DifferentialDrive drive;
  PointPursuit pursuit{2.0};
  double heading_time_constant = 0.5;  ///< yaw rate = heading error / this [s]
  double radius = 0.1;                 ///< [m]: the NXT tricycle is some 0.2 m long
};

class RobotFollower final : public Follower {
 public:
  explicit RobotFollower(RobotFollowerConfig c) : c_(std::move(c)) {
    c_.pursuit.check();
    if (!(c_.radius > 0) || !std::isfinite(c_.radius))
      throw InputError(ErrorCode::invalid_argument, detail::concat("robot follower: radius must be > 0 m, got ", c_.radius));
    if (!(c_.heading_time_constant > 0))
      throw InputError(ErrorCode::invalid_argument, "robot follower: heading_time_constant must be > 0");
  }

  std::string model() const override { return "robot"; }
  int states() const override { return DifferentialDrive::states; }
  double top_speed() const override { return c_.drive.top_speed(); }
  double radius() const override { return c_.radius; }

  void initial_state(const VehiclePose& start, double* x) const override {
    const double v = std::clamp(std::hypot(start.velocity.x, start.velocity.y), 0.0, top_speed());
    x[0] = start.position.x;
    x[1] = start.position.y;
    x[2] = start.heading;
    x[3] = x[4] = v;
  }
  void derivatives(const TrackingTarget& target, const double* x, double* dx) const override {
    const auto p = powers(target, x);
    c_.drive.derivatives(x, std::clamp(p.left, -100.0, 100.0), std::clamp(p.right, -100.0, 100.0), dx);
  }
  void coast(const Surroundings&, const double* x, double* dx) const override { c_.drive.derivatives(x, 0.0, 0.0, dx); }
  bool pose_from_states() const override { return true; }  // its rates: of its rim speeds, states
  VehiclePose pose(const double* x, const double* dx) const override {
    VehiclePose p;
    p.position = {x[0], x[1], 0};
    p.velocity = {dx[0], dx[1], 0};
    p.heading = x[2];
    p.heading_rate = dx[2];
    return p;
  }
  std::vector<std::string> actuator_names() const override { return {"left_pct", "right_pct"}; }
  void actuators(const TrackingTarget& target, const double* x, double* out) const override {
    const auto p = powers(target, x);
    out[0] = std::clamp(p.left, -100.0, 100.0);
    out[1] = std::clamp(p.right, -100.0, 100.0);
  }
  bool saturated(const TrackingTarget& target, const double* x) const override {
    const auto p = powers(target, x);
    return std::abs(p.left) >= 100 || std::abs(p.right) >= 100;
  }

 private:
  struct Powers {
    double left, right;  ///< [%], unclipped
  };
  Powers powers(const TrackingTarget& target, const double* x) const {
    const auto command = c_.pursuit.command(target, {x[0], x[1], 0}, x[2], top_speed());
    const double yaw_rate = wrap_angle(command.heading - x[2]) / c_.heading_time_constant;
    const double half = yaw_rate * c_.drive.track / 2, scale = 100 / top_speed();
    return {(command.speed - half) * scale / c_.drive.left_efficiency,
            (command.speed + half) * scale / c_.drive.right_efficiency};
  }

  RobotFollowerConfig c_;
};

}  // namespace tfc
