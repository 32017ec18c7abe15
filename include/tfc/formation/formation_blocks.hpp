#pragma once
/// \file
/// The tensegrity formation's parts as blocks (tfc/sim/block.hpp), which the formation
/// composes into a sim::Diagram (tfc/formation/formation.hpp):
///  - UV1, the virtual vehicle: its six states, the waypoint acceptance root and its event;
///  - the link forces beside the laws': the disturbance and the gusts on each follower's
///    link, an event source whose changes are scheduled events;
///  - one link per follower: the spring-mass-damper, its setpoint filter and its own law
///    (tfc/formation/formation_link.hpp), with the setpoint and its force as inputs, and
///    a relay's switching function as its root.
/// The chain itself (who hangs on whom, failures, re-joins, the safe area's crossings and
/// the network's ticks) acts on several blocks' states at once: the formation's.

#include <string>
#include <utility>
#include <vector>

#include "tfc/formation/formation_config.hpp"
#include "tfc/formation/formation_link.hpp"
#include "tfc/formation/virtual_vehicle.hpp"
#include "tfc/sim/block.hpp"

namespace tfc {

/// UV1: no ports; its states, its waypoint root (rising) and the guidance's advance there.
class LeaderBlock final : public sim::Block {
 public:
  explicit LeaderBlock(VirtualVehicleConfig config) : vehicle_(std::move(config)) {}
  VirtualVehicle& vehicle() { return vehicle_; }
  const VirtualVehicle& vehicle() const { return vehicle_; }

  std::vector<sim::PortInfo> output_ports() const override { return {}; }
  Eigen::Index state_size() const override { return VirtualVehicle::states; }
  void output(const sim::BlockContext& /*c*/, double* /*y*/) const override {}
  void derivatives(const sim::BlockContext& c, double* dx) const override { vehicle_.derivatives(c.x, dx); }
  int root_count() const override { return 1; }
  void roots(const sim::BlockContext& c, double* g) const override { g[0] = vehicle_.waypoint_function(c.x); }
  std::vector<int> root_directions() const override { return {WaypointGuidance::acceptance_direction}; }
  int on_roots(const sim::BlockContext& c, double* x, double* /*xd*/, const int* /*crossed*/) override {
    vehicle_.on_waypoint(c.t, x);
    return 0;
  }

 private:
  VirtualVehicle vehicle_;
};

/// The force on each follower's link beside its law's: the disturbance plus the gusts on
/// that vehicle. One output port per follower ("uv2" ... "uvm"); the disturbance's changes
/// and the gusts' edges are its scheduled events.
class LinkForces final : public sim::Block {
 public:
  explicit LinkForces(const FormationConfig& c) : disturbance_(c.disturbance), gusts_(c.gusts), vehicles_(c.vehicles) {}

  std::vector<sim::PortInfo> output_ports() const override {
    std::vector<sim::PortInfo> ports;
    for (int i = 2; i <= vehicles_; ++i) ports.push_back({"uv" + std::to_string(i), 1});
    return ports;
  }
  bool feeds_through() const override { return false; }
  void output(const sim::BlockContext& c, double* y) const override {
    const double w = disturbance(c.t);  // once: a sum of signals
    for (int i = 2; i <= vehicles_; ++i) y[i - 2] = w + gust_force(gusts_, i, c.t);
  }
  double next_event(double t) const override {
    double next = disturbance_ ? disturbance_->next_change(t) : sim::never;
    const auto after = [&](double s) {
      if (s > t && !sim::same_instant(s, t)) next = std::min(next, s);
    };
    for (const auto& g : gusts_) after(g.t), after(g.t + g.duration);
    return next;
  }
  double disturbance(double t) const { return disturbance_ ? disturbance_->value(t) : 0.0; }
  double gust(int vehicle, double t) const { return gust_force(gusts_, vehicle, t); }

 private:
  sim::SignalPtr disturbance_;
  std::vector<LinkGust> gusts_;
  int vehicles_;
};

/// One follower's link: inputs "setpoint" and "force" (beside its law's), its states
/// (d, d', the filtered setpoint, the law's), a relay's switching function as its root.
/// A link out of the chain (failed, stopped, outside the safe area) holds still.
class LinkBlock final : public sim::Block {
 public:
  LinkBlock(FormationLink link, Eigen::Index size, bool switching)
      : link_(std::move(link)), size_(size), switching_(switching) {}

  FormationLink& link() { return link_; }
  const FormationLink& link() const { return link_; }
  /// Whether the link runs (the formation's chain says).
  void set_active(bool active) { active_ = active; }
  bool active() const { return active_; }
  /// What its law reads through the network (null: the link itself).
  void see(const LinkMeasurement* seen) { seen_ = seen; }
  const LinkMeasurement* seen() const { return seen_; }

  std::vector<sim::PortInfo> input_ports() const override { return {{"setpoint", 1}, {"force", 1}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {}; }
  bool feeds_through() const override { return false; }
  Eigen::Index state_size() const override { return size_; }
  void output(const sim::BlockContext& /*c*/, double* /*y*/) const override {}
  void derivatives(const sim::BlockContext& c, double* dl) const override {
    if (active_) link_.derivatives(c.u[0][0], c.u[1][0], c.x, seen_, dl);
    else std::fill(dl, dl + size_, 0.0);
  }
  int root_count() const override { return switching_ ? 1 : 0; }
  void roots(const sim::BlockContext& c, double* g) const override {
    g[0] = active_ ? link_.switching_function(c.u[0][0], c.x, seen_) : 1.0;
  }
  int on_roots(const sim::BlockContext& /*c*/, double* /*x*/, double* /*xd*/, const int* /*crossed*/) override {
    return link_.on_switch();
  }

 private:
  FormationLink link_;
  Eigen::Index size_;
  bool switching_;
  bool active_ = true;
  const LinkMeasurement* seen_ = nullptr;
};

}  // namespace tfc
