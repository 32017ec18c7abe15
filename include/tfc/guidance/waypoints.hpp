#pragma once
/// \file
/// Waypoint guidance (dissertation section 3.2, SPEC section 3): the desired heading
/// is atan2(y_wp - y, x_wp - x) — not eq. 3.26's arctan, which turns the wrong way in
/// two quadrants — and heading errors are wrapped into (-pi, pi].

#include <algorithm>
#include <cmath>
#include <vector>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"

namespace tfc {

/// Desired heading towards `target` from (x, y), and its rate for a vehicle moving
/// with velocity (vx, vy): d/dt atan2(dy, dx) = (dy vx - dx vy) / (dx^2 + dy^2).
struct BearingTo {
  double heading, rate, distance;
};
inline BearingTo bearing_to(const Point& target, double x, double y, double vx, double vy) {
  const double dx = target.x - x, dy = target.y - y;
  const double rho2 = dx * dx + dy * dy;
  return {std::atan2(dy, dx), rho2 > 0 ? (dy * vx - dx * vy) / rho2 : 0.0, std::sqrt(rho2)};
}

/// A waypoint of a rounded route, and the waypoint of the route it was made from.
struct RoundedWaypoint {
  Point at;
  std::size_t source;
};

/// The route start -> waypoints with each corner rounded by an arc of `radius` [m], given as
/// waypoints at most `step` of heading apart: the heading reference then turns at about
/// speed / radius, a turn-rate-limited path that followers with a speed envelope can
/// follow. An arc's points take the corner's waypoint as their source. A corner whose arc
/// does not fit within half of each of its legs is refused, naming it and the largest
/// radius that fits.
inline std::vector<RoundedWaypoint> rounded_corners(Point start, const std::vector<Point>& waypoints, double radius,
                                                    double step = deg2rad(5)) {
  std::vector<RoundedWaypoint> out;
  const auto leg = [](Point a, Point b) { return Point{b.x - a.x, b.y - a.y}; };
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    const Point from = k == 0 ? start : waypoints[k - 1], corner = waypoints[k];
    if (k + 1 == waypoints.size()) {
      out.push_back({corner, k});
      break;
    }
    const Point in = leg(from, corner), outgoing = leg(corner, waypoints[k + 1]);
    const double a = std::hypot(in.x, in.y), b = std::hypot(outgoing.x, outgoing.y);
    const double turn = a > 0 && b > 0 ? wrap_angle(std::atan2(outgoing.y, outgoing.x) - std::atan2(in.y, in.x)) : 0.0;
    if (std::abs(turn) < 1e-9) {  // straight on
      out.push_back({corner, k});
      continue;
    }
    const double tangent = radius * std::tan(std::abs(turn) / 2), room = std::min(a, b) / 2;
    if (tangent > room)
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("route: waypoint ", k + 1, "'s turn of ", rad2deg(std::abs(turn)), " deg needs ",
                                      tangent, " m of each leg for a radius of ", radius, " m, more than half its legs (",
                                      room, " m): the largest radius that fits is ", room / std::tan(std::abs(turn) / 2),
                                      " m"));
    // The arc from the tangent point on the leg in to the one on the leg out, about the
    // centre on the inside of the turn.
    const double heading = std::atan2(in.y, in.x), side = turn > 0 ? 1.0 : -1.0;
    const Point enter{corner.x - tangent * in.x / a, corner.y - tangent * in.y / a};
    const Point centre{enter.x - side * radius * std::sin(heading), enter.y + side * radius * std::cos(heading)};
    const int pieces = std::max(1, int(std::ceil(std::abs(turn) / step)));
    for (int p = 0; p <= pieces; ++p) {
      const double h = heading + turn * double(p) / double(pieces);
      out.push_back({{centre.x + side * radius * std::sin(h), centre.y - side * radius * std::cos(h)}, k});
    }
  }
  return out;
}

}  // namespace tfc

namespace tfc {

struct WaypointRoute {
  std::vector<Point> waypoints;
  double speed = 1;              ///< [m/s]
  double acceptance_radius = 5;  ///< [m], in the horizontal plane
  Point start{};
  double initial_heading = 0;    ///< [rad]
  /// For an aircraft: each waypoint's altitude [m] (empty: level at start_altitude), and
  /// the altitude it starts at. The acceptance stays horizontal: an aircraft climbs
  /// towards the active waypoint's altitude while it flies to it.
  std::vector<double> altitudes;
  double start_altitude = 0;
  /// The radius its corners were rounded by (rounded_corners; 0: as given) [m]: the
  /// heading reference then turns at about speed / turn_radius.
  double turn_radius = 0;
  /// The altitude asked for while waypoint `active` is active (the last one's after the end).
  double altitude(std::size_t active) const {
    if (altitudes.empty()) return start_altitude;
    return altitudes[std::min(active, altitudes.size() - 1)];
  }
};

/// Follows a route: the active waypoint's bearing is the heading reference; the next
/// waypoint becomes active when the vehicle enters the acceptance radius (a root of
/// acceptance_function, located by the integrator). After the last, the heading holds.
class WaypointGuidance {
 public:
  struct Reference {
    double heading, rate, error;  ///< error = wrap(heading - psi)
  };

  WaypointGuidance() = default;
  explicit WaypointGuidance(WaypointRoute route) : route_(std::move(route)) {}

  const WaypointRoute& route() const { return route_; }
  std::size_t active() const { return active_; }
  bool finished() const { return active_ >= route_.waypoints.size(); }
  const std::vector<double>& reached_times() const { return reached_; }

  void restart() {
    active_ = 0;
    reached_.clear();
  }
  Reference reference(double x, double y, double psi) const {
    if (finished()) return {final_heading_, 0.0, wrap_angle(final_heading_ - psi)};
    const double v = route_.speed;
    const auto b = bearing_to(route_.waypoints[active_], x, y, v * std::cos(psi), v * std::sin(psi));
    return {b.heading, b.rate, wrap_angle(b.heading - psi)};
  }
  /// Distance to the active waypoint minus the acceptance radius (1 when finished).
  double acceptance_function(double x, double y) const {
    if (finished()) return 1.0;
    return bearing_to(route_.waypoints[active_], x, y, 0, 0).distance - route_.acceptance_radius;
  }
  /// The acceptance root was located at time t (entering the circle: the root's
  /// direction is falling). A next waypoint whose circle overlaps, so that the vehicle
  /// is inside it already, is reached at the same time.
  void advance(double t, double x, double y, double psi) {
    do {
      if (finished()) return;
      reached_.push_back(t);
      if (active_ + 1 == route_.waypoints.size()) final_heading_ = reference(x, y, psi).heading;
      ++active_;
    } while (!finished() && acceptance_function(x, y) <= 0);
  }
  /// The direction of the acceptance root: falling, on entry only.
  static constexpr int acceptance_direction = -1;

 private:
  WaypointRoute route_;
  std::size_t active_ = 0;
  double final_heading_ = 0;
  std::vector<double> reached_;
};

}  // namespace tfc
