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

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tfc/control/limits.hpp"
#include "tfc/control/lqr.hpp"
#include "tfc/control/lqr_servo_law.hpp"
#include "tfc/control/pid.hpp"
#include "tfc/control/sliding_mode.hpp"
#include "tfc/guidance/waypoints.hpp"
#include "tfc/models/kinematics.hpp"
#include "tfc/models/mariner.hpp"
#include "tfc/models/nomoto.hpp"
#include "tfc/sim/hybrid_system.hpp"

namespace tfc {

enum class ShipModel { nomoto_first_order, nomoto_second_order, mariner };
enum class HeadingController { smc, pid, lqr };

struct HeadingAutopilotConfig {
  ShipModel model = ShipModel::nomoto_first_order;
  NomotoFirstOrder first_order = NomotoFirstOrder::mariner();
  NomotoSecondOrder second_order = NomotoSecondOrder::mariner();
  MarinerNonlinear mariner;
  HeadingController controller = HeadingController::lqr;
  double rudder_limit = deg2rad(45);  ///< [rad]
  SlidingSurface surface{7, 100};
  double hysteresis = deg2rad(0.1);   ///< on S, in rad units (0.1 in degree units)
  SmcVariant smc_variant = SmcVariant::relay;
  double boundary_layer = deg2rad(1);  ///< phi on S, rad units
  double twisting_k1 = 1, twisting_k2 = 0.01;  ///< super-twisting gains (rudder rad per sqrt(S), per s)
  Pid pid{1.1, 0, 35, 6.9};
  Eigen::VectorXd lqr_q = Eigen::Vector3d(3, 1000, 0.1);  ///< diag over [xi; plant states]
  double lqr_r = 100;
  /// Heading setpoints [rad] (heading mode); ignored when `route` is set.
  std::shared_ptr<const sim::StepSequence> setpoints;
  std::optional<WaypointRoute> route;
};

class HeadingAutopilot final : public sim::HybridSystem {
 public:
  explicit HeadingAutopilot(HeadingAutopilotConfig config) : c_(std::move(config)) {
    plant_states_ = c_.model == ShipModel::nomoto_first_order    ? NomotoFirstOrder::states
                    : c_.model == ShipModel::nomoto_second_order ? NomotoSecondOrder::states
                                                                 : MarinerNonlinear::states;
    if (!c_.route && !c_.setpoints)
      throw InputError(ErrorCode::invalid_argument, "heading autopilot: give setpoints or a route");
    if (c_.route && c_.route->waypoints.empty())
      throw InputError(ErrorCode::invalid_argument, "heading autopilot: the route has no waypoints");
    const bool own_kinematics = c_.model == ShipModel::mariner;
    position_ = own_kinematics ? MarinerNonlinear::x : plant_states_;
    controller_ = plant_states_ + (c_.route && !own_kinematics ? 2 : 0);
    if (c_.controller == HeadingController::lqr) {
      const bool second = c_.model == ShipModel::nomoto_second_order;  // else designed on the first-order model
      const Eigen::MatrixXd A = second ? Eigen::MatrixXd(c_.second_order.A()) : Eigen::MatrixXd(c_.first_order.A());
      const Eigen::MatrixXd B = second ? Eigen::MatrixXd(c_.second_order.B()) : Eigen::MatrixXd(c_.first_order.B());
      const auto design_states = A.rows();
      Eigen::MatrixXd C = Eigen::MatrixXd::Zero(1, design_states);
      C(0, 0) = 1;
      if (c_.lqr_q.size() != design_states + 1)
        throw InputError(ErrorCode::dimension_mismatch,
                         detail::concat("heading autopilot: lqr Q needs ", design_states + 1,
                                        " diagonal entries ([xi; design model states]), got ", c_.lqr_q.size()));
      design_ = lqr_servo(A, B, C, Eigen::MatrixXd(c_.lqr_q.asDiagonal()),
                          Eigen::MatrixXd::Constant(1, 1, c_.lqr_r));
      law_ = LqrServoLaw::from(*design_);
    }
    relay_ = {c_.rudder_limit, c_.hysteresis, 1};
    if (c_.route) guidance_ = WaypointGuidance(*c_.route);
  }

  const HeadingAutopilotConfig& config() const { return c_; }
  /// The LQR servo design (controller lqr only).
  const std::optional<LqrServoResult<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>>& design() const {
    return design_;
  }
  /// Times at which each waypoint was reached (route mode).
  const std::vector<double>& waypoint_times() const { return guidance_.reached_times(); }

  std::size_t state_size() const override {
    const int ctrl = c_.controller == HeadingController::pid   ? 2
                     : c_.controller == HeadingController::lqr ? 1
                                                               : (twisting() ? 1 : 0);
    return static_cast<std::size_t>(controller_ + ctrl);
  }

  void initial_state(double* x) override {
    std::fill(x, x + state_size(), 0.0);
    if (c_.route) {
      x[0] = c_.route->initial_heading;
      x[position_] = c_.route->start.x;
      x[position_ + 1] = c_.route->start.y;
    }
    // Bumpless start: the servo's integrator begins where it balances the plant's
    // initial state (u = 0), so a start away from psi = 0 does not kick the rudder
    // into saturation and the wrapped error alone decides the turn direction.
    if (c_.controller == HeadingController::lqr && law_.Ki != 0)
      x[controller_] = law_.output(0.0, x) / law_.Ki;  // -Ki xi0 = Kx x0
    guidance_.restart();
    relay_.sign = relay_.next_sign(surface(0.0, x));
    if (relay_.sign == 0) relay_.sign = 1;
  }

  void derivatives(double t, const double* x, double* dx) const override {
    const double delta = rudder(t, x);
    switch (c_.model) {
      case ShipModel::nomoto_first_order: c_.first_order.derivatives(x, delta, dx); break;
      case ShipModel::nomoto_second_order: c_.second_order.derivatives(x, delta, dx); break;
      case ShipModel::mariner: c_.mariner.derivatives(x, delta, dx); break;
    }
    if (c_.route && c_.model != ShipModel::mariner) PlanarKinematics{c_.route->speed}.derivatives(x[0], dx + position_);
    const double e = reference(t, x).error;
    if (c_.controller == HeadingController::pid)
      pid().derivatives(e, x + controller_, dx + controller_);
    else if (c_.controller == HeadingController::lqr)
      LqrServoLaw::derivatives(e, dx + controller_);
    else if (twisting())
      dx[controller_] = super_twisting().derivative(relay_.sign, x[controller_]);
  }

  int root_count() const override { return 2; }
  void roots(double t, const double* x, double* g) const override {
    g[0] = switching() ? relay_.switching_function(surface(t, x)) : 1.0;
    g[1] = c_.route ? guidance_.acceptance_function(x[position_], x[position_ + 1]) : 1.0;
  }
  int on_roots(double t, double* x, const int* crossed) override {
    int switches = 0;
    if (crossed[1] && c_.route) guidance_.advance(t, x[position_], x[position_ + 1], x[0]);
    if (switching()) {
      if (crossed[0]) switches += relay_.toggle();
      switches += settle_relay(t, x);  // a new waypoint may put S past the band at once
    }
    return switches;
  }

  double next_scheduled(double t) const override {
    return c_.route ? sim::never : c_.setpoints->next_change(t);
  }
  int on_scheduled(double t, double* x) override {
    return switching() ? settle_relay(t, x) : 0;
  }

  std::vector<std::string> output_names() const override {
    std::vector<std::string> names{"psi_deg", "psi_ref_deg", "error_deg", "delta_deg", "r_deg_s"};
    if (c_.model == ShipModel::mariner) names.insert(names.end(), {"rudder_deg", "speed_m_s"});
    if (c_.route) names.insert(names.end(), {"x_m", "y_m", "wp_index"});
    if (c_.controller == HeadingController::smc) names.push_back("s_surface");
    return names;
  }
  void outputs(double t, const double* x, double* out) const override {
    const auto ref = reference(t, x);
    *out++ = rad2deg(x[0]);
    *out++ = rad2deg(ref.heading);
    *out++ = rad2deg(ref.error);
    *out++ = rad2deg(rudder(t, x));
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
    if (c_.controller == HeadingController::smc) *out++ = surface(t, x);
  }

  /// The rudder angle [rad] the autopilot commands at (t, x).
  double rudder(double t, const double* x) const {
    switch (c_.controller) {
      case HeadingController::smc:
        switch (c_.smc_variant) {
          case SmcVariant::relay: return saturate(relay_.output(), c_.rudder_limit);
          case SmcVariant::boundary_layer: return BoundaryLayer{c_.rudder_limit, c_.boundary_layer}.output(surface(t, x));
          case SmcVariant::super_twisting: return super_twisting().output(surface(t, x), x[controller_]);
        }
        return 0;
      case HeadingController::pid: return saturate(pid().output(reference(t, x).error, x + controller_), c_.rudder_limit);
      case HeadingController::lqr: return saturate(law_.output(x[controller_], x), c_.rudder_limit);
    }
    return 0;
  }

 private:
  using Reference = WaypointGuidance::Reference;
  Reference reference(double t, const double* x) const {
    if (c_.route) return guidance_.reference(x[position_], x[position_ + 1], x[0]);
    const double h = c_.setpoints->value(t);
    return {h, 0.0, h - x[0]};
  }
  double surface(double t, const double* x) const {
    const auto ref = reference(t, x);
    return c_.surface(ref.error, ref.rate - x[1]);
  }
  bool twisting() const {
    return c_.controller == HeadingController::smc && c_.smc_variant == SmcVariant::super_twisting;
  }
  /// A relay whose switches are located: the dissertation's, or super-twisting's sign.
  bool switching() const { return c_.controller == HeadingController::smc && c_.smc_variant != SmcVariant::boundary_layer; }
  SuperTwisting super_twisting() const { return {c_.twisting_k1, c_.twisting_k2, c_.rudder_limit}; }
  Pid pid() const {
    Pid p = c_.pid;
    p.limit = c_.rudder_limit;
    return p;
  }
  int settle_relay(double t, const double* x) {
    const int next = relay_.next_sign(surface(t, x));
    if (next == relay_.sign) return 0;
    relay_.sign = next;
    return 1;
  }

  HeadingAutopilotConfig c_;
  int plant_states_ = 2, position_ = 2, controller_ = 2;
  std::optional<LqrServoResult<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>> design_;
  LqrServoLaw law_;
  HysteresisRelay relay_;
  WaypointGuidance guidance_;
};

}  // namespace tfc
