#pragma once
/// \file
/// A fixed-wing aircraft as a follower: the point-mass aircraft with gravity
/// (tfc/models/point_mass_aircraft.hpp) under a PD on its tensegrity point
/// (tfc/guidance/point_tracking.hpp). The PD's acceleration plus gravity is the specific
/// force the aircraft must make: its part along the flight path is the thrust less the
/// drag, its part across is the lift, banked. So the aircraft brakes only by its drag,
/// turns by banking, climbs by lift, and keeps its airspeed between the least it holds
/// (a margin over the stall) and its level top speed. A lost aircraft glides. The wind
/// (target.around.flow) carries it: the PD acts on its velocity over the ground, which a steady
/// wind does not enter except through the air velocity it must fly, so a steady wind leaves
/// no steady error and the law needs no integral for it.
/// A link that chatters (the relay SMC's, at hundreds of rad/s) moves its point's velocity
/// by metres a second each switch: no aircraft follows that, and saturated lift and bank
/// turn the chatter into drift. A first-order filter on the velocity the law is given
/// (velocity_filter_time_constant) passes the point's motion and not its chatter.
/// States [x, y, z, V, gamma, psi], as the model's, then the filtered velocity if any.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "tfc/formation/follower.hpp"
#include "tfc/guidance/point_tracking.hpp"
#include "tfc/models/point_mass_aircraft.hpp"

namespace tfc {

struct AircraftFollowerConfig {
  PointMassAircraft body;
  PdTracking tracking;
  double stall_margin = 1.2;         ///< the least airspeed the law holds, over the stall speed at 1 g
  double speed_response_time = 1;    ///< [s]: how fast the law brings the airspeed back within its range
  double radius = 0;                 ///< [m]; 0: half the span
  /// [s]: the filter on the point's velocity the law tracks; 0: none (the velocity as it is)
  double velocity_filter_time_constant = 0;
};

class AircraftFollower final : public Follower {
 public:
  using Body = PointMassAircraft;

  explicit AircraftFollower(AircraftFollowerConfig c) : c_(c) {
    c_.body.check();
    c_.tracking.check();
    if (!(c_.stall_margin >= 1) || !std::isfinite(c_.stall_margin))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("aircraft follower: stall_margin must be >= 1, got ", c_.stall_margin));
    if (!(c_.speed_response_time > 0) || !std::isfinite(c_.speed_response_time))
      throw InputError(ErrorCode::invalid_argument, detail::concat("aircraft follower: speed_response_time must be > 0 s, got ",
                                                                   c_.speed_response_time));
    if (!(c_.velocity_filter_time_constant >= 0) || !std::isfinite(c_.velocity_filter_time_constant))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("aircraft follower: velocity_filter_time_constant must be >= 0 s, got ",
                                      c_.velocity_filter_time_constant));
    if (c_.radius == 0) c_.radius = c_.body.span / 2;
    if (!(c_.radius > 0) || !std::isfinite(c_.radius))
      throw InputError(ErrorCode::invalid_argument, detail::concat("aircraft follower: radius must be > 0 m, got ", c_.radius));
    least_ = c_.stall_margin * c_.body.stall_speed();
    top_ = c_.body.level_top_speed();
    if (!(least_ < top_))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("aircraft follower: the least airspeed ", least_, " m/s (", c_.stall_margin,
                                      " x the stall speed) is not below the level top speed ", top_, " m/s"));
  }

  const AircraftFollowerConfig& config() const { return c_; }
  std::string model() const override { return "aircraft"; }
  int states() const override { return Body::states + (filtered() ? 3 : 0); }
  bool filtered() const { return c_.velocity_filter_time_constant > 0; }
  double top_speed() const override { return top_; }
  double min_speed() const override { return least_; }
  double radius() const override { return c_.radius; }
  Medium medium() const override { return Medium::air; }

  /// At the start's position, along its velocity, at its speed held within the range (the
  /// start's velocity is taken as its air velocity).
  void initial_state(const VehiclePose& start, double* x) const override {
    const Point3 v = start.velocity;
    const double speed = norm(v), h = std::hypot(v.x, v.y);
    const double init[] = {start.position.x,
                           start.position.y,
                           start.position.z,
                           std::clamp(speed, least_, top_),
                           speed > 0 ? std::atan2(v.z, h) : start.flight_path,
                           speed > 0 ? std::atan2(v.y, v.x) : start.heading};
    std::copy(init, init + Body::states, x);
    if (filtered()) {
      x[Body::states] = v.x;
      x[Body::states + 1] = v.y;
      x[Body::states + 2] = v.z;
    }
  }
  void derivatives(const TrackingTarget& target, const double* x, double* dx) const override {
    c_.body.derivatives(x, command(target, x).command, target.around.flow, dx);
    filter(target.velocity, x, dx);
  }
  /// Lost, it glides in the wind, and its filter follows its own velocity (the point it
  /// re-joins on).
  void coast(const Surroundings& around, const double* x, double* dx) const override {
    c_.body.glide(x, around.flow, dx);
    filter(ground_velocity(x, around.flow), x, dx);
  }
  VehiclePose pose(const double* x, const double* dx) const override {
    const double V = x[Body::airspeed];
    const auto f = Body::frame(x[Body::gamma], x[Body::psi]);
    const Point3 a = dx[Body::airspeed] * f.along + (V * dx[Body::gamma]) * f.up +
                     (V * std::cos(x[Body::gamma]) * dx[Body::psi]) * f.left;  // the wind's own rate left out
    return moving_pose({x[Body::px], x[Body::py], x[Body::pz]}, {dx[Body::px], dx[Body::py], dx[Body::pz]}, a);
  }
  std::vector<std::string> actuator_names() const override { return {"thrust_n", "load_factor", "bank_deg"}; }
  void actuators(const TrackingTarget& target, const double* x, double* out) const override {
    const auto c = command(target, x).command;
    out[0] = c.thrust;
    out[1] = c.load_factor;
    out[2] = rad2deg(c.bank);
  }
  bool saturated(const TrackingTarget& target, const double* x) const override { return command(target, x).limited; }

  struct Tracking {
    Body::Command command;  ///< within the limits
    bool limited = false;   ///< a limit (thrust, lift, bank or the airspeed's range) cut the PD's demand
  };
  /// The command that makes the aircraft's acceleration the PD's, as far as its limits let it.
  Tracking command(const TrackingTarget& target, const double* x) const {
    const auto& b = c_.body;
    const double V = std::max(x[Body::airspeed], 1e-3), g = b.gravity;
    const auto f = Body::frame(x[Body::gamma], x[Body::psi]);
    TrackingTarget seen = target;
    if (filtered()) seen.velocity = {x[Body::states], x[Body::states + 1], x[Body::states + 2]};
    const Point3 a = c_.tracking.acceleration(seen, {x[Body::px], x[Body::py], x[Body::pz]}, V * f.along + target.around.flow);
    const Point3 force = a + Point3{0, 0, g};  // the specific force that accelerates at a
    // Along the path: the airspeed's rate, brought back within [least, top].
    const double wanted = dot(a, f.along), tau = c_.speed_response_time;
    const double rate = std::clamp(wanted, (least_ - V) / tau, (top_ - V) / tau);
    // Across it: the lift, banked towards the demand.
    const double up = dot(force, f.up), left = dot(force, f.left);
    const double wanted_bank = std::atan2(left, up);
    Body::Command c;
    c.bank = std::clamp(wanted_bank, -b.bank_limit, b.bank_limit);
    const double lift = (up * std::cos(c.bank) + left * std::sin(c.bank)) / g;  // the demand's along the banked normal
    c.load_factor = std::clamp(lift, 0.0, b.load_factor_available(V));
    c.thrust = b.mass * (rate + g * std::sin(x[Body::gamma])) + b.drag(V, c.load_factor);
    const Body::Command within = b.limited(c, V);
    const double eps = 1e-9 * (1 + std::abs(c.thrust));
    const bool limited = rate != wanted || std::abs(within.thrust - c.thrust) > eps || c.bank != wanted_bank ||
                         c.load_factor != lift;
    return {within, limited};
  }

 private:
  static Point3 ground_velocity(const double* x, const Point3& wind) {
    return x[Body::airspeed] * Body::frame(x[Body::gamma], x[Body::psi]).along + wind;
  }
  void filter(const Point3& v, const double* x, double* dx) const {
    if (!filtered()) return;
    const double tau = c_.velocity_filter_time_constant, *vf = x + Body::states;
    dx[Body::states] = (v.x - vf[0]) / tau;
    dx[Body::states + 1] = (v.y - vf[1]) / tau;
    dx[Body::states + 2] = (v.z - vf[2]) / tau;
  }
  AircraftFollowerConfig c_;
  double least_ = 0, top_ = 0;
};

}  // namespace tfc
