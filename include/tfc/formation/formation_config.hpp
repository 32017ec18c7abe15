#pragma once
/// \file
/// What a tensegrity formation is made of (tfc/formation/formation.hpp): its vehicles,
/// the virtual vehicle, the links' plant and law, the setpoints and disturbance, the
/// scheduled failures and re-joins, gusts, the network, the safe area and its visitors.

#include <algorithm>
#include <memory>
#include <optional>
#include <vector>

#include "tfc/control/law_design.hpp"
#include "tfc/core/error.hpp"
#include "tfc/formation/network.hpp"
#include "tfc/formation/safe_area.hpp"
#include "tfc/formation/virtual_vehicle.hpp"
#include "tfc/models/spring_mass_damper.hpp"
#include "tfc/sim/signals.hpp"

namespace tfc {

/// The defaults of a link's laws, shared by the library and the scenario reader.
struct LinkLawDefaults {
  static constexpr double relay_amplitude = 10000;  ///< [N], the force bound of every SMC variant
  /// The relay's filter after section 4.3; hysteresis and layer as SmcDefaults, in metres.
  static SecondOrderFilter relay_filter() { return {SmcDefaults::filter_wn, SmcDefaults::filter_zeta}; }
  static LqrServoWeights lqr() { return {Eigen::Vector3d(40, 1000, 10000), 5}; }  ///< over [xi, d, d']
};

/// A scheduled change of the chain: vehicle (2..m) fails or re-joins at time t.
struct VehicleEvent {
  int vehicle;
  double t;
  bool rejoin = false;
};

/// A force on one vehicle's link over [t, t + duration) (a gust), beside the disturbance
/// every link sees.
struct LinkGust {
  int vehicle;
  double t, duration, force;
};

/// A vehicle that starts outside the chain, at `position` (a vehicle follower also with
/// `velocity`, coasting): it joins when it enters the safe area.
struct Visitor {
  int vehicle;
  Point3 position, velocity;
};

struct FormationConfig {
  int vehicles = 4;
  VirtualVehicleConfig leader;
  SpringMassDamper link_dynamics{};
  LawSpec link_law = LinkLawDefaults::lqr();  ///< every link's law (an LQR servo is designed on the link)
  std::vector<double> theta;  ///< relative orientation of each link [rad], m - 1 entries
  std::vector<double> phi;    ///< elevation of each link [rad], m - 1 entries; empty: 0 (eq. 4.1)
  std::shared_ptr<const sim::StepSequence> setpoints;  ///< formation distance [m], all links
  double setpoint_time_constant = 1;  ///< first-order setpoint filter [s]
  /// After a re-join, each re-hung link's orientation returns to its designed theta as a
  /// first-order lag [s]: a vehicle re-joining from far away swings round at d theta' (the
  /// distance walks back at the link's own pace).
  double orientation_time_constant = 30;
  double initial_distance = 0;        ///< d(0) of every link [m]
  bool rest_at_setpoint = true;       ///< spring rest length = filtered setpoint (else 0)
  sim::SignalPtr disturbance;         ///< w(t) on every link [N]; null for none
  std::vector<VehicleEvent> events;
  /// The network through which each link's law sees its link (tfc/formation/network.hpp);
  /// none: every law sees its link's state as it is.
  std::optional<NetworkConfig> network;
  /// The safe area (tfc/formation/safe_area.hpp): a follower that leaves it is rejected
  /// (the chain re-forms without it, as on a failure); one outside the chain that enters it
  /// joins, at the chain's end or in its old slot. Located events; none: no area.
  std::optional<SafeArea> safe_area;
  std::vector<Visitor> visitors;
  std::vector<LinkGust> gusts;
};

/// A formation moves in space when an aircraft leads it or a link has an elevation.
inline bool in_space(const FormationConfig& c) {
  return c.leader.aircraft.has_value() || std::any_of(c.phi.begin(), c.phi.end(), [](double phi) { return phi != 0; });
}

/// Throws InputError naming the first part of c that makes no formation.
inline void check_formation(const FormationConfig& c) {
  if (c.vehicles < 2) throw InputError(ErrorCode::invalid_argument, "formation: needs at least 2 vehicles");
  if (int(c.theta.size()) != c.vehicles - 1)
    throw InputError(ErrorCode::dimension_mismatch,
                     detail::concat("formation: ", c.vehicles - 1, " relative orientations needed, got ", c.theta.size()));
  if (!c.phi.empty() && int(c.phi.size()) != c.vehicles - 1)
    throw InputError(ErrorCode::dimension_mismatch,
                     detail::concat("formation: ", c.vehicles - 1, " link elevations needed, got ", c.phi.size()));
  if (!c.setpoints) throw InputError(ErrorCode::invalid_argument, "formation: no setpoints");
  for (const auto& e : c.events)
    if (e.vehicle < 2 || e.vehicle > c.vehicles)
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("formation: event for vehicle ", e.vehicle, ", which is not a follower (2..", c.vehicles, ")"));
  for (const auto& g : c.gusts)
    if (g.vehicle < 2 || g.vehicle > c.vehicles || !(g.duration > 0))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("formation: a gust needs a follower (2..", c.vehicles, ") and a duration > 0, got vehicle ",
                                      g.vehicle, ", ", g.duration, " s"));
  for (const auto& v : c.visitors) {
    if (v.vehicle < 2 || v.vehicle > c.vehicles)
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("formation: visitor ", v.vehicle, " is not a follower (2..", c.vehicles, ")"));
    if (!c.safe_area)
      throw InputError(ErrorCode::invalid_argument, "formation: visitors join on entering the safe area: give one");
  }
}

/// The gusts' force on vehicle i's link at t (their edges passed at the edge, as a signal's).
inline double gust_force(const std::vector<LinkGust>& gusts, int vehicle, double t) {
  double f = 0;
  for (const auto& g : gusts)
    if (g.vehicle == vehicle && t >= g.t - sim::time_tolerance(g.t) &&
        t < g.t + g.duration - sim::time_tolerance(g.t + g.duration))
      f += g.force;
  return f;
}

/// The first time > t of a scheduled failure or re-join (the inputs' changes are the
/// formation's source blocks' events, tfc/formation/formation_blocks.hpp).
inline double next_vehicle_event(const FormationConfig& c, double t) {
  double next = sim::never;
  for (const auto& e : c.events) next = sim::earlier_after(t, e.t, next);
  return next;
}
/// The first gust edge (a start or an end) > t.
inline double next_gust_edge(const std::vector<LinkGust>& gusts, double t) {
  double next = sim::never;
  for (const auto& g : gusts) next = sim::earlier_after(t, g.t + g.duration, sim::earlier_after(t, g.t, next));
  return next;
}

/// A vehicle's crossing of the safe area's boundary, as it was acted on.
struct AreaEvent {
  double t;
  int vehicle;
  bool entered;  ///< entered (and joined), or left (and was rejected)
  int parent;    ///< the vehicle it was hung on when it joined (0 when rejected)
};

}  // namespace tfc
