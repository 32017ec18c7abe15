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
/// It is a sim::Diagram of blocks (tfc/formation/formation_blocks.hpp: UV1, the setpoint,
/// the disturbance, the gusts' forces, a link per follower, each its own copy of the law),
/// which lays out the states and composes the derivatives, roots and scheduled events,
/// and the chain (tfc/formation/formation_chain.hpp), whose events act on several
/// blocks at once: a vehicle lost (its follower takes its reference; the chain re-forms
/// with positions and forces kept continuous) or re-joining, the safe area's crossings,
/// the network's ticks (each law sees its link as last received; a link that diverges
/// under the delay is stopped, and the run goes on).
/// Links do not couple to each other, so the Jacobian is block diagonal (the diagram's
/// independent parts) and a banded solver keeps the cost linear in m.

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tfc/control/law_design.hpp"
#include "tfc/formation/formation_blocks.hpp"
#include "tfc/formation/formation_chain.hpp"
#include "tfc/formation/formation_config.hpp"
#include "tfc/sim/affine_map.hpp"
#include "tfc/sim/diagram.hpp"
#include "tfc/sim/diagram_part.hpp"
#include "tfc/sim/hybrid_system.hpp"

namespace tfc {

class Formation final : public sim::HybridSystem {
 public:
  static constexpr int leader_states = VirtualVehicle::states;  ///< UV1's, first

  /// `extend` adds blocks to the formation's diagram before it is built (FormationExtension).
  explicit Formation(FormationConfig config, const FormationExtension& extend = {})
      : c_((check_formation(config), std::move(config))),
        design_(design_law(c_.link_law, c_.link_dynamics.A(), c_.link_dynamics.B(), Eigen::RowVector2d(1, 0), 0.0,
                           "formation link")),
        link_size_(3 + design_.law.states()),
        blocks_(c_, design_.law, link_size_, extend),
        parts_(*blocks_.diagram),
        chain_(c_, blocks_.links, blocks_.offsets, leader()) {}
  Formation(const Formation&) = delete;  // the chain and the part views point into the blocks
  Formation& operator=(const Formation&) = delete;

  int links() const { return c_.vehicles - 1; }
  const FormationConfig& config() const { return c_; }
  /// Every link's law as designed (before any state of a run).
  const Law& link_law() const { return design_.law; }
  /// A link's states: d, d', the filtered setpoint, then its law's (any number).
  int link_size() const { return link_size_; }
  /// The links' LQR servo design (an LQR law only).
  const std::optional<DynamicServoDesign>& link_design() const { return design_.lqr; }
  const std::vector<double>& waypoint_times() const { return leader().waypoint_times(); }
  /// UV1 (its states are the first VirtualVehicle::states).
  const VirtualVehicle& leader() const { return blocks_.leader->vehicle(); }
  VirtualVehicle& leader() { return blocks_.leader->vehicle(); }
  /// The formation's blocks (tfc/formation/formation_blocks.hpp): UV1, the setpoint, the
  /// disturbance, a gust force per follower with gusts ("gust<i>"), and a link per
  /// follower, "UV2" ... "UVm"; the states are laid out by it. The engines by parts run
  /// its independent parts (tfc/formation/run_by_parts.hpp).
  const sim::Diagram& parts() const { return parts_; }
  sim::Diagram& parts() { return parts_; }
  /// In space: an aircraft leads, or a link has an elevation (the outputs gain uv<i>_z_m).
  bool spatial() const { return chain_.geometry().spatial(); }
  /// Bandwidth of the block-diagonal Jacobian for a banded linear solver: the virtual
  /// vehicle's block; the solver widens it to a larger link's (sim::Simulation).
  static constexpr long bandwidth() { return leader_states - 1; }

  std::size_t state_size() const override { return std::size_t(parts_.state_size()); }

  void initial_state(double* x) override {
    std::fill(x, x + state_size(), 0.0);
    leader().initial_state(x + parts_.state_offset(0));
    for (int i = 2; i <= c_.vehicles; ++i) {
      blocks_.links[std::size_t(i)]->link() = FormationLink(c_, design_.law);
      double* l = x + link_offset(i);
      l[0] = c_.initial_distance;
      l[2] = c_.initial_distance;  // the setpoint filter starts where the link is
    }
    const double setpoint = this->setpoint(0.0);
    chain_.start(x, setpoint);
    // Events at the start act before the first step (the engine schedules only t > t0).
    for (const auto& e : c_.events)
      if (sim::same_instant(e.t, 0.0))
        e.rejoin ? chain_.rejoin(e.vehicle, 0.0, x, setpoint) : chain_.fail(e.vehicle, 0.0, x, setpoint);
  }

  void derivatives(double t, const double* x, double* dx) const override { parts_.derivatives({t, x}, dx); }

  /// The virtual vehicle, then every link: none depends on another's states.
  std::vector<int> jacobian_blocks() const override { return parts_.independent_parts(); }

  /// Each part's own: a link's A where its law is affine (declared by its block, exact),
  /// else by differences of the part alone; never the whole right-hand side per column.
  bool knows_jacobian_blocks() const override { return true; }
  void jacobian_block(double t, const double* x, std::size_t block, double* J) const override {
    if (views_.empty())  // on the first Jacobian (the engines by parts take parts of their own); the views only evaluate
      views_ = sim::DiagramPart::split(const_cast<sim::Diagram&>(parts_));
    const auto& part = *views_[block];
    if (!part.state_matrix(J))
      sim::difference_jacobian([&](const double* l, double* dl) { part.derivatives(t, l, dl); }, x + part.offset(),
                               int(part.state_size()), J);
  }

  /// The waypoint's, every relay's (a switching law), every follower's of the safe area
  /// (with one, tfc/formation/area_watch.hpp).
  int root_count() const override { return parts_.root_count() + chain_.area_roots(); }
  void roots(double t, const double* x, double* g) const override {
    parts_.roots({t, x}, g);
    chain_.area_functions(t, x, g + parts_.root_count());
  }
  std::vector<int> root_directions() const override {
    auto directions = parts_.root_directions();  // the area's: both ways
    directions.resize(std::size_t(root_count()), 0);
    return directions;
  }
  int on_roots(double t, double* x, const int* crossed) override {
    const int switches = parts_.on_roots({t, x}, x, nullptr, crossed);
    if (chain_.area_roots() > 0) chain_.on_area_crossings(t, x, setpoint(t), crossed + parts_.root_count());
    return switches;
  }

  /// The setpoint every link sees at t.
  double setpoint(double t) const { return c_.setpoints->value(t); }
  /// Where vehicle i's link states start in the state vector (the diagram's layout; m + 1:
  /// where the links end).
  std::size_t link_offset(int vehicle) const { return blocks_.offsets[std::size_t(vehicle)]; }

  /// The source blocks' changes, the failures and re-joins, the network's ticks (asked of
  /// the sources alone: UV1 and the links schedule nothing, and a link integrated on its
  /// own asks at every step).
  double next_scheduled(double t) const override {
    const double next = std::min({blocks_.setpoint->next_event(t), blocks_.disturbance->next_event(t), next_gust_edge(c_.gusts, t),
                                  next_vehicle_event(c_, t)});
    return chain_.network() ? std::min(next, chain_.network()->next_tick(t)) : next;
  }
  int on_scheduled(double t, double* x) override {
    const double setpoint = this->setpoint(t);
    for (const auto& e : c_.events)
      if (sim::same_instant(e.t, t)) e.rejoin ? chain_.rejoin(e.vehicle, t, x, setpoint) : chain_.fail(e.vehicle, t, x, setpoint);
    chain_.on_network_tick(t, x);
    return chain_.settle(x, setpoint);
  }

  /// The chain: who hangs on whom (parent, order, active), the links' geometry, the safe
  /// area's and the network's state (tfc/formation/formation_chain.hpp).
  const FormationChain& chain() const { return chain_; }
  /// Where fail and re-join read the vehicles' positions (FormationChain::use_positions; a
  /// host whose followers are vehicles gives theirs, tfc/formation/vehicle_formation.hpp).
  void use_positions(FormationChain::PositionSource source) { chain_.use_positions(std::move(source)); }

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
    const auto q = chain_.positions(t, x);
    for (int i = 1; i <= c_.vehicles; ++i) {
      *out++ = q[std::size_t(i)].x;
      *out++ = q[std::size_t(i)].y;
    }
    *out++ = rad2deg(x[0]);
    *out++ = double(leader().active_waypoint());
    const double setpoint = this->setpoint(t), w = c_.disturbance ? c_.disturbance->value(t) : 0.0;
    for (int i = 2; i <= c_.vehicles; ++i) {
      const double* l = x + link_offset(i);
      *out++ = l[0];
      *out++ = l[2];
      *out++ = setpoint;
      *out++ = l[1];
      *out++ = chain_.active(i) ? chain_.force(i, x, setpoint) : 0.0;
      *out++ = chain_.active(i) ? w + gust_force(c_.gusts, i, t) : 0.0;
      *out++ = chain_.active(i) ? 1.0 : 0.0;
    }
    if (const auto* network = chain_.network())
      for (int i = 2; i <= c_.vehicles; ++i) {
        *out++ = network->measurement(i).distance;
        *out++ = t - network->measurement(i).taken;
      }
    if (spatial()) {
      for (int i = 1; i <= c_.vehicles; ++i) *out++ = q[std::size_t(i)].z;
      *out++ = rad2deg(leader().flight_path(x));
    }
  }

 private:
  FormationConfig c_;
  DesignedLaw design_;                ///< the links' law as designed
  int link_size_;
  FormationBlocks blocks_;
  sim::Diagram& parts_;  ///< blocks_'s diagram
  mutable std::vector<std::unique_ptr<sim::DiagramPart>> views_;  ///< its independent parts, for their Jacobians
  FormationChain chain_;
};

}  // namespace tfc
