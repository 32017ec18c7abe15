#pragma once
/// \file
/// The tensegrity formation's parts as blocks (tfc/sim/block.hpp), which the formation
/// composes into a sim::Diagram (tfc/formation/formation.hpp):
///  - UV1, the virtual vehicle: its six states, the waypoint acceptance root and its event;
///  - the setpoint and the disturbance, signal sources (tfc/sim/signal_source.hpp), and
///    per follower on which gusts act its force beside its law's, the disturbance plus
///    its gusts, whose edges are scheduled events;
///  - one link per follower: the spring-mass-damper, its setpoint filter and its own law
///    (tfc/formation/formation_link.hpp), with the setpoint and its force as inputs, and
///    a relay's switching function as its root.
/// The chain itself (who hangs on whom, failures, re-joins, the safe area's crossings and
/// the network's ticks) acts on several blocks' states at once: the formation's.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tfc/formation/formation_config.hpp"
#include "tfc/formation/formation_link.hpp"
#include "tfc/formation/virtual_vehicle.hpp"
#include "tfc/sim/affine_map.hpp"
#include "tfc/sim/block.hpp"
#include "tfc/sim/diagram.hpp"
#include "tfc/sim/signal_source.hpp"

namespace tfc {

/// UV1: its states, its waypoint root (rising) and the guidance's advance there; where
/// other blocks read it (followers that are vehicles), its pose as output "pose"
/// (tfc::write_pose).
class LeaderBlock final : public sim::Block {
 public:
  LeaderBlock(VirtualVehicleConfig config, bool exposed) : vehicle_(std::move(config)), exposed_(exposed) {}
  VirtualVehicle& vehicle() { return vehicle_; }
  const VirtualVehicle& vehicle() const { return vehicle_; }

  std::vector<sim::PortInfo> output_ports() const override {
    if (!exposed_) return {};
    return {{"pose", pose_signal_size}};
  }
  Eigen::Index state_size() const override { return VirtualVehicle::states; }
  void output(const sim::BlockContext& c, double* y) const override {
    if (!exposed_) return;
    double dx[VirtualVehicle::states];
    vehicle_.derivatives(c.x, dx);
    write_pose(vehicle_.pose(c.x, dx), y);
  }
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
  bool exposed_;
};

/// The force on one follower's link beside its law's where gusts act on it: the
/// disturbance (input "disturbance") plus the vehicle's gusts (output "f"); their edges are
/// its scheduled events. A link without gusts reads the disturbance itself.
class GustForce final : public sim::Block {
 public:
  GustForce(const std::vector<LinkGust>& gusts, int vehicle) : vehicle_(vehicle) {
    for (const auto& g : gusts)
      if (g.vehicle == vehicle) gusts_.push_back(g);
  }

  /// Whether any gust acts on the vehicle (none: its link reads the disturbance itself).
  bool acts() const { return !gusts_.empty(); }

  std::vector<sim::PortInfo> input_ports() const override { return {{"disturbance", 1}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"f", 1}}; }
  void output(const sim::BlockContext& c, double* y) const override { y[0] = c.u[0][0] + gust_force(gusts_, vehicle_, c.t); }
  double next_event(double t) const override { return next_gust_edge(gusts_, t); }
  /// f = disturbance + a constant between the edges.
  std::optional<sim::LinearModel> linear() const override {
    return sim::LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 1), Eigen::MatrixXd(1, 0), Eigen::MatrixXd::Ones(1, 1)};
  }

 private:
  std::vector<LinkGust> gusts_;
  int vehicle_;
};

/// One follower's link: inputs "setpoint" and "force" (beside its law's), its states
/// (d, d', the filtered setpoint, the law's), a relay's switching function as its root;
/// where other blocks read it (followers that are vehicles), its states as output "state".
/// A link out of the chain (failed, stopped, outside the safe area) holds still.
class LinkBlock final : public sim::Block {
 public:
  LinkBlock(FormationLink link, Eigen::Index size, bool switching, bool exposed)
      : link_(std::move(link)), size_(size), switching_(switching), exposed_(exposed) {}

  FormationLink& link() { return link_; }
  const FormationLink& link() const { return link_; }
  /// Whether the link runs (the formation's chain says).
  void set_active(bool active) {
    revision_ += active != active_;
    active_ = active;
  }
  bool active() const { return active_; }
  /// What its law reads through the network (null: the link itself).
  void see(const LinkMeasurement* seen) {
    revision_ += (seen == nullptr) != (seen_ == nullptr);
    seen_ = seen;
  }
  const LinkMeasurement* seen() const { return seen_; }

  std::vector<sim::PortInfo> input_ports() const override { return {{"setpoint", 1}, {"force", 1}}; }
  std::vector<sim::PortInfo> output_ports() const override {
    if (!exposed_) return {};
    return {{"state", size_}};
  }
  bool feeds_through() const override { return false; }
  Eigen::Index state_size() const override { return size_; }
  void output(const sim::BlockContext& c, double* y) const override {
    if (exposed_) std::copy(c.x, c.x + size_, y);
  }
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
  /// Where its law is affine (Law::affine): A and B over (setpoint, force), read off its own
  /// affine derivatives once per way of running (in the chain or held still; its own link
  /// or the network's sample read): zero while held still.
  std::optional<sim::LinearModel> linear() const override {
    if (!link_.law().affine()) return std::nullopt;
    const int mode = (active_ ? 1 : 0) + (seen_ ? 2 : 0);
    if (mode != linear_mode_) {
      const Eigen::Index n = size_;
      const auto f = [&](const double* v, double* dl) {  // v: the states, then the inputs
        const double setpoint = v[n], force = v[n + 1];
        const double* u[] = {&setpoint, &force};
        derivatives({0.0, v, nullptr, u}, dl);
      };
      const Eigen::MatrixXd AB = sim::linear_part<Eigen::Dynamic, Eigen::Dynamic>(f, n, n + 2);
      const Eigen::Index ny = exposed_ ? n : 0;
      linear_ = sim::LinearModel{AB.leftCols(n), AB.rightCols(2), Eigen::MatrixXd::Identity(ny, n), Eigen::MatrixXd::Zero(ny, 2)};
      linear_mode_ = mode;
    }
    return linear_;
  }
  unsigned long linear_revision() const override { return revision_; }

 private:
  FormationLink link_;
  Eigen::Index size_;
  bool switching_;
  bool exposed_;
  bool active_ = true;
  const LinkMeasurement* seen_ = nullptr;
  mutable sim::LinearModel linear_;  ///< linear()'s, in the mode it was read for
  mutable int linear_mode_ = -1;
  unsigned long revision_ = 0;  ///< moves with the mode
};

/// More blocks wired to the formation's before the diagram is built (the followers that are
/// vehicles, tfc/formation/vehicle_formation.hpp); UV1 then gives its "pose" and each link
/// its "state".
using FormationExtension = std::function<void(sim::DiagramBuilder&)>;

/// The formation's blocks wired into a diagram: UV1, the setpoint, the disturbance, then
/// per follower its gust force (where gusts act on it, "gust<i>") and its link ("UV<i>"),
/// fed the setpoint and its force, then the extension's; the diagram lays out the states.
struct FormationBlocks {
  FormationBlocks(const FormationConfig& c, const Law& law, Eigen::Index link_size, const FormationExtension& extend) {
    sim::DiagramBuilder b;
    const bool exposed = bool(extend);
    leader = &b.add("UV1", LeaderBlock(c.leader, exposed));
    setpoint = &b.add("setpoint", sim::SignalSource(c.setpoints));
    disturbance = &b.add("disturbance", sim::SignalSource(c.disturbance ? c.disturbance : std::make_shared<sim::Constant>(0.0)));
    links.assign(std::size_t(c.vehicles) + 1, nullptr);
    std::vector<std::size_t> index(links.size());
    for (int i = 2; i <= c.vehicles; ++i) {
      const std::string name = "UV" + std::to_string(i), gust = "gust" + std::to_string(i);
      std::string force = "disturbance.y";
      if (GustForce gusts(c.gusts, i); gusts.acts()) {
        b.add(gust, std::move(gusts));
        b.connect("disturbance.y", gust + ".disturbance");
        force = gust + ".f";
      }
      index[std::size_t(i)] = b.size();
      links[std::size_t(i)] = &b.add(name, LinkBlock(FormationLink(c, law), link_size, law.switching(), exposed));
      b.connect("setpoint.y", name + ".setpoint");
      b.connect(force, name + ".force");
    }
    if (extend) extend(b);
    diagram.emplace(b.build());
    offsets.assign(std::size_t(c.vehicles) + 2, 0);  // [m + 1]: where the links end
    for (int i = 2; i <= c.vehicles; ++i) offsets[std::size_t(i)] = std::size_t(diagram->state_offset(index[std::size_t(i)]));
    offsets.back() = std::size_t(diagram->state_size());
  }

  std::optional<sim::Diagram> diagram;
  LeaderBlock* leader = nullptr;  ///< the blocks, owned by the diagram
  sim::SignalSource* setpoint = nullptr;
  sim::SignalSource* disturbance = nullptr;
  std::vector<LinkBlock*> links;      ///< each with its own copy of the law, index 2..m
  std::vector<std::size_t> offsets;   ///< where each link's states start, index 2..m + 1
};

}  // namespace tfc
