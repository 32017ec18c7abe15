#pragma once
/// \file
/// A ship as a follower: the manoeuvring ship (tfc/models/manoeuvring_ship.hpp: Norrbin's
/// nonlinear Nomoto model with constants that scale with its speed, a rudder servo with
/// angle and rate limits, no steerage at zero speed, a first-order surge under a throttle),
/// pure pursuit of its tensegrity point (tfc/guidance/point_tracking.hpp), a heading
/// autopilot and a speed loop. The autopilot is any tfc::Law without switches, designed on
/// the linear Nomoto model at the design speed; by default a PD placed on it. The current
/// carries it (its position moves at u (cos psi, sin psi) + the current); the pursuit's
/// integral, on by default (T_i = 4 T_a), takes a steady current's error out. States
/// [psi, r, delta, x, y, u, the autopilot's states, the pursuit's integral]; the throttle is
/// clipped to [0, 1].

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "tfc/control/law_design.hpp"
#include "tfc/formation/follower.hpp"
#include "tfc/models/manoeuvring_ship.hpp"

namespace tfc {

/// The PD that gives the first-order Nomoto model the closed loop
/// T psi'' + (1 + K D) psi' + K P psi = K P psi_c with natural frequency wn = bandwidth
/// and damping 1: P = T wn^2 / K, D = (2 wn T - 1) / K (0 if negative). The heading loop
/// must be faster than the pursuit's 1 / approach_time, or the two oscillate.
inline Pid nomoto_heading_pd(const NomotoFirstOrder& ship, double bandwidth) {
  const double T = ship.T, wn = bandwidth;
  return Pid(T * wn * wn / ship.K, 0.0, std::max(0.0, (2 * wn * T - 1) / ship.K), 100.0);
}
/// The same on the second-order model's first-order reduction, T = T1 + T2 - T3.
inline Pid nomoto_heading_pd(const NomotoSecondOrder& ship, double bandwidth) {
  return nomoto_heading_pd(NomotoFirstOrder{ship.K, ship.T1 + ship.T2 - ship.T3}, bandwidth);
}

struct ShipFollowerConfig {
  /// A 2 m hull of the Mariner's form, 3 m/s at full throttle: its rudder, servo and surge
  /// scaled by Froude's time scale (40 deg at 45 deg/s, T_u = 10.6 s).
  ManoeuvringShip hull = ManoeuvringShip::mariner_form(2, 3);
  double design_speed = 1.5;  ///< [m/s]: the autopilot is designed on the hull's linear model here
  /// The heading autopilot; none: nomoto_heading_pd, a PD placed on the linear model.
  std::optional<LawSpec> autopilot;
  double heading_bandwidth = 1;  ///< the PD's natural frequency [rad/s], critically damped
  PointPursuit pursuit{5, 20};     ///< T_a = 5 s, T_i = 4 T_a: critically damped
  double speed_response_time = 2;  ///< the speed loop's time constant [s]
  /// [m/s]: the least speed the pursuit commands, a third of the top speed: a ship turns
  /// only under way (its turning circle is the same at any speed, the time to go round it
  /// is not), and one stopped with its point astern would stay there, its rudder hard over.
  double steerage_way = 1;
};

class ShipFollower final : public Follower {
 public:
  using Hull = ManoeuvringShip;
  enum : int { psi = Hull::psi, r, delta, px, py, u, law };
  static_assert(int(law) == Hull::states, "the autopilot's states follow the hull's");

  explicit ShipFollower(ShipFollowerConfig c) : c_(checked(std::move(c))), law_(autopilot(c_)) {
    if (law_.switching())
      throw InputError(ErrorCode::invalid_argument,
                       "ship follower: the autopilot may not be a relay (its switches are not located for followers)");
  }
  const ShipFollowerConfig& config() const { return c_; }

  std::string model() const override { return "ship"; }
  int states() const override { return integral() + c_.pursuit.states(); }
  Medium medium() const override { return Medium::water; }
  double top_speed() const override { return c_.hull.surge.top_speed; }
  double min_speed() const override { return c_.steerage_way; }
  double radius() const override { return c_.hull.length / 2; }

  void initial_state(const VehiclePose& start, double* x) const override {
    std::fill(x, x + states(), 0.0);
    x[psi] = start.heading;
    x[px] = start.position.x;
    x[py] = start.position.y;
    x[u] = std::clamp(std::hypot(start.velocity.x, start.velocity.y), 0.0, top_speed());
  }

  void derivatives(const TrackingTarget& target, const double* x, double* dx) const override {
    const auto s = loop(target, x);
    c_.hull.derivatives(x, law_.output(s.signals, x + law), throttle(s.command, x), dx);
    drift(target.around.flow, dx);
    law_.derivatives(s.signals, x + law, dx + law);
    c_.pursuit.integrate(target, {x[px], x[py], 0}, s.command, dx + integral());
  }

  void coast(const Surroundings& around, const double* x, double* dx) const override {
    c_.hull.derivatives(x, 0.0, 0.0, dx);  // the rudder servo returns it amidships
    drift(around.flow, dx);
    std::fill(dx + law, dx + states(), 0.0);  // the autopilot and the integral hold their states
  }
  bool pose_from_states() const override { return true; }  // its velocity: dx of the positions, from x alone
  VehiclePose pose(const double* x, const double* dx) const override {
    VehiclePose p;
    p.position = {x[px], x[py], 0};
    p.velocity = {dx[px], dx[py], 0};
    p.heading = x[psi];
    p.heading_rate = x[r];
    return p;
  }

  std::vector<std::string> actuator_names() const override { return {"rudder_deg", "throttle"}; }
  void actuators(const TrackingTarget& target, const double* x, double* out) const override {
    const auto s = loop(target, x);
    out[0] = rad2deg(x[delta]);
    out[1] = std::clamp(throttle(s.command, x), 0.0, 1.0);
  }
  /// At a limit: the rudder at its angle or moving at its rate, or the throttle clipped.
  bool saturated(const TrackingTarget& target, const double* x) const override {
    const auto s = loop(target, x);
    const double thr = throttle(s.command, x);
    const auto& servo = c_.hull.rudder;
    const double rate = servo.rate(x[delta], law_.output(s.signals, x + law));
    return std::abs(x[delta]) >= servo.limit * (1 - 1e-9) || std::abs(rate) >= servo.rate_limit * (1 - 1e-12) ||
           thr < 0 || thr > 1;
  }

 private:
  int integral() const { return law + law_.states(); }  ///< where the pursuit's integral starts
  static void drift(const Point3& current, double* dx) {
    dx[px] += current.x;
    dx[py] += current.y;
  }
  static ShipFollowerConfig checked(ShipFollowerConfig c) {
    c.hull.check();
    c.pursuit.check();
    if (!(c.design_speed > 0) || !std::isfinite(c.design_speed))
      throw InputError(ErrorCode::invalid_argument, detail::concat("ship follower: design_speed must be > 0, got ", c.design_speed));
    if (!(c.heading_bandwidth > 0))
      throw InputError(ErrorCode::invalid_argument, "ship follower: heading_bandwidth must be > 0");
    if (!(c.steerage_way >= 0) || !(c.steerage_way < c.hull.surge.top_speed))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("ship follower: steerage_way must lie in [0, the top speed ", c.hull.surge.top_speed,
                                      " m/s), got ", c.steerage_way));
    if (!(c.speed_response_time > 0))
      throw InputError(ErrorCode::invalid_argument, "ship follower: speed_response_time must be > 0");
    return c;
  }
  static Law autopilot(const ShipFollowerConfig& c) {
    const auto linear = c.hull.linear_at(c.design_speed);
    return design_law(c.autopilot.value_or(nomoto_heading_pd(linear, c.heading_bandwidth)), linear.A(), linear.B(),
                      Eigen::RowVector2d(1, 0), c.hull.rudder.limit, "ship follower autopilot")
        .law;
  }

  struct Loop {
    PointPursuit::Command command;
    LoopSignals signals;
  };
  // The heading loop on the pursuit's command: e = wrap(psi_c - psi), e' = -r (the
  // command's own rate is not fed forward).
  Loop loop(const TrackingTarget& target, const double* x) const {
    const auto command =
        c_.pursuit.command(target, {x[px], x[py], 0}, x[psi], top_speed(), c_.steerage_way, x + integral());
    return {command, {wrap_angle(command.heading - x[psi]), -x[r], x}};
  }
  double throttle(const PointPursuit::Command& command, const double* x) const {
    return c_.hull.surge.throttle_for(command.speed, x[u], c_.speed_response_time);
  }

  ShipFollowerConfig c_;
  Law law_;
};

}  // namespace tfc
