#pragma once
/// \file
/// A follower of the chapter 6 formation (SPEC section 8): a vehicle with dynamics of its
/// own and the law that makes it track its tensegrity point. tfc::VehicleFormation
/// composes one per follower vehicle; the models are ShipFollower, RobotFollower and
/// PointMassFollower. A follower keeps no state of its own outside the state vector, so
/// one instance serves every vehicle of a formation.

#include <cmath>
#include <string>
#include <vector>

#include "tfc/formation/link_geometry.hpp"

namespace tfc {

/// The pose of a vehicle at p moving at v and accelerating at a: its heading and
/// flight-path angle are those of its velocity (the frame of a link hung on it).
inline VehiclePose moving_pose(const Point3& p, const Point3& v, const Point3& a) {
  VehiclePose pose;
  pose.position = p;
  pose.velocity = v;
  const double h2 = v.x * v.x + v.y * v.y, h = std::sqrt(h2), v2 = h2 + v.z * v.z;
  pose.heading = std::atan2(v.y, v.x);
  pose.heading_rate = h2 > 0 ? (v.x * a.y - v.y * a.x) / h2 : 0.0;
  pose.flight_path = std::atan2(v.z, h);
  pose.flight_path_rate = v2 > 0 && h > 0 ? (h * a.z - v.z * (v.x * a.x + v.y * a.y) / h) / v2 : 0.0;
  return pose;
}

/// What a vehicle moves in, and so which flow of the environment moves it
/// (tfc/models/environment.hpp): a ship the current, an aircraft the wind.
enum class Medium { ground, water, air };

class Follower {
 public:
  virtual ~Follower() = default;
  virtual std::string model() const = 0;  ///< "ship", "mariner", "robot", "point_mass", "aircraft"
  virtual int states() const = 0;
  virtual double top_speed() const = 0;  ///< [m/s]
  /// The least speed it holds under way [m/s] (a ship's speed loop may not go below it).
  virtual double min_speed() const { return 0; }
  /// Its size: the radius of the disc (the ball, in space) that holds it [m]. Two vehicles
  /// closer than the sum of their sizes are in contact (tfc/formation/separation.hpp).
  virtual double radius() const = 0;
  virtual Medium medium() const { return Medium::ground; }
  /// At `start`'s position, heading and velocity (as far as the vehicle can move so).
  virtual void initial_state(const VehiclePose& start, double* x) const = 0;
  /// x' while tracking `target` (in its surroundings, `target.around`).
  virtual void derivatives(const TrackingTarget& target, const double* x, double* dx) const = 0;
  /// x' without commands, in the flow of its medium (a vehicle that has failed coasts: the
  /// ship with its rudder amidships and no thrust, the robot unpowered, the point mass
  /// without thrust, the aircraft gliding).
  virtual void coast(const Surroundings& around, const double* x, double* dx) const = 0;
  /// True when pose() depends on the vehicle's own states alone (the rates of coast() give
  /// it), not on the rates its command sets: its block then feeds nothing through, and
  /// each follower's derivatives depend only on its own states, its link's, its parent's
  /// and the virtual vehicle's, a sparse Jacobian (tfc/formation/follower_blocks.hpp).
  virtual bool pose_from_states() const { return false; }
  /// The pose at x; dx = x' (for the rates).
  virtual VehiclePose pose(const double* x, const double* dx) const = 0;
  /// The actuator signals, as written to the table (names with their units).
  virtual std::vector<std::string> actuator_names() const = 0;
  virtual void actuators(const TrackingTarget& target, const double* x, double* out) const = 0;
  /// True while an actuator is held at its limit.
  virtual bool saturated(const TrackingTarget& target, const double* x) const = 0;

  // A follower commanded by an acceleration (a double integrator) can have its command
  // filtered for safety (tfc/guidance/safety_filter.hpp); the others cannot.
  virtual bool commands_acceleration() const { return false; }
  /// Its tracking command, within its bound; the bound [m/s^2].
  virtual Point3 tracking_acceleration(const TrackingTarget& /*target*/, const double* /*x*/) const { return {}; }
  virtual double acceleration_limit() const { return 0; }
  /// x' under the acceleration a (filtered), and its actuators under it.
  virtual void derivatives_under(const Point3& /*a*/, const double* /*x*/, double* /*dx*/) const {}
  virtual void actuators_under(const Point3& /*a*/, const double* /*x*/, double* /*out*/) const {}
};

}  // namespace tfc
