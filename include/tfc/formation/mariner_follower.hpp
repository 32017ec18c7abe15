#pragma once
/// \file
/// The nonlinear Mariner as a follower (tfc/models/mariner.hpp): the 160.9 m ship with its
/// rudder servo, pure pursuit of its tensegrity point, a heading PD (or PID) placed on its
/// linearised Nomoto model, and a speed loop. The model's surge is a perturbation about the
/// service speed with the propeller at its service setting; the speed loop adds the surge
/// acceleration a propeller change would give, a = -X(u_c) + (u_c - U) / tau (X: the
/// hull's surge acceleration in steady straight running at u_c, so that a = 0 there at the
/// service speed), bounded by +-surge_acceleration_limit, the commanded speed held within
/// [min_speed, top_speed] where the perturbation model holds. The current carries it, and
/// the pursuit's integral (T_i = 4 T_a) takes a steady current's error out. States
/// [psi, r, u, v, delta, x, y, the autopilot's states, the pursuit's integral].

#include <algorithm>
#include <cmath>
#include <optional>

#include "tfc/control/law_design.hpp"
#include "tfc/formation/follower.hpp"
#include "tfc/formation/ship_follower.hpp"  // nomoto_heading_pd
#include "tfc/models/mariner.hpp"

namespace tfc {

struct MarinerFollowerConfig {
  MarinerNonlinear ship;
  /// [m/s], the speed loop's range: the perturbation model about 7.7 m/s holds within some
  /// 30 % (at 3 m/s, far outside it, the ship turned against its rudder)
  double min_speed = 5.5, top_speed = 9.5;
  double surge_acceleration_limit = 0.1;  ///< [m/s^2], the propeller's authority
  double speed_response_time = 60;       ///< [s]
  std::optional<Pid> autopilot;          ///< none: a PD placed on the linearised Nomoto model
  double heading_bandwidth = 0.1;        ///< the PD's natural frequency [rad/s]
  PointPursuit pursuit{60, 240};  ///< T_a = 60 s, T_i = 4 T_a: critically damped
};

class MarinerFollower final : public Follower {
 public:
  using M = MarinerNonlinear;

  explicit MarinerFollower(MarinerFollowerConfig c) : c_(std::move(c)), law_(autopilot(c_)) {
    c_.pursuit.check();
    if (!(c_.min_speed > 0 && c_.min_speed < c_.top_speed))
      throw InputError(ErrorCode::invalid_argument, "Mariner follower: needs 0 < min_speed < top_speed");
    if (!(c_.surge_acceleration_limit > 0) || !(c_.speed_response_time > 0) || !(c_.heading_bandwidth > 0))
      throw InputError(ErrorCode::invalid_argument,
                       "Mariner follower: surge_acceleration_limit, speed_response_time and heading_bandwidth must be > 0");
  }

  std::string model() const override { return "mariner"; }
  int states() const override { return integral() + c_.pursuit.states(); }
  Medium medium() const override { return Medium::water; }
  double top_speed() const override { return c_.top_speed; }
  double min_speed() const override { return c_.min_speed; }
  double radius() const override { return c_.ship.length / 2; }

  void initial_state(const VehiclePose& start, double* x) const override {
    std::fill(x, x + states(), 0.0);
    x[M::psi] = start.heading;
    x[M::x] = start.position.x;
    x[M::y] = start.position.y;
    const double speed = std::clamp(std::hypot(start.velocity.x, start.velocity.y), c_.min_speed, c_.top_speed);
    x[M::u] = speed - c_.ship.service_speed;
  }
  void derivatives(const TrackingTarget& target, const double* x, double* dx) const override {
    const auto s = loop(target, x);
    c_.ship.derivatives(x, law_.output(s.signals, x + M::states()), dx);
    dx[M::u] += surge(s.command, x);
    drift(target.around, x, dx);
    law_.derivatives(s.signals, x + M::states(), dx + M::states());
    c_.pursuit.integrate(target, {x[M::x], x[M::y], 0}, s.command, dx + integral());
  }
  void coast(const Surroundings& around, const double* x, double* dx) const override {  // propeller at its service setting, rudder amidships
    c_.ship.derivatives(x, 0.0, dx);
    drift(around, x, dx);
    std::fill(dx + M::states(), dx + states(), 0.0);
  }
  bool pose_from_states() const override { return true; }  // its velocity: dx of the positions, from x alone
  VehiclePose pose(const double* x, const double* dx) const override {
    VehiclePose p;
    p.position = {x[M::x], x[M::y], 0};
    p.velocity = {dx[M::x], dx[M::y], 0};
    p.heading = x[M::psi];
    p.heading_rate = x[M::r];
    return p;
  }
  std::vector<std::string> actuator_names() const override { return {"rudder_deg", "surge_accel_m_s2"}; }
  void actuators(const TrackingTarget& target, const double* x, double* out) const override {
    out[0] = rad2deg(x[M::delta]);
    out[1] = surge(loop(target, x).command, x);
  }
  bool saturated(const TrackingTarget& target, const double* x) const override {
    return std::abs(x[M::delta]) >= c_.ship.rudder_limit * (1 - 1e-9) ||
           std::abs(surge(loop(target, x).command, x)) >= c_.surge_acceleration_limit;
  }

 private:
  int integral() const { return M::states() + law_.states(); }  ///< where the pursuit's integral starts
  /// The current carries it; the waves' drift force accelerates its surge and sway.
  void drift(const Surroundings& around, const double* x, double* dx) const {
    dx[M::x] += around.flow.x;
    dx[M::y] += around.flow.y;
    if (around.force.x != 0 || around.force.y != 0) {
      const double c = std::cos(x[M::psi]), s = std::sin(x[M::psi]);
      const auto a = c_.ship.force_accelerations(around.force.x * c + around.force.y * s, -around.force.x * s + around.force.y * c, 0);
      dx[M::u] += a[0];
      dx[M::v] += a[1];
      dx[M::r] += a[2];
    }
  }
  struct Loop {
    PointPursuit::Command command;
    LoopSignals signals;
  };
  static Law autopilot(const MarinerFollowerConfig& c) {
    if (c.autopilot) return Law(*c.autopilot);
    return Law(nomoto_heading_pd(c.ship.linearised_nomoto(), c.heading_bandwidth));
  }
  Loop loop(const TrackingTarget& target, const double* x) const {
    const auto command =
        c_.pursuit.command(target, {x[M::x], x[M::y], 0}, x[M::psi], c_.top_speed, c_.min_speed, x + integral());
    return {command, {wrap_angle(command.heading - x[M::psi]), -x[M::r], x}};
  }
  /// The speed loop's surge acceleration, within the propeller's authority.
  double surge(const PointPursuit::Command& command, const double* x) const {
    const double U0 = c_.ship.service_speed, speed = c_.ship.speed(x);
    const double hull = c_.ship.accelerations(command.speed - U0, 0, 0, 0)[0];
    const double a = -hull + (command.speed - speed) / c_.speed_response_time;
    return std::clamp(a, -c_.surge_acceleration_limit, c_.surge_acceleration_limit);
  }

  MarinerFollowerConfig c_;
  Law law_;
};

}  // namespace tfc
