#pragma once
/// \file
/// The tensegrity formation of chapter 4 (SPEC section 4) as one hybrid system, for
/// any number of vehicles m >= 2. UV1 is a virtual vehicle (second-order Nomoto, LQR
/// servo autopilot, waypoint guidance); each follower UV(i) hangs on its reference
/// vehicle by a virtual spring-mass-damper link whose force an LQR servo, PID or
/// sliding-mode controller sets. Positions follow eq. 4.1:
///   q(i) = q(parent) + d [cos(theta + psi), sin(theta + psi)].
/// In space (chapter 6) the virtual vehicle is a fixed-wing aircraft flying a route with
/// altitudes, and each link has an elevation phi too (tfc/formation/link_geometry.hpp).
/// Its parts: UV1 (tfc/formation/virtual_vehicle.hpp), who hangs on whom
/// (tfc/formation/link_tree.hpp), the configuration (tfc/formation/formation_config.hpp).
/// Links do not couple to each other, so the Jacobian is block diagonal and a banded
/// solver keeps the cost linear in m. A vehicle can fail (its follower takes its
/// reference; the chain re-forms with positions and forces kept continuous) and
/// re-join, its designed orientation restored through the setpoint filter. Every link
/// is the spring-mass-damper plant under a tfc::Law, one copy per link. Through a network
/// each law sees its link as last received, at its vehicle's clock ticks; a link that
/// diverges under the delay is stopped, and the run goes on.

#include <algorithm>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tfc/control/law_design.hpp"
#include "tfc/control/limits.hpp"
#include "tfc/formation/formation_config.hpp"
#include "tfc/formation/link_geometry.hpp"
#include "tfc/formation/link_tree.hpp"
#include "tfc/formation/network.hpp"
#include "tfc/formation/safe_area.hpp"
#include "tfc/formation/virtual_vehicle.hpp"
#include "tfc/models/spring_mass_damper.hpp"
#include "tfc/sim/affine_map.hpp"
#include "tfc/sim/hybrid_system.hpp"

namespace tfc {

class Formation final : public sim::HybridSystem {
 public:
  static constexpr int leader_states = VirtualVehicle::states;  ///< UV1's, first

  explicit Formation(FormationConfig config)
      : c_(std::move(config)), leader_(c_.leader), link_(link_law(c_)), link_size_(3 + link_.law.states()) {
    if (c_.vehicles < 2) throw InputError(ErrorCode::invalid_argument, "formation: needs at least 2 vehicles");
    if (int(c_.theta.size()) != c_.vehicles - 1)
      throw InputError(ErrorCode::dimension_mismatch,
                       detail::concat("formation: ", c_.vehicles - 1, " relative orientations needed, got ", c_.theta.size()));
    if (!c_.phi.empty() && int(c_.phi.size()) != c_.vehicles - 1)
      throw InputError(ErrorCode::dimension_mismatch,
                       detail::concat("formation: ", c_.vehicles - 1, " link elevations needed, got ", c_.phi.size()));
    spatial_ = in_space(c_);
    if (!c_.setpoints) throw InputError(ErrorCode::invalid_argument, "formation: no setpoints");
    for (const auto& e : c_.events)
      if (e.vehicle < 2 || e.vehicle > c_.vehicles)
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("formation: event for vehicle ", e.vehicle, ", which is not a follower (2..", c_.vehicles, ")"));
    for (const auto& g : c_.gusts)
      if (g.vehicle < 2 || g.vehicle > c_.vehicles || !(g.duration > 0))
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("formation: a gust needs a follower (2..", c_.vehicles, ") and a duration > 0, got vehicle ",
                                        g.vehicle, ", ", g.duration, " s"));
    for (const auto& v : c_.visitors) {
      if (v.vehicle < 2 || v.vehicle > c_.vehicles)
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("formation: visitor ", v.vehicle, " is not a follower (2..", c_.vehicles, ")"));
      if (!c_.safe_area)
        throw InputError(ErrorCode::invalid_argument, "formation: visitors join on entering the safe area: give one");
    }
  }

  int links() const { return c_.vehicles - 1; }
  const FormationConfig& config() const { return c_; }
  /// Every link's law as designed (before any state of a run).
  const Law& link_law() const { return link_.law; }
  /// A link's states: d, d', the filtered setpoint, then its law's (any number).
  int link_size() const { return link_size_; }
  /// Every link's A, l' = A l + b between events, where the law is affine (Law::affine;
  /// read off the link once, in initial_state): the Jacobian's blocks and the exact flow.
  const Eigen::MatrixXd& link_matrix() const { return link_jacobian_; }
  /// The links' LQR servo design (an LQR law only).
  const std::optional<DynamicServoDesign>& link_design() const { return link_.lqr; }
  const std::vector<double>& waypoint_times() const { return leader_.waypoint_times(); }
  /// UV1 (its states are the first VirtualVehicle::states).
  const VirtualVehicle& leader() const { return leader_; }
  VirtualVehicle& leader() { return leader_; }
  /// In space: an aircraft leads, or a link has an elevation (the outputs gain uv<i>_z_m).
  bool spatial() const { return spatial_; }
  /// Bandwidth of the block-diagonal Jacobian for a banded linear solver: the virtual
  /// vehicle's block; the solver widens it to a larger link's (sim::Simulation).
  static constexpr long bandwidth() { return leader_states - 1; }

  std::size_t state_size() const override { return link_offset(c_.vehicles + 1); }

  void initial_state(double* x) override {
    std::fill(x, x + state_size(), 0.0);
    leader_.initial_state(x);
    const auto n = std::size_t(c_.vehicles) + 1;
    theta_.assign(n, Rebased{});
    phi_.assign(n, Rebased{});
    frozen_.assign(n, Point3{});
    law_.assign(n, link_.law);
    const double setpoint = c_.setpoints->value(0.0);
    outside_.assign(n, false);
    area_events_.clear();
    std::vector<int> visitors;
    for (const auto& v : c_.visitors) {  // out of the chain, waiting where they are
      visitors.push_back(v.vehicle);
      outside_[std::size_t(v.vehicle)] = true;
      frozen_[std::size_t(v.vehicle)] = v.position;
    }
    tree_.emplace(c_.vehicles, visitors);  // the chain skips the visitors
    for (int i = 2; i <= c_.vehicles; ++i) {
      theta_[std::size_t(i)] = {designed_theta(i), designed_theta(i), 0.0};
      phi_[std::size_t(i)] = {designed_phi(i), designed_phi(i), 0.0};
      double* l = x + link_offset(i);
      l[0] = c_.initial_distance;
      l[2] = c_.initial_distance;  // the setpoint filter starts where the link is
    }
    if (c_.network) {  // every follower starts holding its link's true state
      network_.emplace(*c_.network, c_.vehicles);
      network_->start([&](int i) { return std::pair{x[link_offset(i)], x[link_offset(i) + 1]}; });
      for (int i = 2; i <= c_.vehicles; ++i) {
        if (parent(i) != i - 1) network_->rehang(i, parent(i), 0.0, x[link_offset(i)], 0.0);
        network_->set_active(i, active(i));
      }
    }
    if (c_.safe_area) check_start_in_area(x);
    for (int i = 2; i <= c_.vehicles; ++i) {
      double* l = x + link_offset(i);
      double seen[2];
      law_[std::size_t(i)].rebase(0.0, law_signals(i, l, setpoint, seen), l + 3);
      law_[std::size_t(i)].settle(law_signals(i, l, setpoint, seen));
    }
    if (link_.law.affine())  // every link's law is a copy of one design: one A for all
      link_jacobian_ = sim::linear_part<Eigen::Dynamic, Eigen::Dynamic>(
          [&](const double* l, double* dl) { link_derivatives(2, 0.0, 0.0, l, dl); }, link_size_, link_size_);
    // Events at the start act before the first step (the engine schedules only t > t0).
    for (const auto& e : c_.events)
      if (sim::same_instant(e.t, 0.0)) e.rejoin ? rejoin(e.vehicle, 0.0, x, setpoint) : fail(e.vehicle, 0.0, x, setpoint);
  }

  void derivatives(double t, const double* x, double* dx) const override {
    leader_.derivatives(x, dx);
    const double setpoint = this->setpoint(t), w = disturbance(t);  // once: a sum of signals
    for (int i = 2; i <= c_.vehicles; ++i) {
      double* dl = dx + link_offset(i);
      if (active(i))
        link_derivatives(i, setpoint, w + gust(i, t), x + link_offset(i), dl);
      else
        std::fill(dl, dl + link_size_, 0.0);
    }
  }

  /// The virtual vehicle, then every link: none depends on another's states.
  std::vector<int> jacobian_blocks() const override {
    std::vector<int> blocks{leader_states};
    blocks.insert(blocks.end(), std::size_t(links()), link_size_);
    return blocks;
  }

  /// The links' blocks: their A where the law is affine (read once, exact), else by
  /// differences of the link alone; the virtual vehicle's by differences of its six
  /// states alone. Never the whole right-hand side per column.
  bool knows_jacobian_blocks() const override { return true; }
  void jacobian_block(double t, const double* x, std::size_t block, double* J) const override {
    if (block == 0) {
      sim::difference_jacobian([&](const double* l, double* dl) { leader_.derivatives(l, dl); }, x, leader_states, J);
      return;
    }
    const int i = int(block) + 1;
    Eigen::Map<Eigen::MatrixXd> out(J, link_size_, link_size_);
    if (!active(i)) {
      out.setZero();
    } else if (link_.law.affine()) {
      out = link_jacobian_;
    } else {
      const double setpoint = this->setpoint(t), w = disturbance(t) + gust(i, t);
      sim::difference_jacobian([&](const double* l, double* dl) { link_derivatives(i, setpoint, w, l, dl); },
                               x + link_offset(i), link_size_, J);
    }
  }

  /// The waypoint's, every relay's (a switching law), every follower's signed distance to
  /// the safe area's boundary (with an area).
  int root_count() const override { return area_root() + (c_.safe_area ? links() : 0); }
  void roots(double t, const double* x, double* g) const override {
    g[0] = leader_.waypoint_function(x);
    if (link_.law.switching()) {
      const double setpoint = this->setpoint(t);
      for (int i = 2; i <= c_.vehicles; ++i)
        g[i - 1] = active(i) ? link_switching_function(i, setpoint, x + link_offset(i)) : 1.0;
    }
    if (!c_.safe_area) return;
    const auto q = event_positions(t, x);
    for (int i = 2; i <= c_.vehicles; ++i)  // a failed vehicle's crossings are not the area's to act on
      g[area_root() + i - 2] = active(i)    ? c_.safe_area->signed_distance(q[std::size_t(i)])
                               : outside_[std::size_t(i)] ? c_.safe_area->signed_distance(q[std::size_t(i)]) -
                                                                c_.safe_area->join_margin()
                                                          : 1.0;
  }
  std::vector<int> root_directions() const override {
    std::vector<int> directions(std::size_t(root_count()), 0);  // a relay's function changes with its state
    directions[0] = WaypointGuidance::acceptance_direction;
    return directions;
  }
  int on_roots(double t, double* x, const int* crossed) override {
    if (crossed[0]) leader_.on_waypoint(t, x);
    int switches = 0;
    if (link_.law.switching())
      for (int i = 2; i <= c_.vehicles; ++i)
        if (crossed[i - 1]) switches += switch_link(i);
    if (c_.safe_area)
      for (int i = 2; i <= c_.vehicles; ++i)
        if (const int c = crossed[area_root() + i - 2]) on_area_crossing(i, t, x, c > 0);
    return switches;
  }

  // The parts, for an engine that runs the virtual vehicle and the links apart
  // (tfc/formation/run_by_parts.hpp): the links depend on t and their own states only.

  /// The setpoint and the disturbance every link sees at t.
  double setpoint(double t) const { return c_.setpoints->value(t); }
  double disturbance(double t) const { return c_.disturbance ? c_.disturbance->value(t) : 0.0; }
  /// The gusts' force on vehicle i's link at t, beside the disturbance (their edges are
  /// scheduled times, passed at the edge).
  double gust(int vehicle, double t) const {
    double f = 0;
    for (const auto& g : c_.gusts)
      if (g.vehicle == vehicle && t >= g.t - sim::time_tolerance(g.t) &&
          t < g.t + g.duration - sim::time_tolerance(g.t + g.duration))  // as a signal's edges: passed at the edge
        f += g.force;
    return f;
  }
  /// Vehicle i's link (2..m): the derivatives of its link_size() states l, active or not.
  void link_derivatives(int vehicle, double setpoint, double w, const double* l, double* dl) const {
    dl[2] = (setpoint - l[2]) / c_.setpoint_time_constant;
    double seen[2];
    const auto s = law_signals(vehicle, l, setpoint, seen);
    const Law& law = law_[std::size_t(vehicle)];
    c_.link_dynamics.derivatives(l, law.output(s, l + 3), w, c_.rest_at_setpoint ? l[2] : 0.0, dl);
    law.derivatives(s, l + 3, dl + 3);
  }
  /// Zero where the relay of vehicle i's link switches next (a switching law only).
  double link_switching_function(int vehicle, double setpoint, const double* l) const {
    double seen[2];
    return law_[std::size_t(vehicle)].switching_function(law_signals(vehicle, l, setpoint, seen));
  }
  /// The located switch of vehicle i's relay; returns the switches.
  int switch_link(int vehicle) { return law_[std::size_t(vehicle)].on_switch(); }
  /// Where vehicle i's link states start in the state vector.
  std::size_t link_offset(int vehicle) const { return std::size_t(leader_states + link_size_ * (vehicle - 2)); }

  double next_scheduled(double t) const override {
    double next = c_.setpoints->next_change(t);
    if (c_.disturbance) next = std::min(next, c_.disturbance->next_change(t));
    for (const auto& e : c_.events)
      if (e.t > t && !sim::same_instant(e.t, t)) next = std::min(next, e.t);
    if (network_) next = std::min(next, network_->next_tick(t));
    for (const auto& g : c_.gusts)
      for (double edge : {g.t, g.t + g.duration})
        if (edge > t && !sim::same_instant(edge, t)) next = std::min(next, edge);
    return next;
  }
  int on_scheduled(double t, double* x) override {
    const double setpoint = c_.setpoints->value(t);
    for (const auto& e : c_.events)
      if (sim::same_instant(e.t, t)) e.rejoin ? rejoin(e.vehicle, t, x, setpoint) : fail(e.vehicle, t, x, setpoint);
    if (network_) on_network_tick(t, x);
    int switches = 0;
    for (int i = 2; i <= c_.vehicles; ++i)
      if (active(i)) {
        double seen[2];
        switches += law_[std::size_t(i)].settle(law_signals(i, x + link_offset(i), setpoint, seen));
      }
    return switches;
  }

  /// The orientation of vehicle i's link at t [rad], relative to the virtual vehicle's heading.
  double theta(int vehicle, double t) const { return theta_[std::size_t(vehicle)].at(t, c_.orientation_time_constant); }
  /// The elevation of vehicle i's link at t [rad].
  double phi(int vehicle, double t) const { return phi_[std::size_t(vehicle)].at(t, c_.orientation_time_constant); }
  /// Vehicle i's link as geometry at t, from its states l.
  LinkShape link_shape(int vehicle, double t, const double* l) const {
    const auto& angle = theta_[std::size_t(vehicle)];
    const double tau = c_.orientation_time_constant;
    return {l[0], l[1], angle.at(t, tau), angle.rate(t, tau), phi(vehicle, t)};
  }
  /// The virtual vehicle's pose from the formation's states x and their derivatives dx.
  VehiclePose leader_pose(const double* x, const double* dx) const { return leader_.pose(x, dx); }
  /// Where fail and re-join read the vehicles' positions (index 1..m) at t from the
  /// states x: by default eq. 4.1's (positions); a host whose followers are vehicles gives
  /// their actual positions (tfc/formation/vehicle_formation.hpp).
  using PositionSource = std::function<std::vector<Point3>(double t, const double* x)>;
  void use_positions(PositionSource source) { positions_source_ = std::move(source); }

  /// Positions of every vehicle (index 1..m) at time t from eq. 4.1 (in space: in the
  /// virtual vehicle's heading and flight-path angle).
  std::vector<Point3> positions(double t, const double* x) const {
    std::vector<Point3> q(std::size_t(c_.vehicles) + 1);
    const double gamma = leader_.flight_path(x);
    q[1] = leader_.position(x);
    for (int i : tree_->order()) {
      auto& qi = q[std::size_t(i)];
      const auto& parent = q[std::size_t(this->parent(i))];
      if (!active(i)) {
        qi = frozen_[std::size_t(i)];
      } else if (spatial_) {
        qi = link_end(parent, x[link_offset(i)], theta(i, t), phi(i, t), x[0], gamma);
      } else {  // eq. 4.1 as written (the chapter 4 answers to the last bit)
        const Point p = link_end(Point{parent.x, parent.y}, x[link_offset(i)], theta(i, t), x[0]);
        qi = {p.x, p.y, 0.0};
      }
    }
    return q;
  }
  /// Whether vehicle i's link runs (it is in the chain, and its link has not stopped).
  bool active(int vehicle) const { return tree_->linked(vehicle); }
  /// The safe area's crossings, as acted on.
  const std::vector<AreaEvent>& area_events() const { return area_events_; }
  /// True while vehicle i is out of the chain for being outside the safe area (rejected,
  /// or a visitor not yet joined).
  bool outside(int vehicle) const { return outside_[std::size_t(vehicle)]; }
  /// The followers, every parent before its followers (the order positions are placed in).
  const std::vector<int>& chain_order() const { return tree_->order(); }
  /// The network of the run (none without one).
  const FormationNetwork* network() const { return network_ ? &*network_ : nullptr; }

  int parent(int vehicle) const { return tree_->parent(vehicle); }
  /// Whether initial_state has laid out the chain (parent() is known).
  bool started() const { return tree_.has_value(); }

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
    if (c_.network)  // what each law sees: the distance it holds, and the age of that sample
      for (int j = 1; j < c_.vehicles; ++j)
        for (const char* s : {"_received_m", "_age_s"}) names.push_back("link" + std::to_string(j) + s);
    if (spatial_) {
      for (int i = 1; i <= c_.vehicles; ++i) names.push_back("uv" + std::to_string(i) + "_z_m");
      names.push_back("gamma_deg");
    }
    return names;
  }
  void outputs(double t, const double* x, double* out) const override {
    const auto q = positions(t, x);
    for (int i = 1; i <= c_.vehicles; ++i) {
      *out++ = q[std::size_t(i)].x;
      *out++ = q[std::size_t(i)].y;
    }
    *out++ = rad2deg(x[0]);
    *out++ = double(leader_.active_waypoint());
    const double setpoint = c_.setpoints->value(t), w = disturbance(t);
    for (int i = 2; i <= c_.vehicles; ++i) {
      const double* l = x + link_offset(i);
      *out++ = l[0];
      *out++ = l[2];
      *out++ = setpoint;
      *out++ = l[1];
      *out++ = active(i) ? link_force(i, l, setpoint) : 0.0;
      *out++ = active(i) ? w + gust(i, t) : 0.0;
      *out++ = active(i) ? 1.0 : 0.0;
    }
    if (network_)
      for (int i = 2; i <= c_.vehicles; ++i) {
        const auto& seen = network_->measurement(i);
        *out++ = seen.distance;
        *out++ = t - seen.taken;
      }
    if (spatial_) {
      for (int i = 1; i <= c_.vehicles; ++i) *out++ = q[std::size_t(i)].z;
      *out++ = rad2deg(leader_.flight_path(x));
    }
  }

 private:
  /// An angle re-based at t0 from `from`, approaching `to` with the setpoint filter.
  struct Rebased {
    double from = 0, to = 0, t0 = 0;
    double at(double t, double tau) const {  // tau: the orientation time constant
      return from == to ? to : to + wrap_angle(from - to) * std::exp(-(t - t0) / tau);
    }
    double rate(double t, double tau) const {
      return from == to ? 0.0 : -wrap_angle(from - to) * std::exp(-(t - t0) / tau) / tau;
    }
  };
  double designed_theta(int vehicle) const { return c_.theta[std::size_t(vehicle - 2)]; }
  double designed_phi(int vehicle) const { return c_.phi.empty() ? 0.0 : c_.phi[std::size_t(vehicle - 2)]; }

  static DesignedLaw link_law(const FormationConfig& c) {
    return design_law(c.link_law, c.link_dynamics.A(), c.link_dynamics.B(), Eigen::RowVector2d(1, 0), 0.0, "formation link");
  }
  /// A link's loop on the filtered setpoint: e = l2 - d, e' = l2' - d' with
  /// l2' = (setpoint - l2) / tau; the plant states [d, d'].
  LoopSignals link_signals(const double* l, double setpoint) const {
    return {l[2] - l[0], (setpoint - l[2]) / c_.setpoint_time_constant - l[1], l};
  }
  /// Every vehicle of the chain starts inside the safe area, every visitor outside.
  void check_start_in_area(const double* x) const {
    const auto q = positions(0.0, x);
    for (int i = 2; i <= c_.vehicles; ++i) {
      const double d = c_.safe_area->signed_distance(q[std::size_t(i)]);
      if (active(i) && !(d > 0))
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("formation: vehicle ", i, " starts ", -d, " m outside the safe area"));
      if (outside_[std::size_t(i)] && !(d < c_.safe_area->join_margin()))
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("formation: visitor ", i, " starts ", d,
                                        " m inside the safe area (it would join at once): start it outside"));
    }
  }
  /// Where the safe area's root functions start.
  int area_root() const { return 1 + (link_.law.switching() ? links() : 0); }
  /// Vehicle i crossed the area's boundary at t: leaving, it is rejected (as on a
  /// failure); entering from outside the chain, it joins at the end or in its old slot.
  void on_area_crossing(int vehicle, double t, double* x, bool entered) {
    const double setpoint = this->setpoint(t);
    if (!entered && active(vehicle)) {
      fail(vehicle, t, x, setpoint);
      outside_[std::size_t(vehicle)] = true;
      area_events_.push_back({t, vehicle, false, 0});
    } else if (entered && outside_[std::size_t(vehicle)]) {
      outside_[std::size_t(vehicle)] = false;
      if (c_.safe_area->join() == SafeArea::Join::slot) {
        rejoin(vehicle, t, x, setpoint);
      } else {  // hung on the chain's last vehicle, at rest, at the bearing it joined at: coming
                // from afar, a turn to its designed one would sweep its point through the outside
        const auto q = event_positions(t, x);
        const auto joined = tree_->join_at_tail(vehicle);
        if (network_) network_->set_active(vehicle, true);
        attach(vehicle, joined.parent, t, x, q, setpoint, 0.0, false);
      }
      area_events_.push_back({t, vehicle, true, parent(vehicle)});
    }
  }
  /// What vehicle i's law sees: its link's signals, or through a network the distance and
  /// rate it last received (into `seen`, the plant states the law reads).
  LoopSignals law_signals(int vehicle, const double* l, double setpoint, double* seen) const {
    if (!network_) return link_signals(l, setpoint);
    const auto& m = network_->measurement(vehicle);
    seen[0] = m.distance;
    seen[1] = m.rate;
    return {l[2] - m.distance, (setpoint - l[2]) / c_.setpoint_time_constant - m.rate, seen};
  }
  double link_force(int vehicle, const double* l, double setpoint) const {
    double seen[2];
    return law_[std::size_t(vehicle)].output(law_signals(vehicle, l, setpoint, seen), l + 3);
  }
  /// The clocks that tick at t take, send and receive their samples; a link whose distance
  /// has left its filtered setpoint by the network's divergence bound is stopped there.
  void on_network_tick(double t, double* x) {
    const auto formation = [&] {
      std::vector<double> s(2 * std::size_t(links()));
      for (int i = 2; i <= c_.vehicles; ++i) {
        s[2 * std::size_t(i - 2)] = x[link_offset(i)];
        s[2 * std::size_t(i - 2) + 1] = x[link_offset(i) + 1];
      }
      return s;
    };
    const auto truth = [&](int i) { return std::pair{x[link_offset(i)], x[link_offset(i) + 1]}; };
    network_->tick(t, formation, truth);
    for (int i = 2; i <= c_.vehicles; ++i) {
      const double* l = x + link_offset(i);
      if (active(i) && network_->diverges(i, t, l[0] - l[2])) {
        frozen_[std::size_t(i)] = positions(t, x)[std::size_t(i)];
        tree_->stop(i);  // the vehicle is still there: it goes on relaying
        x[link_offset(i) + 1] = 0;          // the link stopped where it crossed the bound
      }
    }
  }
  /// Gives `vehicle`, re-hung on `new_parent` at time t, keeping its position (d and theta
  /// from the geometry) and giving its link the force `force`; with `restore`, theta
  /// then returns to the designed one.
  void attach(int vehicle, int new_parent, double t, double* x, const std::vector<Point3>& q, double setpoint,
              double force, bool restore) {
    const Point3& p = q[std::size_t(new_parent)];
    const Point3& v = q[std::size_t(vehicle)];
    double* l = x + link_offset(vehicle);
    const double dx = v.x - p.x, dy = v.y - p.y, dz = v.z - p.z;
    l[0] = spatial_ ? std::sqrt(dx * dx + dy * dy + dz * dz) : std::hypot(dx, dy);
    l[1] = 0;
    // The setpoint filter restarts from the new distance, so the link walks to its
    // setpoint with the filter's time constant instead of seeing a step; the law is
    // re-based so that the force stays continuous.
    l[2] = l[0];
    if (network_) network_->rehang(vehicle, new_parent, t, l[0], l[1]);
    Law& law = law_[std::size_t(vehicle)];
    double seen[2];
    law.rebase(force, law_signals(vehicle, l, setpoint, seen), l + 3);
    law.settle(law_signals(vehicle, l, setpoint, seen));
    double geometric = std::atan2(dy, dx) - x[0], elevation = 0;
    if (spatial_) {  // the azimuth and elevation in the virtual vehicle's frame (link_direction inverted)
      const double psi = x[0], gamma = leader_.flight_path(x);
      const double px = dx * std::cos(psi) + dy * std::sin(psi), py = -dx * std::sin(psi) + dy * std::cos(psi);
      const double bx = px * std::cos(gamma) + dz * std::sin(gamma), bz = -px * std::sin(gamma) + dz * std::cos(gamma);
      geometric = std::atan2(py, bx);
      elevation = std::atan2(bz, std::hypot(bx, py));
    }
    theta_[std::size_t(vehicle)] = {geometric, restore ? designed_theta(vehicle) : geometric, t};
    if (spatial_) phi_[std::size_t(vehicle)] = {elevation, restore ? designed_phi(vehicle) : elevation, t};
  }
  std::vector<Point3> event_positions(double t, const double* x) const {
    return positions_source_ ? positions_source_(t, x) : positions(t, x);
  }
  /// Vehicle k leaves the chain: its followers hang on its parent, keeping their forces.
  void fail(int k, double t, double* x, double setpoint) {
    if (!tree_->in_chain(k)) return;
    const auto q = event_positions(t, x);
    frozen_[std::size_t(k)] = q[std::size_t(k)];
    if (network_) network_->set_active(k, false);
    for (const auto& r : tree_->fail(k))
      attach(r.vehicle, r.parent, t, x, q, setpoint, link_force(r.vehicle, x + link_offset(r.vehicle), setpoint), false);
  }
  /// Vehicle k re-joins in its slot at rest (not with the force it failed with); whoever
  /// hung there goes onto it, keeping its force.
  void rejoin(int k, double t, double* x, double setpoint) {
    if (active(k)) return;
    const auto q = event_positions(t, x);
    const auto moves = tree_->rejoin(k);
    if (network_) network_->set_active(k, true);
    for (const auto& r : moves)
      attach(r.vehicle, r.parent, t, x, q, setpoint,
             r.vehicle == k ? 0.0 : link_force(r.vehicle, x + link_offset(r.vehicle), setpoint), true);
  }

  FormationConfig c_;
  VirtualVehicle leader_;
  DesignedLaw link_;      ///< the links' law as designed
  std::vector<Law> law_;  ///< each link's own copy (its relay state), index 2..m
  int link_size_;
  Eigen::MatrixXd link_jacobian_;  ///< an affine law's A
  std::optional<LinkTree> tree_;
  std::vector<Rebased> theta_, phi_;
  std::vector<Point3> frozen_;
  PositionSource positions_source_;
  bool spatial_ = false;
  std::optional<FormationNetwork> network_;
  std::vector<bool> outside_;
  std::vector<AreaEvent> area_events_;
};

}  // namespace tfc
