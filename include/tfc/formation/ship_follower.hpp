#pragma once
/// \file
/// A ship as a follower: the rudder-limited ship (tfc/models/rudder_limited_ship.hpp: the
/// second-order Nomoto model at its own speed, a first-order surge under a throttle), pure pursuit of its tensegrity point
/// (tfc/guidance/point_tracking.hpp), a heading autopilot (any tfc::Law without switches,
/// designed on the Nomoto model; by default a PD placed on it) and a speed loop. States [psi, r, x3, x, y, u, the autopilot's states]; the rudder and the throttle
/// are clipped to their limits.

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "tfc/control/law_design.hpp"
#include "tfc/formation/follower.hpp"
#include "tfc/models/rudder_limited_ship.hpp"

namespace tfc {

/// The PD that gives the first-order Nomoto model (T = T1 + T2 - T3) the closed loop
/// T psi'' + (1 + K D) psi' + K P psi = K P psi_c with natural frequency wn = bandwidth
/// and damping 1: P = T wn^2 / K, D = (2 wn T - 1) / K (0 if negative). The heading loop
/// must be faster than the pursuit's 1 / approach_time, or the two oscillate.
inline Pid nomoto_heading_pd(const NomotoSecondOrder& ship, double bandwidth) {
  const double T = ship.T1 + ship.T2 - ship.T3, wn = bandwidth;
  return Pid(T * wn * wn / ship.K, 0.0, std::max(0.0, (2 * wn * T - 1) / ship.K), 100.0);
}

struct ShipFollowerConfig {
  NomotoSecondOrder ship = NomotoSecondOrder::mariner();
  FirstOrderSurge surge;
  double rudder_limit = deg2rad(35);
  /// The heading autopilot; none: nomoto_heading_pd, a PD placed on the Nomoto model.
  std::optional<LawSpec> autopilot;
  double heading_bandwidth = 1;  ///< the PD's natural frequency [rad/s], critically damped
  PointPursuit pursuit;
  double speed_response_time = 2;  ///< the speed loop's time constant [s]
  double length = 2;               ///< the hull's length [m]; its size is half of it
};

class ShipFollower final : public Follower {
 public:
  enum : int { psi = RudderLimitedShip::psi, r, x3, px, py, u, law };
  static_assert(int(law) == RudderLimitedShip::states, "the autopilot's states follow the hull's");

  explicit ShipFollower(ShipFollowerConfig c)
      : c_(std::move(c)),
        law_(design_law(c_.autopilot.value_or(nomoto_heading_pd(c_.ship, c_.heading_bandwidth)), c_.ship.A(), c_.ship.B(), Eigen::RowVector3d(1, 0, 0),
                        c_.rudder_limit, "ship follower autopilot")
                 .law),
        hull_{c_.ship, c_.surge, c_.rudder_limit} {
    c_.surge.check();
    c_.pursuit.check();
    if (!(c_.rudder_limit > 0))
      throw InputError(ErrorCode::invalid_argument, "ship follower: rudder_limit must be > 0");
    if (!(c_.length > 0) || !std::isfinite(c_.length))
      throw InputError(ErrorCode::invalid_argument, detail::concat("ship follower: length must be > 0 m, got ", c_.length));
    if (!(c_.heading_bandwidth > 0))
      throw InputError(ErrorCode::invalid_argument, "ship follower: heading_bandwidth must be > 0");
    if (!(c_.speed_response_time > 0))
      throw InputError(ErrorCode::invalid_argument, "ship follower: speed_response_time must be > 0");
    if (law_.switching())
      throw InputError(ErrorCode::invalid_argument,
                       "ship follower: the autopilot may not be a relay (its switches are not located for followers)");
  }
  const ShipFollowerConfig& config() const { return c_; }

  std::string model() const override { return "ship"; }
  int states() const override { return law + law_.states(); }
  double top_speed() const override { return c_.surge.top_speed; }
  double radius() const override { return c_.length / 2; }

  void initial_state(const VehiclePose& start, double* x) const override {
    std::fill(x, x + states(), 0.0);
    x[psi] = start.heading;
    x[px] = start.position.x;
    x[py] = start.position.y;
    x[u] = std::clamp(std::hypot(start.velocity.x, start.velocity.y), 0.0, top_speed());
  }

  void derivatives(const TrackingTarget& target, const double* x, double* dx) const override {
    const auto s = loop(target, x);
    hull_.derivatives(x, law_.output(s.signals, x + law), throttle(s.command, x), dx);
    law_.derivatives(s.signals, x + law, dx + law);
  }

  void coast(const double* x, double* dx) const override {
    hull_.derivatives(x, 0.0, 0.0, dx);
    std::fill(dx + law, dx + states(), 0.0);  // the autopilot holds its states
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
    out[0] = rad2deg(law_.output(s.signals, x + law));
    out[1] = std::clamp(throttle(s.command, x), 0.0, 1.0);
  }
  bool saturated(const TrackingTarget& target, const double* x) const override {
    const auto s = loop(target, x);
    const double thr = throttle(s.command, x);
    return std::abs(law_.output(s.signals, x + law)) >= c_.rudder_limit * (1 - 1e-12) || thr < 0 || thr > 1;
  }

 private:
  struct Loop {
    PointPursuit::Command command;
    LoopSignals signals;
  };
  // The heading loop on the pursuit's command: e = wrap(psi_c - psi), e' = -r (the
  // command's own rate is not fed forward).
  Loop loop(const TrackingTarget& target, const double* x) const {
    const auto command = c_.pursuit.command(target, {x[px], x[py], 0}, x[psi], top_speed());
    return {command, {wrap_angle(command.heading - x[psi]), -x[r], x}};
  }
  double throttle(const PointPursuit::Command& command, const double* x) const {
    return c_.surge.throttle_for(command.speed, x[u], c_.speed_response_time);
  }

  ShipFollowerConfig c_;
  Law law_;
  RudderLimitedShip hull_;  ///< the plant: c_'s ship, surge and rudder limit
};

}  // namespace tfc
