#pragma once
/// \file
/// UV1, the virtual vehicle a tensegrity formation hangs on (SPEC section 4): the
/// second-order Nomoto ship under an LQR servo autopilot on waypoint guidance, or in
/// space (chapter 6) a fixed-wing aircraft under its heading and altitude holds flying a
/// route with altitudes. Six states: the ship's [psi, r, x3, x, y, xi], the aircraft's
/// [psi, bank, gamma, x, y, h]; one root, the active waypoint's acceptance circle.

#include <optional>
#include <vector>

#include "tfc/control/law_design.hpp"
#include "tfc/control/limits.hpp"
#include "tfc/formation/link_geometry.hpp"
#include "tfc/guidance/waypoints.hpp"
#include "tfc/models/fixed_wing.hpp"
#include "tfc/models/kinematics.hpp"
#include "tfc/models/nomoto.hpp"

namespace tfc {

struct VirtualVehicleConfig {
  NomotoSecondOrder ship = NomotoSecondOrder::mariner();
  Eigen::Vector4d q{3, 1000, 1, 1};  ///< LQR servo weights over [xi, psi, r, x3]
  double r = 100;
  double rudder_limit = deg2rad(45);
  WaypointRoute route;
  /// An aircraft instead of the ship (the 3-D formation of chapter 6): its kinematics
  /// (its airspeed is the route's speed) and its heading and altitude holds. States
  /// [psi, bank, gamma, x, y, h], the ship's [psi, r, x3, x, y, xi].
  std::optional<FixedWingKinematics> aircraft;
  FixedWingAutopilot autopilot;
};

class VirtualVehicle {
 public:
  static constexpr int states = 6;

  explicit VirtualVehicle(VirtualVehicleConfig config) : c_(std::move(config)), servo_(servo(c_)) {
    if (c_.route.waypoints.empty())
      throw InputError(ErrorCode::invalid_argument, "formation: the virtual vehicle has no waypoints");
    if (c_.aircraft) {
      c_.aircraft->speed = c_.route.speed;
      c_.aircraft->check();
    }
  }
  const VirtualVehicleConfig& config() const { return c_; }

  /// At the route's start, on its initial heading; the ship's servo at rest (a bumpless
  /// start, as the heading autopilot's).
  void initial_state(double* x) {
    std::fill(x, x + states, 0.0);
    x[0] = c_.route.initial_heading;
    x[3] = c_.route.start.x;
    x[4] = c_.route.start.y;
    guidance_ = WaypointGuidance(c_.route);
    if (c_.aircraft)
      x[FixedWingKinematics::h] = c_.route.start_altitude;
    else
      servo_.rebase(0.0, signals(x), x + 5);
  }
  /// The six states' derivatives: towards the active waypoint's bearing (and altitude).
  void derivatives(const double* x, double* dx) const {
    if (const auto& plane = c_.aircraft) {
      const double heading = guidance_.reference(x[3], x[4], x[0]).heading;
      const auto command = c_.autopilot.commands(*plane, x, heading, c_.route.altitude(guidance_.active()));
      plane->derivatives(x, command.bank, command.flight_path, dx);
      return;
    }
    const auto ref = signals(x);
    const double delta = saturate(servo_.output(ref, x + 5), c_.rudder_limit);
    c_.ship.derivatives(x, delta, dx);
    PlanarKinematics{c_.route.speed}.derivatives(x[0], dx + 3);
    servo_.derivatives(ref, x + 5, dx + 5);
  }
  /// The waypoint acceptance root, and its event.
  double waypoint_function(const double* x) const { return guidance_.acceptance_function(x[3], x[4]); }
  void on_waypoint(double t, const double* x) { guidance_.advance(t, x[3], x[4], x[0]); }
  std::size_t active_waypoint() const { return guidance_.active(); }
  const std::vector<double>& waypoint_times() const { return guidance_.reached_times(); }

  Point3 position(const double* x) const { return {x[3], x[4], c_.aircraft ? x[FixedWingKinematics::h] : 0.0}; }
  /// The flight-path angle gamma (0 for the ship).
  double flight_path(const double* x) const { return c_.aircraft ? x[FixedWingKinematics::gamma] : 0.0; }
  /// The pose from the states x and their derivatives dx.
  VehiclePose pose(const double* x, const double* dx) const {
    VehiclePose p;
    const bool plane = c_.aircraft.has_value();
    using F = FixedWingKinematics;
    p.position = position(x);
    p.velocity = {dx[3], dx[4], plane ? dx[F::h] : 0.0};
    p.heading = x[0];
    p.heading_rate = dx[0];
    if (plane) {
      p.flight_path = x[F::gamma];
      p.flight_path_rate = dx[F::gamma];
    }
    return p;
  }

 private:
  static Law servo(const VirtualVehicleConfig& v) {
    return LqrServoLaw::from(lqr_servo(v.ship.A(), v.ship.B(), Eigen::RowVector3d(1, 0, 0),
                                       Eigen::Matrix4d(v.q.asDiagonal()), Eigen::Matrix<double, 1, 1>::Constant(v.r)));
  }
  /// The ship's loop: the waypoint heading error on psi, its states [psi, r, x3].
  LoopSignals signals(const double* x) const {
    const auto ref = guidance_.reference(x[3], x[4], x[0]);
    return {ref.error, ref.rate - x[1], x};
  }

  VirtualVehicleConfig c_;
  Law servo_;
  WaypointGuidance guidance_;
};

}  // namespace tfc
