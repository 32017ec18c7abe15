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

/// A vehicle's crossing of the safe area's boundary, as it was acted on.
struct AreaEvent {
  double t;
  int vehicle;
  bool entered;  ///< entered (and joined), or left (and was rejected)
  int parent;    ///< the vehicle it was hung on when it joined (0 when rejected)
};

}  // namespace tfc
