#pragma once
/// \file
/// Chapter 3 as one hybrid system: a Nomoto ship (first or second order) or the
/// nonlinear Mariner steered by a sliding-mode, PID or LQR servo autopilot, either to a
/// heading setpoint sequence (section 3.1) or along waypoints (section 3.2; planar
/// kinematics at constant speed for the Nomoto ships, the Mariner's own otherwise).
/// On the Mariner the LQR servo is designed on the first-order Nomoto model, as in
/// chapter 3: the nonlinear ship tests whether those designs transfer.
/// The relay's switching and waypoint acceptance are located as roots; setpoint
/// steps are scheduled events.
/// With `sensing` the law reads the heading and the yaw rate through a compass (and a gyro),
/// raw or through a Kalman filter on the first-order Nomoto model
/// (tfc/estimation/heading_estimator.hpp), whose ticks are scheduled events too.

#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "tfc/control/law_design.hpp"
#include "tfc/control/limits.hpp"
#include "tfc/estimation/heading_estimator.hpp"
#include "tfc/guidance/waypoints.hpp"
#include "tfc/models/kinematics.hpp"
#include "tfc/models/mariner.hpp"
#include "tfc/models/nomoto.hpp"
#include "tfc/sim/hybrid_system.hpp"

namespace tfc {

enum class ShipModel { nomoto_first_order, nomoto_second_order, mariner };

struct HeadingAutopilotConfig {
  ShipModel model = ShipModel::nomoto_first_order;
  NomotoFirstOrder first_order = NomotoFirstOrder::mariner();
  NomotoSecondOrder second_order = NomotoSecondOrder::mariner();
  MarinerNonlinear mariner;
  /// The autopilot's law; an LQR servo is designed on the Nomoto model (the first-order
  /// one for the Mariner). Its output is bounded by the rudder limit.
  LawSpec law = LqrServoWeights{Eigen::Vector3d(3, 1000, 0.1), 100};
  double rudder_limit = deg2rad(45);  ///< [rad]
  /// Heading setpoints [rad] (heading mode); ignored when `route` is set.
  std::shared_ptr<const sim::StepSequence> setpoints;
  std::optional<WaypointRoute> route;
  /// What the law reads (heading mode, a first-order Nomoto ship or the Mariner); none: the
  /// true states.
  std::optional<HeadingSensing> sensing;
};

class HeadingAutopilot final : public sim::HybridSystem {
 public:
  using Ship = std::variant<NomotoFirstOrder, NomotoSecondOrder, MarinerNonlinear>;

  explicit HeadingAutopilot(HeadingAutopilotConfig config)
      : c_(std::move(config)), ship_(ship_of(c_)), law_(design(c_)) {
    if (!c_.route && !c_.setpoints)
      throw InputError(ErrorCode::invalid_argument, "heading autopilot: give setpoints or a route");
    if (c_.route && c_.route->waypoints.empty())
      throw InputError(ErrorCode::invalid_argument, "heading autopilot: the route has no waypoints");
    plant_states_ = std::visit([](const auto& ship) { return ship.states(); }, ship_);
    const bool own_kinematics = c_.model == ShipModel::mariner;
    position_ = own_kinematics ? MarinerNonlinear::x : plant_states_;
    controller_ = plant_states_ + (c_.route && !own_kinematics ? 2 : 0);
    if (c_.route) guidance_ = WaypointGuidance(*c_.route);
    if (c_.sensing) {
      if (c_.route) throw InputError(ErrorCode::invalid_argument, "heading autopilot: sensing is for heading setpoints, not a route");
      if (c_.model == ShipModel::nomoto_second_order)
        throw InputError(ErrorCode::invalid_argument,
                         "heading autopilot: sensing runs its filter on the first-order Nomoto model; the ship is second order");
      estimator_.emplace(heading_estimator(*c_.sensing, c_.first_order));
      estimator_xd_.assign(std::size_t(estimator_->discrete_size()), 0.0);
      estimator_out_.assign(std::size_t(total_size(estimator_->output_ports())), 0.0);
      for (const auto& port : estimator_->input_ports()) estimator_inputs_.push_back(port.name);
    }
  }

  const HeadingAutopilotConfig& config() const { return c_; }
  const Law& law() const { return law_.law; }
  /// The LQR servo design (an LQR law only).
  const std::optional<DynamicServoDesign>& design() const { return law_.lqr; }
  /// Times at which each waypoint was reached (route mode).
  const std::vector<double>& waypoint_times() const { return guidance_.reached_times(); }

  std::size_t state_size() const override { return static_cast<std::size_t>(controller_ + law_.law.states()); }

  void initial_state(double* x) override {
    std::fill(x, x + state_size(), 0.0);
    if (c_.route) {
      x[0] = c_.route->initial_heading;
      x[position_] = c_.route->start.x;
      x[position_ + 1] = c_.route->start.y;
    }
    guidance_.restart();
    if (estimator_) {
      estimator_->initial_state(nullptr, estimator_xd_.data());
      double rudder = 0;
      estimator_->sample(estimator_context(0.0, x, rudder), estimator_xd_.data());
    }
    // Bumpless start: the law begins at zero rudder, so a start away from psi = 0 does
    // not kick the rudder into saturation and the wrapped error alone decides the turn.
    const auto s = signals(0.0, x);
    law_.law.rebase(0.0, s, x + controller_);
    law_.law.settle(s);
  }

  void derivatives(double t, const double* x, double* dx) const override {
    const auto s = signals(t, x);
    const double delta = rudder(s, x);
    std::visit([&](const auto& ship) { ship.derivatives(x, delta, dx); }, ship_);
    if (c_.route && c_.model != ShipModel::mariner) PlanarKinematics{c_.route->speed}.derivatives(x[0], dx + position_);
    law_.law.derivatives(s, x + controller_, dx + controller_);
  }

  /// Linear between events on a Nomoto ship steered to setpoints by a law affine between
  /// its events whose output never passes the rudder limit (the bare relay SMC: its level
  /// is the rudder angle); the other laws meet the limit, the routes wrap the heading
  /// error and the Mariner is nonlinear.
  bool affine() const override {
    return !estimator_ && c_.model != ShipModel::mariner && !c_.route && law_.law.affine() && law_.law.output_bound() <= c_.rudder_limit;
  }

  int root_count() const override { return 2; }
  void roots(double t, const double* x, double* g) const override {
    g[0] = law_.law.switching() ? law_.law.switching_function(signals(t, x)) : 1.0;
    g[1] = c_.route ? guidance_.acceptance_function(x[position_], x[position_ + 1]) : 1.0;
  }
  std::vector<int> root_directions() const override { return {0, WaypointGuidance::acceptance_direction}; }
  int on_roots(double t, double* x, const int* crossed) override {
    if (crossed[1] && c_.route) guidance_.advance(t, x[position_], x[position_ + 1], x[0]);
    const int switches = crossed[0] ? law_.law.on_switch() : 0;
    return switches + law_.law.settle(signals(t, x));  // a new waypoint may put S past the band at once
  }

  double next_scheduled(double t) const override {
    const double next = c_.route ? sim::never : c_.setpoints->next_change(t);
    return estimator_ ? std::min(next, estimator_->next_scheduled(t)) : next;
  }
  int on_scheduled(double t, double* x) override {
    if (estimator_) {  // the sensors' and the filter's ticks, on the rudder held since the last
      const double rudder_held = rudder(signals(t, x), x);
      estimator_->sample(estimator_context(t, x, rudder_held), estimator_xd_.data());
    }
    return law_.law.settle(signals(t, x));
  }

  std::vector<std::string> output_names() const override {
    std::vector<std::string> names{"psi_deg", "psi_ref_deg", "error_deg", "delta_deg", "r_deg_s"};
    if (c_.model == ShipModel::mariner) names.insert(names.end(), {"rudder_deg", "speed_m_s"});
    if (c_.route) names.insert(names.end(), {"x_m", "y_m", "wp_index"});
    if (law_.law.sliding_surface()) names.push_back("s_surface");
    if (estimator_) {
      names.insert(names.end(), {"psi_seen_deg", "r_seen_deg_s", "compass_deg"});
      if (c_.sensing->gyro) names.push_back("gyro_deg_s");
      if (c_.sensing->filter) names.insert(names.end(), {"psi_sigma_deg", "nis", "nis_dof"});
    }
    return names;
  }
  void outputs(double t, const double* x, double* out) const override {
    const auto ref = reference(t, x);
    const auto s = signals(t, x);
    *out++ = rad2deg(x[0]);
    *out++ = rad2deg(ref.heading);
    *out++ = rad2deg(ref.error);
    *out++ = rad2deg(rudder(s, x));
    *out++ = rad2deg(x[1]);
    if (c_.model == ShipModel::mariner) {
      *out++ = rad2deg(x[MarinerNonlinear::delta]);
      *out++ = c_.mariner.speed(x);
    }
    if (c_.route) {
      *out++ = x[position_];
      *out++ = x[position_ + 1];
      *out++ = double(std::min(guidance_.active(), c_.route->waypoints.size() - 1));
    }
    if (const auto S = law_.law.sliding_surface()) *out++ = (*S)(s);
    if (estimator_) {
      const double* e = estimator_outputs(t, x);
      const bool gyro = c_.sensing->gyro.has_value();
      // The outputs in the diagram's order: compass[, gyro], seen (2)[, P (4), nis, nis_dof].
      const double* seen = e + (gyro ? 2 : 1);
      *out++ = rad2deg(seen[0]);
      *out++ = rad2deg(seen[1]);
      *out++ = rad2deg(e[0]);
      if (gyro) *out++ = rad2deg(e[1]);
      if (c_.sensing->filter) {
        *out++ = rad2deg(std::sqrt(seen[2]));
        *out++ = seen[6];
        *out++ = seen[7];
      }
    }
  }

  /// The rudder angle [rad] the autopilot commands at (t, x).
  double rudder(double t, const double* x) const { return rudder(signals(t, x), x); }

 private:
  using Reference = WaypointGuidance::Reference;
  static Ship ship_of(const HeadingAutopilotConfig& c) {
    switch (c.model) {
      case ShipModel::nomoto_first_order: return c.first_order;
      case ShipModel::nomoto_second_order: return c.second_order;
      case ShipModel::mariner: return c.mariner;
    }
    return c.first_order;
  }
  /// The law on its design model: the second-order Nomoto ship's own, else the first-order model.
  static DesignedLaw design(const HeadingAutopilotConfig& c) {
    const bool second = c.model == ShipModel::nomoto_second_order;
    const Eigen::MatrixXd A = second ? Eigen::MatrixXd(c.second_order.A()) : Eigen::MatrixXd(c.first_order.A());
    const Eigen::MatrixXd B = second ? Eigen::MatrixXd(c.second_order.B()) : Eigen::MatrixXd(c.first_order.B());
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, A.rows());
    C(0, 0) = 1;
    return design_law(c.law, A, B, C, c.rudder_limit, "heading autopilot");
  }
  Reference reference(double t, const double* x) const {
    if (c_.route) return guidance_.reference(x[position_], x[position_ + 1], x[0]);
    const double h = c_.setpoints->value(t);
    return {h, 0.0, h - x[0]};
  }
  /// e is the (wrapped) heading error, e' = psi_ref' - r; psi and r as the law sees them.
  LoopSignals signals(double t, const double* x) const {
    const double* seen = x;
    if (estimator_) {
      const double* e = estimator_outputs(t, x);
      seen_.assign(x, x + plant_states_);
      seen_[0] = e[c_.sensing->gyro ? 2 : 1];
      seen_[1] = e[c_.sensing->gyro ? 3 : 2];
      seen = seen_.data();
    }
    const auto ref = reference(t, seen);
    return {ref.error, ref.rate - seen[1], seen};
  }
  /// The estimator's context: its inputs psi, r (the truth) and the rudder, by name.
  sim::BlockContext estimator_context(double t, const double* x, const double& rudder) const {
    estimator_u_.clear();
    for (const auto& name : estimator_inputs_) estimator_u_.push_back(name == "psi" ? &x[0] : name == "r" ? &x[1] : &rudder);
    return {t, nullptr, estimator_xd_.data(), estimator_u_.data()};
  }
  /// Its outputs at (t, x), the rudder held at its last tick's (read by no output: the filter's
  /// input is its state's).
  const double* estimator_outputs(double t, const double* x) const {
    const double rudder = 0;
    estimator_->output(estimator_context(t, x, rudder), estimator_out_.data());
    return estimator_out_.data();
  }
  double rudder(const LoopSignals& s, const double* x) const {
    return saturate(law_.law.output(s, x + controller_), c_.rudder_limit);
  }

  HeadingAutopilotConfig c_;
  Ship ship_;
  DesignedLaw law_;
  int plant_states_ = 2, position_ = 2, controller_ = 2;
  WaypointGuidance guidance_;
  std::optional<sim::Diagram> estimator_;
  std::vector<double> estimator_xd_;
  std::vector<std::string> estimator_inputs_;
  mutable std::vector<double> estimator_out_, seen_;
  mutable std::vector<const double*> estimator_u_;
};

}  // namespace tfc
