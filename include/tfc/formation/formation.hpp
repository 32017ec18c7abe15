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
/// Its parts, each a header: UV1 (tfc/formation/virtual_vehicle.hpp), the links
/// (formation_link.hpp), who hangs on whom (link_tree.hpp), where the vehicles are
/// (chain_geometry.hpp), the event sources (the safe area: area_watch.hpp; the network's
/// clocks: network.hpp; failures, re-joins and gusts: formation_config.hpp).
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
#include "tfc/formation/area_watch.hpp"
#include "tfc/formation/chain_geometry.hpp"
#include "tfc/formation/formation_blocks.hpp"
#include "tfc/formation/formation_config.hpp"
#include "tfc/formation/link_tree.hpp"
#include "tfc/formation/network.hpp"
#include "tfc/formation/virtual_vehicle.hpp"
#include "tfc/sim/affine_map.hpp"
#include "tfc/sim/diagram.hpp"
#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/signal_source.hpp"

namespace tfc {

class Formation final : public sim::HybridSystem {
 public:
  static constexpr int leader_states = VirtualVehicle::states;  ///< UV1's, first

  explicit Formation(FormationConfig config)
      : c_((check_formation(config), std::move(config))),
        design_(design_law(c_.link_law, c_.link_dynamics.A(), c_.link_dynamics.B(), Eigen::RowVector2d(1, 0), 0.0,
                           "formation link")),
        link_size_(3 + design_.law.states()),
        parts_(build_parts()),
        geometry_(c_) {
    if (c_.safe_area) area_.emplace(*c_.safe_area);
  }

  int links() const { return c_.vehicles - 1; }
  const FormationConfig& config() const { return c_; }
  /// Every link's law as designed (before any state of a run).
  const Law& link_law() const { return design_.law; }
  /// A link's states: d, d', the filtered setpoint, then its law's (any number).
  int link_size() const { return link_size_; }
  /// Every link's A, l' = A l + b between events, where the law is affine (Law::affine;
  /// read off the link once, in initial_state): the Jacobian's blocks and the exact flow.
  const Eigen::MatrixXd& link_matrix() const { return link_jacobian_; }
  /// The links' LQR servo design (an LQR law only).
  const std::optional<DynamicServoDesign>& link_design() const { return design_.lqr; }
  const std::vector<double>& waypoint_times() const { return leader().waypoint_times(); }
  /// UV1 (its states are the first VirtualVehicle::states).
  const VirtualVehicle& leader() const { return leader_->vehicle(); }
  VirtualVehicle& leader() { return leader_->vehicle(); }
  /// The formation's blocks (tfc/formation/formation_blocks.hpp): UV1, the setpoint, the
  /// link forces, and a link per follower, "UV2" ... "UVm"; the states are laid out by it.
  const sim::Diagram& parts() const { return parts_; }
  /// In space: an aircraft leads, or a link has an elevation (the outputs gain uv<i>_z_m).
  bool spatial() const { return geometry_.spatial(); }
  /// Bandwidth of the block-diagonal Jacobian for a banded linear solver: the virtual
  /// vehicle's block; the solver widens it to a larger link's (sim::Simulation).
  static constexpr long bandwidth() { return leader_states - 1; }

  std::size_t state_size() const override { return std::size_t(parts_.state_size()); }

  void initial_state(double* x) override {
    std::fill(x, x + state_size(), 0.0);
    leader().initial_state(x + parts_.state_offset(0));
    geometry_.start(c_.vehicles);
    for (int i = 2; i <= c_.vehicles; ++i) links_[std::size_t(i)]->link() = FormationLink(c_, design_.law);
    network_.reset();
    std::vector<int> visitors;
    for (const auto& v : c_.visitors) {  // out of the chain, waiting where they are
      visitors.push_back(v.vehicle);
      geometry_.freeze(v.vehicle, v.position);
    }
    if (area_) area_->start(c_.vehicles, c_.visitors);
    tree_.emplace(c_.vehicles, visitors);  // the chain skips the visitors
    sync_links();
    for (int i = 2; i <= c_.vehicles; ++i) {
      double* l = link(i, x);
      l[0] = c_.initial_distance;
      l[2] = c_.initial_distance;  // the setpoint filter starts where the link is
    }
    if (c_.network) {  // every follower starts holding its link's true state
      network_ = std::make_unique<FormationNetwork>(*c_.network, c_.vehicles);
      network_->start([&](int i) { return std::pair{link(i, x)[0], link(i, x)[1]}; });
      sync_links();  // the measurements exist from the start on
      for (int i = 2; i <= c_.vehicles; ++i) {
        if (parent(i) != i - 1) network_->rehang(i, parent(i), 0.0, link(i, x)[0], 0.0);
        network_->set_active(i, active(i));
      }
    }
    if (area_) {
      const auto q = positions(0.0, x);
      for (int i = 2; i <= c_.vehicles; ++i) area_->check_start(i, q[std::size_t(i)], active(i));
    }
    const double setpoint = this->setpoint(0.0);
    for (int i = 2; i <= c_.vehicles; ++i) links_[std::size_t(i)]->link().rebase(0.0, setpoint, link(i, x), seen(i));
    if (design_.law.affine())  // every link's law is a copy of one design: one A for all
      link_jacobian_ = sim::linear_part<Eigen::Dynamic, Eigen::Dynamic>(
          [&](const double* l, double* dl) { link_derivatives(2, 0.0, 0.0, l, dl); }, link_size_, link_size_);
    // Events at the start act before the first step (the engine schedules only t > t0).
    for (const auto& e : c_.events)
      if (sim::same_instant(e.t, 0.0)) e.rejoin ? rejoin(e.vehicle, 0.0, x, setpoint) : fail(e.vehicle, 0.0, x, setpoint);
  }

  void derivatives(double t, const double* x, double* dx) const override { parts_.derivatives({t, x}, dx); }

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
      sim::difference_jacobian([&](const double* l, double* dl) { leader().derivatives(l, dl); }, x, leader_states, J);
      return;
    }
    const int i = int(block) + 1;
    Eigen::Map<Eigen::MatrixXd> out(J, link_size_, link_size_);
    if (!active(i)) {
      out.setZero();
    } else if (design_.law.affine()) {
      out = link_jacobian_;
    } else {
      const double setpoint = this->setpoint(t), w = disturbance(t) + gust(i, t);
      sim::difference_jacobian([&](const double* l, double* dl) { link_derivatives(i, setpoint, w, l, dl); },
                               link(i, x), link_size_, J);
    }
  }

  /// The waypoint's, every relay's (a switching law), every follower's of the safe area
  /// (with one, tfc/formation/area_watch.hpp).
  int root_count() const override { return area_root() + (area_ ? links() : 0); }
  void roots(double t, const double* x, double* g) const override {
    parts_.roots({t, x}, g);
    if (!area_) return;
    const auto q = event_positions(t, x);
    for (int i = 2; i <= c_.vehicles; ++i) g[area_root() + i - 2] = area_->root(i, q[std::size_t(i)], active(i));
  }
  std::vector<int> root_directions() const override {
    auto directions = parts_.root_directions();  // the area's: both ways
    directions.resize(std::size_t(root_count()), 0);
    return directions;
  }
  int on_roots(double t, double* x, const int* crossed) override {
    const int switches = parts_.on_roots({t, x}, x, nullptr, crossed);
    if (area_)
      for (int i = 2; i <= c_.vehicles; ++i)
        if (const int c = crossed[area_root() + i - 2]) on_area_crossing(i, t, x, c > 0);
    return switches;
  }

  // The parts, for an engine that runs the virtual vehicle and the links apart
  // (tfc/formation/run_by_parts.hpp): the links depend on t and their own states only.

  /// The setpoint and the disturbance every link sees at t.
  double setpoint(double t) const { return c_.setpoints->value(t); }
  double disturbance(double t) const { return forces_->disturbance(t); }
  /// The gusts' force on vehicle i's link at t, beside the disturbance.
  double gust(int vehicle, double t) const { return forces_->gust(vehicle, t); }
  /// Vehicle i's link (2..m): the derivatives of its link_size() states l, active or not.
  void link_derivatives(int vehicle, double setpoint, double w, const double* l, double* dl) const {
    links_[std::size_t(vehicle)]->link().derivatives(setpoint, w, l, seen(vehicle), dl);
  }
  /// Zero where the relay of vehicle i's link switches next (a switching law only).
  double link_switching_function(int vehicle, double setpoint, const double* l) const {
    return links_[std::size_t(vehicle)]->link().switching_function(setpoint, l, seen(vehicle));
  }
  /// The located switch of vehicle i's relay; returns the switches.
  int switch_link(int vehicle) { return links_[std::size_t(vehicle)]->link().on_switch(); }
  /// Where vehicle i's link states start in the state vector (the diagram's layout; m + 1:
  /// where the links end).
  std::size_t link_offset(int vehicle) const { return offsets_[std::size_t(vehicle)]; }

  /// The source blocks' changes, the failures and re-joins, the network's ticks.
  double next_scheduled(double t) const override {
    const double next = std::min(parts_.next_scheduled(t), next_vehicle_event(c_, t));
    return network_ ? std::min(next, network_->next_tick(t)) : next;
  }
  int on_scheduled(double t, double* x) override {
    parts_.on_event({t, x}, x, nullptr);
    const double setpoint = this->setpoint(t);
    for (const auto& e : c_.events)
      if (sim::same_instant(e.t, t)) e.rejoin ? rejoin(e.vehicle, t, x, setpoint) : fail(e.vehicle, t, x, setpoint);
    if (network_) on_network_tick(t, x);
    int switches = 0;
    for (int i = 2; i <= c_.vehicles; ++i)
      if (active(i)) switches += links_[std::size_t(i)]->link().settle(setpoint, link(i, x), seen(i));
    return switches;
  }

  /// The orientation of vehicle i's link at t [rad], relative to the virtual vehicle's heading.
  double theta(int vehicle, double t) const { return geometry_.theta(vehicle, t); }
  /// The elevation of vehicle i's link at t [rad].
  double phi(int vehicle, double t) const { return geometry_.phi(vehicle, t); }
  /// Vehicle i's link as geometry at t, from its states l.
  LinkShape link_shape(int vehicle, double t, const double* l) const { return geometry_.shape(vehicle, t, l); }
  /// Where fail and re-join read the vehicles' positions (index 1..m) at t from the
  /// states x: by default eq. 4.1's (positions); a host whose followers are vehicles gives
  /// their actual positions (tfc/formation/vehicle_formation.hpp).
  using PositionSource = std::function<std::vector<Point3>(double t, const double* x)>;
  void use_positions(PositionSource source) { positions_source_ = std::move(source); }

  /// Positions of every vehicle (index 1..m) at time t from eq. 4.1 (in space: in the
  /// virtual vehicle's heading and flight-path angle).
  std::vector<Point3> positions(double t, const double* x) const {
    std::vector<Point3> q(std::size_t(c_.vehicles) + 1);
    const double gamma = leader().flight_path(x);
    q[1] = leader().position(x);
    for (int i : tree_->order())
      q[std::size_t(i)] = active(i) ? geometry_.place(i, q[std::size_t(parent(i))], link(i, x)[0], t, x[0], gamma)
                                    : geometry_.frozen(i);
    return q;
  }
  /// Whether vehicle i's link runs (it is in the chain, and its link has not stopped).
  bool active(int vehicle) const { return tree_->linked(vehicle); }
  /// The safe area's crossings, as acted on.
  const std::vector<AreaEvent>& area_events() const { return area_ ? area_->events() : no_area_events_; }
  /// True while vehicle i is out of the chain for being outside the safe area.
  bool outside(int vehicle) const { return area_ && area_->outside(vehicle); }
  /// The followers, every parent before its followers (the order positions are placed in).
  const std::vector<int>& chain_order() const { return tree_->order(); }
  /// The network of the run (none without one).
  const FormationNetwork* network() const { return network_.get(); }

  int parent(int vehicle) const { return tree_->parent(vehicle); }
  /// Whether initial_state has laid out the chain (parent() is known).
  bool started() const { return tree_.has_value(); }

  /// uv<i>_x_m, uv<i>_y_m, psi_deg, wp_index, per link d, filtered setpoint, setpoint,
  /// d', force, disturbance and whether it runs; through a network what each law sees;
  /// in space the heights and the flight-path angle.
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
    if (spatial()) {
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
    *out++ = double(leader().active_waypoint());
    const double setpoint = this->setpoint(t), w = disturbance(t);
    for (int i = 2; i <= c_.vehicles; ++i) {
      const double* l = link(i, x);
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
        *out++ = network_->measurement(i).distance;
        *out++ = t - network_->measurement(i).taken;
      }
    if (spatial()) {
      for (int i = 1; i <= c_.vehicles; ++i) *out++ = q[std::size_t(i)].z;
      *out++ = rad2deg(leader().flight_path(x));
    }
  }

 private:
  /// Vehicle i's link states within the formation's x (or its derivatives).
  double* link(int vehicle, double* x) const { return x + link_offset(vehicle); }
  const double* link(int vehicle, const double* x) const { return x + link_offset(vehicle); }
  /// What vehicle i's law sees through the network (null without one: its link itself).
  const LinkMeasurement* seen(int vehicle) const { return network_ ? &network_->measurement(vehicle) : nullptr; }
  double link_force(int vehicle, const double* l, double setpoint) const {
    return links_[std::size_t(vehicle)]->link().force(setpoint, l, seen(vehicle));
  }
  /// Where the safe area's root functions start: after the blocks'.
  int area_root() const { return parts_.root_count(); }
  std::vector<Point3> event_positions(double t, const double* x) const {
    return positions_source_ ? positions_source_(t, x) : positions(t, x);
  }

  /// Vehicle i crossed the area's boundary at t: leaving, it is rejected (as on a
  /// failure); entering from outside the chain, it joins at the end or in its old slot.
  void on_area_crossing(int vehicle, double t, double* x, bool entered) {
    const double setpoint = this->setpoint(t);
    const auto crossing = area_->crossed(vehicle, entered, active(vehicle));
    if (crossing == AreaWatch::Crossing::rejected) {
      fail(vehicle, t, x, setpoint);
      area_->record({t, vehicle, false, 0});
    } else if (crossing == AreaWatch::Crossing::joins) {
      if (area_->area().join() == SafeArea::Join::slot) {
        rejoin(vehicle, t, x, setpoint);
      } else {  // hung on the chain's last vehicle, at rest, at the bearing it joined at: coming
                // from afar, a turn to its designed one would sweep its point through the outside
        const auto q = event_positions(t, x);
        const auto joined = tree_->join_at_tail(vehicle);
        if (network_) network_->set_active(vehicle, true);
        sync_links();
        attach(vehicle, joined.parent, t, x, q, setpoint, 0.0, false);
      }
      area_->record({t, vehicle, true, parent(vehicle)});
    }
  }
  /// The clocks that tick at t take, send and receive their samples; a link whose distance
  /// has left its filtered setpoint by the network's divergence bound is stopped there.
  void on_network_tick(double t, double* x) {
    const auto formation = [&] {
      std::vector<double> s(2 * std::size_t(links()));
      for (int i = 2; i <= c_.vehicles; ++i) std::copy_n(link(i, x), 2, s.data() + 2 * std::size_t(i - 2));
      return s;
    };
    network_->tick(t, formation, [&](int i) { return std::pair{link(i, x)[0], link(i, x)[1]}; });
    for (int i = 2; i <= c_.vehicles; ++i) {
      double* l = link(i, x);
      if (active(i) && network_->diverges(i, t, l[0] - l[2])) {
        geometry_.freeze(i, positions(t, x)[std::size_t(i)]);
        tree_->stop(i);  // the vehicle is still there: it goes on relaying
        links_[std::size_t(i)]->set_active(false);
        l[1] = 0;        // the link stopped where it crossed the bound
      }
    }
  }
  /// Gives `vehicle`, re-hung on `new_parent` at time t, keeping its position (d and theta
  /// from the geometry) and giving its link the force `force`; with `restore`, theta
  /// then returns to the designed one.
  void attach(int vehicle, int new_parent, double t, double* x, const std::vector<Point3>& q, double setpoint,
              double force, bool restore) {
    double* l = link(vehicle, x);
    l[0] = geometry_.rehang(vehicle, q[std::size_t(new_parent)], q[std::size_t(vehicle)], t, x[0],
                            leader().flight_path(x), restore);
    l[1] = 0;
    // The setpoint filter restarts from the new distance, so the link walks to its
    // setpoint with the filter's time constant instead of seeing a step; the law is
    // re-based so that the force stays continuous.
    l[2] = l[0];
    if (network_) network_->rehang(vehicle, new_parent, t, l[0], l[1]);
    links_[std::size_t(vehicle)]->link().rebase(force, setpoint, l, seen(vehicle));
  }
  /// Vehicle k leaves the chain: its followers hang on its parent, keeping their forces.
  void fail(int k, double t, double* x, double setpoint) {
    if (!tree_->in_chain(k)) return;
    const auto q = event_positions(t, x);
    geometry_.freeze(k, q[std::size_t(k)]);
    if (network_) network_->set_active(k, false);
    const auto moves = tree_->fail(k);
    sync_links();
    for (const auto& r : moves)
      attach(r.vehicle, r.parent, t, x, q, setpoint, link_force(r.vehicle, link(r.vehicle, x), setpoint), false);
  }
  /// Vehicle k re-joins in its slot at rest (not with the force it failed with); whoever
  /// hung there goes onto it, keeping its force.
  void rejoin(int k, double t, double* x, double setpoint) {
    if (active(k)) return;
    const auto q = event_positions(t, x);
    const auto moves = tree_->rejoin(k);
    sync_links();
    if (network_) network_->set_active(k, true);
    for (const auto& r : moves)
      attach(r.vehicle, r.parent, t, x, q, setpoint, r.vehicle == k ? 0.0 : link_force(r.vehicle, link(r.vehicle, x), setpoint),
             true);
  }

  /// The blocks: UV1, the setpoint, the link forces, then a link per follower, each fed
  /// the setpoint and its force.
  sim::Diagram build_parts() {
    sim::DiagramBuilder b;
    leader_ = &b.add("UV1", LeaderBlock(c_.leader));
    b.add("setpoint", sim::SignalSource(c_.setpoints));
    forces_ = &b.add("forces", LinkForces(c_));
    links_.assign(std::size_t(c_.vehicles) + 1, nullptr);
    for (int i = 2; i <= c_.vehicles; ++i) {
      const std::string name = "UV" + std::to_string(i);
      links_[std::size_t(i)] =
          &b.add(name, LinkBlock(FormationLink(c_, design_.law), link_size_, design_.law.switching()));
      b.connect("setpoint.y", name + ".setpoint");
      b.connect("forces.uv" + std::to_string(i), name + ".force");
    }
    auto parts = b.build();
    offsets_.assign(std::size_t(c_.vehicles) + 2, 0);  // [m + 1]: where the links end
    for (int i = 2; i <= c_.vehicles; ++i) offsets_[std::size_t(i)] = std::size_t(parts.state_offset(std::size_t(i + 1)));
    offsets_.back() = std::size_t(parts.state_size());
    return parts;
  }
  /// The links run as the chain says, and read through the network if there is one.
  void sync_links() {
    for (int i = 2; i <= c_.vehicles; ++i) {
      links_[std::size_t(i)]->set_active(active(i));
      links_[std::size_t(i)]->see(seen(i));
    }
  }

  FormationConfig c_;
  DesignedLaw design_;                ///< the links' law as designed
  int link_size_;
  LeaderBlock* leader_ = nullptr;     ///< the blocks, owned by parts_
  LinkForces* forces_ = nullptr;
  std::vector<LinkBlock*> links_;     ///< each with its own copy of the law, index 2..m
  std::vector<std::size_t> offsets_;  ///< where each link's states start, index 2..m + 1
  sim::Diagram parts_;
  Eigen::MatrixXd link_jacobian_;     ///< an affine law's A
  std::optional<LinkTree> tree_;
  ChainGeometry geometry_;
  std::optional<AreaWatch> area_;
  std::unique_ptr<FormationNetwork> network_;  ///< on the heap: the links hold its measurements
  PositionSource positions_source_;
  inline static const std::vector<AreaEvent> no_area_events_{};
};

}  // namespace tfc
