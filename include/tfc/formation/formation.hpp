#pragma once
/// \file
/// The tensegrity formation of chapter 4 (SPEC section 4) as one hybrid system, for
/// any number of vehicles m >= 2. UV1 is a virtual vehicle (second-order Nomoto, LQR
/// servo autopilot, waypoint guidance); each follower UV(i) hangs on its reference
/// vehicle by a virtual spring-mass-damper link whose force an LQR servo, PID or
/// sliding-mode controller sets. Positions follow eq. 4.1:
///   q(i) = q(parent) + d [cos(theta + psi), sin(theta + psi)].
/// Links do not couple to each other, so the Jacobian is block diagonal and a banded
/// solver keeps the cost linear in m. A vehicle can fail (its follower takes its
/// reference; the chain re-forms with positions kept continuous) and re-join.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tfc/control/filters.hpp"
#include "tfc/control/limits.hpp"
#include "tfc/control/lqr.hpp"
#include "tfc/control/lqr_servo_law.hpp"
#include "tfc/control/pid.hpp"
#include "tfc/control/sliding_mode.hpp"
#include "tfc/guidance/waypoints.hpp"
#include "tfc/models/kinematics.hpp"
#include "tfc/models/nomoto.hpp"
#include "tfc/models/spring_mass_damper.hpp"
#include "tfc/sim/hybrid_system.hpp"

namespace tfc {

enum class LinkController { lqr, pid, smc };

struct VirtualVehicleConfig {
  NomotoSecondOrder ship = NomotoSecondOrder::mariner();
  Eigen::Vector4d q{3, 1000, 1, 1};  ///< LQR servo weights over [xi, psi, r, x3]
  double r = 100;
  double rudder_limit = deg2rad(45);
  WaypointRoute route;
};

struct LinkControllerConfig {
  LinkController type = LinkController::lqr;
  Eigen::Vector3d lqr_q{40, 1000, 10000};  ///< over [xi, d, d']
  double lqr_r = 5;
  Pid pid{0.5, 0, 5, 10};
  SlidingSurface surface{1, 1};
  double relay_amplitude = 10000, hysteresis = 0.01;
  SecondOrderFilter relay_filter{500, 0.8};  ///< after the relay only (section 4.3)
  SmcVariant smc_variant = SmcVariant::relay;
  double boundary_layer = 1;                 ///< phi on S [m]
  double twisting_k1 = 45, twisting_k2 = 1000;  ///< [N / sqrt(m)], [N/s]
};

/// A scheduled change of the chain: vehicle (2..m) fails or re-joins at time t.
struct VehicleEvent {
  int vehicle;
  double t;
  bool rejoin = false;
};

struct FormationConfig {
  int vehicles = 4;
  VirtualVehicleConfig leader;
  SpringMassDamper link_dynamics{};
  LinkControllerConfig controller;
  std::vector<double> theta;  ///< relative orientation of each link [rad], m - 1 entries
  std::shared_ptr<const sim::StepSequence> setpoints;  ///< formation distance [m], all links
  double setpoint_time_constant = 1;  ///< first-order setpoint filter [s]
  double initial_distance = 0;        ///< d(0) of every link [m]
  bool rest_at_setpoint = true;       ///< spring rest length = filtered setpoint (else 0)
  sim::SignalPtr disturbance;         ///< w(t) on every link [N]; null for none
  std::vector<VehicleEvent> events;
};

class Formation final : public sim::HybridSystem {
 public:
  static constexpr int leader_states = 6;  ///< psi, r, x3, x, y, xi
  static constexpr int link_states = 5;    ///< d, d', filtered setpoint, two controller states

  explicit Formation(FormationConfig config) : c_(std::move(config)) {
    if (c_.vehicles < 2) throw InputError(ErrorCode::invalid_argument, "formation: needs at least 2 vehicles");
    if (int(c_.theta.size()) != c_.vehicles - 1)
      throw InputError(ErrorCode::dimension_mismatch,
                       detail::concat("formation: ", c_.vehicles - 1, " relative orientations needed, got ", c_.theta.size()));
    if (!c_.setpoints) throw InputError(ErrorCode::invalid_argument, "formation: no setpoints");
    if (c_.leader.route.waypoints.empty())
      throw InputError(ErrorCode::invalid_argument, "formation: the virtual vehicle has no waypoints");
    for (const auto& e : c_.events)
      if (e.vehicle < 2 || e.vehicle > c_.vehicles)
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("formation: event for vehicle ", e.vehicle, ", which is not a follower (2..", c_.vehicles, ")"));
    const auto& ship = c_.leader.ship;
    Eigen::RowVector3d C(1, 0, 0);
    leader_ = LqrServoLaw::from(lqr_servo(ship.A(), ship.B(), C, Eigen::Matrix4d(c_.leader.q.asDiagonal()),
                                          Eigen::Matrix<double, 1, 1>::Constant(c_.leader.r)));
    if (c_.controller.type == LinkController::lqr) {
      link_design_ = lqr_servo(c_.link_dynamics.A(), c_.link_dynamics.B(), Eigen::RowVector2d(1, 0),
                               Eigen::Matrix3d(c_.controller.lqr_q.asDiagonal()),
                               Eigen::Matrix<double, 1, 1>::Constant(c_.controller.lqr_r));
      link_law_ = LqrServoLaw::from(link_design_);
    }
  }

  int links() const { return c_.vehicles - 1; }
  const FormationConfig& config() const { return c_; }
  const LqrServoResult<double, 2, 1, 1>& link_design() const { return link_design_; }
  const std::vector<double>& waypoint_times() const { return guidance_.reached_times(); }
  /// Bandwidth of the block-diagonal Jacobian (for a banded linear solver).
  static constexpr long bandwidth() { return leader_states - 1; }

  std::size_t state_size() const override { return std::size_t(leader_states + link_states * links()); }

  void initial_state(double* x) override {
    std::fill(x, x + state_size(), 0.0);
    const auto& route = c_.leader.route;
    x[0] = route.initial_heading;
    x[3] = route.start.x;
    x[4] = route.start.y;
    guidance_ = WaypointGuidance(route);
    x[5] = leader_.output(0.0, x) / leader_.Ki;  // bumpless start, as the heading autopilot
    parent_.resize(std::size_t(c_.vehicles) + 1);
    active_.assign(std::size_t(c_.vehicles) + 1, true);
    theta_.assign(std::size_t(c_.vehicles) + 1, 0.0);
    frozen_.assign(std::size_t(c_.vehicles) + 1, Point{});
    relay_.assign(std::size_t(c_.vehicles) + 1, HysteresisRelay{c_.controller.relay_amplitude, c_.controller.hysteresis, 1});
    for (int i = 2; i <= c_.vehicles; ++i) {
      parent_[i] = i - 1;
      theta_[i] = c_.theta[std::size_t(i - 2)];
      double* l = x + link_offset(i);
      l[0] = c_.initial_distance;
      l[2] = c_.initial_distance;  // the setpoint filter starts where the link is
      if (c_.controller.type == LinkController::lqr) l[3] = link_law_.output(0.0, l) / link_law_.Ki;
    }
    for (int i = 2; i <= c_.vehicles; ++i) settle_relay(i, 0.0, x);
  }

  void derivatives(double t, const double* x, double* dx) const override {
    // Virtual vehicle: second-order Nomoto + LQR servo on waypoint guidance.
    const auto ref = guidance_.reference(x[3], x[4], x[0]);
    const double delta = saturate(leader_.output(x[5], x), c_.leader.rudder_limit);
    c_.leader.ship.derivatives(x, delta, dx);
    PlanarKinematics{c_.leader.route.speed}.derivatives(x[0], dx + 3);
    dx[5] = ref.error;
    const double setpoint = c_.setpoints->value(t);
    const double w = c_.disturbance ? c_.disturbance->value(t) : 0.0;
    for (int i = 2; i <= c_.vehicles; ++i) {
      const double* l = x + link_offset(i);
      double* dl = dx + link_offset(i);
      if (!active_[std::size_t(i)]) {
        std::fill(dl, dl + link_states, 0.0);
        continue;
      }
      dl[2] = (setpoint - l[2]) / c_.setpoint_time_constant;
      const double force = link_force(l, setpoint);
      c_.link_dynamics.derivatives(l, force, w, c_.rest_at_setpoint ? l[2] : 0.0, dl);
      const double e = l[2] - l[0];
      switch (c_.controller.type) {
        case LinkController::lqr:
          LqrServoLaw::derivatives(e, dl + 3);
          dl[4] = 0;
          break;
        case LinkController::pid: c_.controller.pid.derivatives(e, l + 3, dl + 3); break;
        case LinkController::smc:
          if (c_.controller.smc_variant == SmcVariant::relay)
            c_.controller.relay_filter.derivatives(relay_[std::size_t(i)].output(), l + 3, dl + 3);
          else
            dl[3] = dl[4] = 0;
          if (c_.controller.smc_variant == SmcVariant::super_twisting)
            dl[3] = super_twisting().derivative(relay_[std::size_t(i)].sign, l[3]);
          break;
      }
    }
  }

  int root_count() const override { return 1 + (switching() ? links() : 0); }
  void roots(double t, const double* x, double* g) const override {
    g[0] = guidance_.acceptance_function(x[3], x[4]);
    if (!switching()) return;
    for (int i = 2; i <= c_.vehicles; ++i)
      g[i - 1] = active_[std::size_t(i)] ? relay_[std::size_t(i)].switching_function(surface(i, t, x)) : 1.0;
  }
  int on_roots(double t, double* x, const int* crossed) override {
    if (crossed[0]) guidance_.advance(t, x[3], x[4], x[0]);
    int switches = 0;
    if (switching())
      for (int i = 2; i <= c_.vehicles; ++i)
        if (crossed[i - 1]) switches += relay_[std::size_t(i)].toggle();
    return switches;
  }

  double next_scheduled(double t) const override {
    double next = c_.setpoints->next_change(t);
    if (c_.disturbance) next = std::min(next, c_.disturbance->next_change(t));
    for (const auto& e : c_.events)
      if (e.t > t + 1e-9 * std::max(1.0, t)) next = std::min(next, e.t);
    return next;
  }
  int on_scheduled(double t, double* x) override {
    for (const auto& e : c_.events)
      if (std::abs(e.t - t) <= 1e-9 * std::max(1.0, t))
        e.rejoin ? rejoin(e.vehicle, x, c_.setpoints->value(t)) : fail(e.vehicle, x, c_.setpoints->value(t));
    int switches = 0;
    if (switching())
      for (int i = 2; i <= c_.vehicles; ++i) switches += settle_relay(i, t, x);
    return switches;
  }

  /// Positions of every vehicle (index 1..m) from eq. 4.1.
  std::vector<Point> positions(const double* x) const {
    std::vector<Point> q(std::size_t(c_.vehicles) + 1);
    q[1] = {x[3], x[4]};
    for (int i = 2; i <= c_.vehicles; ++i) {
      if (!active_[std::size_t(i)]) {
        q[std::size_t(i)] = frozen_[std::size_t(i)];
        continue;
      }
      const Point& p = q[std::size_t(parent_[std::size_t(i)])];
      const double d = x[link_offset(i)], angle = theta_[std::size_t(i)] + x[0];
      q[std::size_t(i)] = {p.x + d * std::cos(angle), p.y + d * std::sin(angle)};
    }
    return q;
  }
  bool active(int vehicle) const { return active_[std::size_t(vehicle)]; }
  int parent(int vehicle) const { return parent_[std::size_t(vehicle)]; }

  std::vector<std::string> output_names() const override {
    std::vector<std::string> names;
    for (int i = 1; i <= c_.vehicles; ++i) {
      names.push_back("uv" + std::to_string(i) + "_x_m");
      names.push_back("uv" + std::to_string(i) + "_y_m");
    }
    names.insert(names.end(), {"psi_deg", "wp_index"});
    for (int j = 1; j < c_.vehicles; ++j)
      for (const char* s : {"_d_m", "_ref_m", "_setpoint_m", "_speed_m_s", "_force_n", "_dist_n", "_active"})
        names.push_back("link" + std::to_string(j) + s);
    return names;
  }
  void outputs(double t, const double* x, double* out) const override {
    const auto q = positions(x);
    for (int i = 1; i <= c_.vehicles; ++i) {
      *out++ = q[std::size_t(i)].x;
      *out++ = q[std::size_t(i)].y;
    }
    *out++ = rad2deg(x[0]);
    *out++ = double(guidance_.active());
    const double w = c_.disturbance ? c_.disturbance->value(t) : 0.0;
    for (int i = 2; i <= c_.vehicles; ++i) {
      const double* l = x + link_offset(i);
      *out++ = l[0];
      *out++ = l[2];
      *out++ = c_.setpoints->value(t);
      *out++ = l[1];
      *out++ = active_[std::size_t(i)] ? link_force(l, c_.setpoints->value(t)) : 0.0;
      *out++ = active_[std::size_t(i)] ? w : 0.0;
      *out++ = active_[std::size_t(i)] ? 1.0 : 0.0;
    }
  }

 private:
  static std::size_t link_offset(int vehicle) { return std::size_t(leader_states + link_states * (vehicle - 2)); }

  /// The force on a link with states l while the formation setpoint is `setpoint`.
  double link_force(const double* l, double setpoint) const {
    const double e = l[2] - l[0];
    switch (c_.controller.type) {
      case LinkController::lqr: return link_law_.output(l[3], l);
      case LinkController::pid: return c_.controller.pid.output(e, l + 3);
      case LinkController::smc:
        switch (c_.controller.smc_variant) {
          case SmcVariant::relay: return SecondOrderFilter::output(l + 3);
          case SmcVariant::boundary_layer:
            return BoundaryLayer{c_.controller.relay_amplitude, c_.controller.boundary_layer}.output(
                surface_of(l, setpoint));
          case SmcVariant::super_twisting: return super_twisting().output(surface_of(l, setpoint), l[3]);
        }
    }
    return 0;
  }
  /// A relay whose switches are located: the dissertation's, or super-twisting's sign.
  bool switching() const {
    return c_.controller.type == LinkController::smc && c_.controller.smc_variant != SmcVariant::boundary_layer;
  }
  SuperTwisting super_twisting() const {
    return {c_.controller.twisting_k1, c_.controller.twisting_k2, c_.controller.relay_amplitude};
  }
  double surface(int i, double t, const double* x) const { return surface_of(x + link_offset(i), c_.setpoints->value(t)); }
  /// S on the filtered setpoint: e = l2 - d, e' = l2' - d' with l2' = (setpoint - l2) / tau.
  double surface_of(const double* l, double setpoint) const {
    return c_.controller.surface(l[2] - l[0], (setpoint - l[2]) / c_.setpoint_time_constant - l[1]);
  }
  int settle_relay(int i, double t, const double* x) {
    if (!switching() || !active_[std::size_t(i)]) return 0;
    auto& relay = relay_[std::size_t(i)];
    const int next = relay.next_sign(surface(i, t, x));
    if (next == relay.sign) return 0;
    relay.sign = next;
    return 1;
  }
  /// Re-hangs `vehicle` on `new_parent`, keeping its position: d and theta from geometry.
  void attach(int vehicle, int new_parent, double* x, const std::vector<Point>& q, double setpoint) {
    const Point& p = q[std::size_t(new_parent)];
    const Point& v = q[std::size_t(vehicle)];
    double* l = x + link_offset(vehicle);
    const double force = active_[std::size_t(vehicle)] ? link_force(l, setpoint) : 0.0;
    const double dx = v.x - p.x, dy = v.y - p.y;
    l[0] = std::hypot(dx, dy);
    l[1] = 0;
    // The setpoint filter restarts from the new distance, so the link walks to its
    // setpoint with the filter's time constant instead of seeing a step; the
    // controller's memory is re-based so that the force stays continuous.
    l[2] = l[0];
    switch (c_.controller.type) {
      case LinkController::lqr: l[3] = -(force + link_law_.Kx(0) * l[0] + link_law_.Kx(1) * l[1]) / link_law_.Ki; break;
      case LinkController::pid: l[4] = 0; break;  // error 0 at the restart: no derivative kick
      case LinkController::smc:  // the filtered relay force is a state already; super-twisting re-bases w
        if (c_.controller.smc_variant == SmcVariant::super_twisting) {
          const double S = surface_of(l, setpoint);
          l[3] = force - c_.controller.twisting_k1 * std::sqrt(std::abs(S)) * (S > 0 ? 1.0 : S < 0 ? -1.0 : 0.0);
        }
        break;
    }
    theta_[std::size_t(vehicle)] = std::atan2(dy, dx) - x[0];
    parent_[std::size_t(vehicle)] = new_parent;
  }
  int follower_of(int vehicle) const {
    for (int i = vehicle + 1; i <= c_.vehicles; ++i)
      if (active_[std::size_t(i)] && parent_[std::size_t(i)] == vehicle) return i;
    return 0;
  }
  void fail(int k, double* x, double setpoint) {
    if (!active_[std::size_t(k)]) return;
    const auto q = positions(x);
    frozen_[std::size_t(k)] = q[std::size_t(k)];
    active_[std::size_t(k)] = false;
    if (const int f = follower_of(k)) attach(f, parent_[std::size_t(k)], x, q, setpoint);
  }
  void rejoin(int k, double* x, double setpoint) {
    if (active_[std::size_t(k)]) return;
    const auto q = positions(x);
    int p = k - 1;
    while (p > 1 && !active_[std::size_t(p)]) --p;
    // k's old follower (now hanging on p) goes back onto k.
    int f = 0;
    for (int i = k + 1; i <= c_.vehicles && !f; ++i)
      if (active_[std::size_t(i)] && parent_[std::size_t(i)] == p) f = i;
    active_[std::size_t(k)] = true;
    attach(k, p, x, q, setpoint);
    if (f) attach(f, k, x, q, setpoint);
  }

  FormationConfig c_;
  LqrServoLaw leader_, link_law_;
  LqrServoResult<double, 2, 1, 1> link_design_{};
  WaypointGuidance guidance_;
  std::vector<int> parent_;
  std::vector<bool> active_;
  std::vector<double> theta_;
  std::vector<Point> frozen_;
  std::vector<HysteresisRelay> relay_;
};

}  // namespace tfc
