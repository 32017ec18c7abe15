#pragma once
/// \file
/// The tensegrity formation with followers that are vehicles (chapter 6, SPEC section 8):
/// the graph of tfc::Formation — its virtual vehicle, its links under their laws, its chain
/// — stays the reference generator, and each follower is a vehicle with dynamics of its own
/// (tfc/formation/follower.hpp) that tracks its tensegrity point: the end of its link,
/// placed by eq. 4.1 from its parent's *actual* position. The frame of eq. 4.1 is the
/// virtual vehicle's heading, as in chapter 4, or the parent's own heading (and, in space,
/// flight-path angle). The distances and bearings reported are measured between the
/// actual vehicles. A vehicle that fails coasts without commands; the chain re-forms on
/// the actual positions, as it re-forms on eq. 4.1's in the kinematic formation. The
/// followers are blocks of the formation's diagram (tfc/formation/follower_blocks.hpp),
/// re-connected as the chain re-hangs them, so that the diagram's dependencies are the
/// Jacobian's pattern. States: the formation's, then each follower's (vehicles 2..m).

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include "tfc/formation/follower.hpp"
#include "tfc/formation/follower_blocks.hpp"
#include "tfc/formation/formation.hpp"
#include "tfc/formation/neighbour_grid.hpp"
#include "tfc/guidance/safety_filter.hpp"

namespace tfc {

struct VehicleFormationConfig {
  FormationConfig formation;
  std::shared_ptr<const Follower> follower;  ///< every follower's vehicle and tracking law
  /// The frame a link is placed in: the virtual vehicle's (eq. 4.1) or its parent's.
  enum class Frame { leader, parent } frame = Frame::leader;
  /// Obstacle avoidance: a safety filter on every follower's tracking command (followers
  /// commanded by an acceleration); none: the commands as they are.
  std::optional<SafetyFilterConfig> safety;
  /// The current and the wind the followers move in (tfc/models/environment.hpp); none: calm.
  std::optional<EnvironmentConfig> environment;
};

/// What the followers are asked for while the virtual vehicle turns at its tightest
/// radius R (a rounded route's WaypointRoute::turn_radius; an aircraft's U^2 / (g tan of
/// its bank limit)) at its speed U, every link at its longest setpoint: the leader's frame
/// turns the whole shape at U / R, so the point farthest from the virtual vehicle, at
/// `reach`, moves at up to U (1 + reach / R) on the outside of the turn and down to
/// U (1 - reach / R) on the inside (the links' own rates come on top).
struct TurnEnvelope {
  double radius = 0;                ///< the leader's tightest turn [m]; 0: it turns on the spot
  double reach = 0;                 ///< the farthest tensegrity point from the virtual vehicle [m]
  double slowest = 0, fastest = 0;  ///< [m/s]
};

/// The virtual vehicle's tightest turn [m]: the larger of the route's rounding and, for an
/// aircraft, the radius of its banked turn; 0 when neither bounds it.
inline double leader_turn_radius(const VirtualVehicleConfig& v) {
  double R = v.route.turn_radius;
  if (v.aircraft) R = std::max(R, v.route.speed * v.route.speed / (v.aircraft->gravity * std::tan(v.aircraft->bank_limit)));
  return R;
}

inline TurnEnvelope turn_envelope(const FormationConfig& c) {
  check_formation(c);  // its setpoints and one orientation per link, before they are read
  const double longest = *std::max_element(c.setpoints->values().begin(), c.setpoints->values().end());
  TurnEnvelope e;
  Point3 at;
  for (int i = 2; i <= c.vehicles; ++i) {  // the chain as it starts: each on the one before
    const double phi = c.phi.empty() ? 0.0 : c.phi[std::size_t(i - 2)];
    at = at + longest * link_direction(c.theta[std::size_t(i - 2)], phi, 0.0, 0.0);
    e.reach = std::max(e.reach, std::hypot(at.x, at.y));
  }
  const double U = c.leader.route.speed, R = e.radius = leader_turn_radius(c.leader);
  e.fastest = R > 0 ? U * (1 + e.reach / R) : std::numeric_limits<double>::infinity();
  e.slowest = R > 0 ? U * (1 - e.reach / R) : -std::numeric_limits<double>::infinity();
  return e;
}

/// Throws InputError when the leader's turns ask the followers for more than their speeds:
/// a virtual vehicle that turns faster than its followers can follow. It names the least
/// radius that works (and, for an aircraft, the bank limit that gives it).
inline void check_turn_envelope(const FormationConfig& c, const Follower& f) {
  const auto e = turn_envelope(c);
  if (!(e.radius > 0)) return;
  const double U = c.leader.route.speed, top = f.top_speed(), least = f.min_speed();
  if (e.fastest <= top && (least <= 0 || e.slowest >= least)) return;  // a vehicle with no least speed may stop
  // R >= U reach / (top - U), and R >= U reach / (U - least)
  const double inf = std::numeric_limits<double>::infinity();
  const double needed = std::max(top > U ? U * e.reach / (top - U) : inf,
                                 least > 0 ? (U > least ? U * e.reach / (U - least) : inf) : 0.0);
  std::string bank;
  if (c.leader.aircraft && std::isfinite(needed))
    bank = detail::concat(" (a bank limit of at most ",
                          rad2deg(std::atan(U * U / (c.leader.aircraft->gravity * needed))), " deg)");
  throw InputError(ErrorCode::invalid_argument,
                   detail::concat("vehicle formation: turning at radius ", e.radius, " m and ", U, " m/s, the point ",
                                  e.reach, " m from the virtual vehicle moves at ", e.slowest, " to ", e.fastest,
                                  " m/s, outside the followers' ", least, " to ", top,
                                  " m/s: a turn radius of at least ", needed, " m", bank, " keeps it within"));
}

class VehicleFormation final : public sim::HybridSystem {
 public:
  explicit VehicleFormation(VehicleFormationConfig config)
      : c_(checked(std::move(config))),
        follower_(c_.follower),
        environment_(c_.environment ? std::make_shared<const Environment>(*c_.environment, c_.formation.vehicles)
                                    : nullptr),
        reference_(c_.formation, [this](sim::DiagramBuilder& b) { add_followers(b); }) {
    // Fail and re-join re-hang links on where the vehicles are.
    reference_.use_positions([this](double t, const double* x) { return poses(t, x).positions; });
    const auto& d = reference_.parts();
    const auto m = std::size_t(vehicles()) + 1;
    vehicle_.assign(m, nullptr);
    point_.assign(m, nullptr);
    index_.assign(m, 0);
    point_index_.assign(m, 0);
    wired_.assign(m, 0);
    for (int i = 2; i <= vehicles(); ++i) {
      index_[std::size_t(i)] = d.index_of("vehicle" + std::to_string(i));
      point_index_[std::size_t(i)] = d.index_of("point" + std::to_string(i));
      vehicle_[std::size_t(i)] = &static_cast<FollowerBlock&>(reference_.parts().block(index_[std::size_t(i)]));
      point_[std::size_t(i)] = &static_cast<TensegrityPoint&>(reference_.parts().block(point_index_[std::size_t(i)]));
      wired_[std::size_t(i)] = i - 1;
    }
    if (c_.safety) {
      safety_index_ = d.index_of("safety");
      safety_ = &static_cast<SafetyBlock&>(reference_.parts().block(safety_index_));
    }
    scratch_.resize(state_size());
    reference_columns_ = reference_.output_names().size();
    actuators_ = follower_->actuator_names().size();
  }

  VehicleFormation(const VehicleFormation&) = delete;  // the formation holds a callback into this
  VehicleFormation& operator=(const VehicleFormation&) = delete;

  int vehicles() const { return c_.formation.vehicles; }
  const Formation& reference() const { return reference_; }
  const Follower& follower() const { return *follower_; }
  /// Every vehicle's size (tfc/formation/separation.hpp): the followers' model's; the
  /// virtual vehicle, which the chain hangs from, is taken to be one of them.
  double vehicle_radius() const { return follower_->radius(); }
  const VehicleFormationConfig& config() const { return c_; }
  /// Where follower i's states (2..m) start in the state vector.
  std::size_t follower_offset(int vehicle) const {
    return std::size_t(reference_.parts().state_offset(index_[std::size_t(vehicle)]));
  }

  std::size_t state_size() const override { return reference_.state_size(); }

  /// Each follower starts at its tensegrity point, moving with it; a visitor where it is
  /// given, with its velocity.
  void initial_state(double* x) override {
    reference_.initial_state(x);
    for (int i = 2; i <= vehicles(); ++i) point_[std::size_t(i)]->restart();
    follow_chain();
    // In chain order, each from its parent's pose (as its point will place it).
    std::vector<VehiclePose> pose(std::size_t(vehicles()) + 1);
    double* dx = scratch_.data();
    reference_.derivatives(0.0, x, dx);
    pose[1] = reference_.leader().pose(x, dx);
    const auto& chain = reference_.chain();
    for (int i : chain.order()) {
      const VehiclePose& parent = pose[std::size_t(chain.parent(i))];
      const VehiclePose& frame = c_.frame == VehicleFormationConfig::Frame::leader ? pose[1] : parent;
      auto target = chain.active(i) ? link_target(parent, frame, chain.geometry().shape(i, 0.0, x + reference_.link_offset(i)))
                                    : TrackingTarget{};
      for (const auto& v : c_.formation.visitors)
        if (v.vehicle == i) target = {v.position, v.velocity, {}};
      // It starts moving through its medium so that, with the flow, it moves with its point.
      target.around = around(0.0, i);
      VehiclePose start = frame;
      start.position = target.position;
      start.velocity = target.velocity - target.around.flow;
      if (std::hypot(target.velocity.x, target.velocity.y) > 0) start.heading = std::atan2(target.velocity.y, target.velocity.x);
      double* xi = x + follower_offset(i);
      follower_->initial_state(start, xi);
      follower_->derivatives(target, xi, dx + follower_offset(i));
      pose[std::size_t(i)] = follower_->pose(xi, dx + follower_offset(i));
    }
    check_clear_start(pose);
    if (safety_) check_safe_start(pose);
  }

  /// The safety filter (none without one).
  const SafetyFilter* safety_filter() const { return safety_ ? &safety_->filter() : nullptr; }

  void derivatives(double t, const double* x, double* dx) const override { reference_.derivatives(t, x, dx); }

  /// Groups: the blocks with states, in the order of the states (UV1, each link, each
  /// follower); each depends on the blocks its diagram's connections say, at present: a
  /// follower on its own states, its link's, its parent's and UV1's, where its parent's
  /// pose is a function of the parent's states; with a safety filter on every other.
  sim::JacobianPattern jacobian_pattern() const override { return sim::jacobian_pattern(reference_.parts()); }

  // The formation's events: the waypoints, the relays' switches, the scheduled steps; the
  // followers then follow the chain.
  int root_count() const override { return reference_.root_count(); }
  void roots(double t, const double* x, double* g) const override { reference_.roots(t, x, g); }
  std::vector<int> root_directions() const override { return reference_.root_directions(); }
  int on_roots(double t, double* x, const int* crossed) override {
    const int switches = reference_.on_roots(t, x, crossed);
    follow_chain();
    return switches;
  }
  double next_scheduled(double t) const override { return reference_.next_scheduled(t); }
  int on_scheduled(double t, double* x) override {
    const int switches = reference_.on_scheduled(t, x);
    follow_chain();
    return switches;
  }

  /// The formation's columns, the positions being the actual vehicles'; then per follower
  /// its tensegrity point, speed, tracking error, saturation and actuators; per link the
  /// distance and the bearing error measured between the actual vehicles.
  std::vector<std::string> output_names() const override {
    auto names = reference_.output_names();
    for (int i = 2; i <= vehicles(); ++i) {
      const std::string p = "uv" + std::to_string(i) + "_";
      for (const char* s : {"ref_x_m", "ref_y_m", "speed_m_s", "error_m", "saturated"}) names.push_back(p + s);
      if (reference_.spatial()) names.push_back(p + "ref_z_m");
      for (const auto& a : follower_->actuator_names()) names.push_back(p + a);
    }
    for (int j = 1; j < vehicles(); ++j)
      for (const char* s : {"_measured_m", "_bearing_error_deg"}) names.push_back("link" + std::to_string(j) + s);
    if (safety_)  // the safety filter: clearances, and what it did
      for (int i = 2; i <= vehicles(); ++i)
        for (const char* s : {"_clearance_m", "_separation_m", "_filtered", "_barriers", "_slack_m_s2"})
          names.push_back("uv" + std::to_string(i) + s);
    return names;
  }
  void outputs(double t, const double* x, double* out) const override {
    const auto now = poses(t, x);
    const auto& pose = now.poses;
    reference_.outputs(t, x, out);
    const auto& chain = reference_.chain();
    const auto& d = reference_.parts();
    const std::size_t columns = reference_columns_, m = std::size_t(vehicles());
    for (std::size_t i = 2; i <= m; ++i) {  // uv<i>_x_m, uv<i>_y_m lead the formation's columns
      out[2 * (i - 1)] = pose[i].position.x;
      out[2 * (i - 1) + 1] = pose[i].position.y;
      if (reference_.spatial()) out[columns - 1 - m + (i - 1)] = pose[i].position.z;  // uv<i>_z_m, before gamma_deg
    }
    out += columns;
    for (int i = 2; i <= vehicles(); ++i) {
      auto target = read_target(d.last_output(point_index_[std::size_t(i)]));
      target.around = around(t, i);
      const double* xi = x + follower_offset(i);
      const bool active = chain.active(i);
      *out++ = target.position.x;
      *out++ = target.position.y;
      *out++ = norm(pose[std::size_t(i)].velocity);
      *out++ = active ? norm(target.position - pose[std::size_t(i)].position) : 0.0;
      *out++ = active ? (follower_->saturated(target, xi) ? 1.0 : 0.0) : 0.0;
      if (reference_.spatial()) *out++ = target.position.z;
      if (active && safety_) {
        const double* a = command(i);
        follower_->actuators_under({a[0], a[1], a[2]}, xi, out);
      } else if (active) {
        follower_->actuators(target, xi, out);
      } else {  // coasting
        std::fill(out, out + actuators_, 0.0);
      }
      out += actuators_;
    }
    for (int i = 2; i <= vehicles(); ++i) {  // the angle between the actual and the designed direction
      const Point3 r = pose[std::size_t(i)].position - pose[std::size_t(chain.parent(i))].position;
      const VehiclePose& frame = c_.frame == VehicleFormationConfig::Frame::leader ? pose[1] : pose[std::size_t(chain.parent(i))];
      const Point3 u = link_direction(chain.geometry().theta(i, t), chain.geometry().phi(i, t), frame.heading, frame.flight_path);
      const double dist = norm(r), along = dist > 0 ? (r.x * u.x + r.y * u.y + r.z * u.z) / dist : 1.0;
      *out++ = dist;
      *out++ = rad2deg(std::acos(std::clamp(along, -1.0, 1.0)));
    }
    if (safety_) {
      const double* report = d.last_output(safety_index_, std::size_t(vehicles() - 1));
      for (int i = 2; i <= vehicles(); ++i) {
        const Point3 p = pose[std::size_t(i)].position;
        double nearest = std::numeric_limits<double>::infinity();
        for (int j = 2; j <= vehicles(); ++j)
          if (j != i) nearest = std::min(nearest, norm(p - pose[std::size_t(j)].position));
        const double* r = report + 3 * (i - 2);
        *out++ = safety_->filter().clearance(p, reference_.spatial());
        *out++ = nearest;
        *out++ = r[0];
        *out++ = r[1];
        *out++ = r[2];
      }
    }
  }

 private:
  static VehicleFormationConfig checked(VehicleFormationConfig c) {
    if (!c.follower) throw InputError(ErrorCode::invalid_argument, "vehicle formation: no follower model");
    check_turn_envelope(c.formation, *c.follower);
    if (c.safety && !c.follower->commands_acceleration())
      throw InputError(ErrorCode::invalid_argument,
                       "vehicle formation: the safety filter needs followers commanded by an acceleration "
                       "('point_mass'), not '" + c.follower->model() + "'");
    if (c.environment && (norm(c.environment->wave_drift) > 0 || c.environment->wave_drift_variation > 0) &&
        c.follower->model() != "mariner")
      throw InputError(ErrorCode::invalid_argument, "vehicle formation: the waves' drift force needs a hull with sway "
                                                    "and a mass ('mariner'), not '" + c.follower->model() + "'");
    for (const auto& e : c.formation.events)
      if (sim::same_instant(e.t, 0.0))
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("vehicle formation: vehicle ", e.vehicle,
                                        "'s event at t = 0: a follower that is a vehicle starts in the chain"));
    return c;
  }

  /// The followers' blocks (tfc/formation/follower_blocks.hpp), wired as the chain starts:
  /// each on the one before.
  void add_followers(sim::DiagramBuilder& b) {
    const int m = vehicles();
    const bool parent_frame = c_.frame == VehicleFormationConfig::Frame::parent;
    const Eigen::Index link_size = reference_.link_size();  // set before its blocks are built
    for (int i = 2; i <= m; ++i) {
      const std::string n = std::to_string(i), point = "point" + n, vehicle = "vehicle" + n;
      b.add(point, TensegrityPoint(&reference_, i, link_size));
      b.add(vehicle, FollowerBlock(follower_, parent_frame, c_.safety.has_value(), environment_, i));
    }
    if (c_.safety) b.add("safety", SafetyBlock(*c_.safety, follower_, m, in_space(c_.formation)));
    for (int i = 2; i <= m; ++i) {
      const std::string n = std::to_string(i), point = "point" + n, vehicle = "vehicle" + n;
      const std::string parent = pose_of(i - 1);
      b.connect(parent, point + ".parent");
      b.connect(parent_frame ? parent : pose_of(1), point + ".frame");
      b.connect("UV" + n + ".state", point + ".link");
      b.connect(point + ".target", vehicle + ".target");
      if (c_.safety) {
        b.connect(vehicle + ".state", "safety.state" + n);
        b.connect(point + ".target", "safety.target" + n);
        b.connect("safety.command" + n, vehicle + ".command");
      }
    }
  }
  static std::string pose_of(int vehicle) {
    return vehicle == 1 ? "UV1.pose" : "vehicle" + std::to_string(vehicle) + ".pose";
  }

  /// The blocks follow the chain: a vehicle out of it coasts and its point stays; one in
  /// it has its point placed from its parent's pose (re-connected where the parent changed;
  /// a vehicle out of the chain reads UV1's, which it does not use).
  void follow_chain() {
    const auto& chain = reference_.chain();
    const bool parent_frame = c_.frame == VehicleFormationConfig::Frame::parent;
    std::vector<sim::Diagram::Connection> changes;
    for (int i = 2; i <= vehicles(); ++i) {
      const bool active = chain.active(i);
      vehicle_[std::size_t(i)]->set_active(active);
      point_[std::size_t(i)]->set_active(active);
      if (safety_) safety_->set_active(i, active);
      const int parent = active ? chain.parent(i) : 1;
      if (parent == wired_[std::size_t(i)]) continue;
      const std::string point = "point" + std::to_string(i);
      changes.push_back({pose_of(parent), point + ".parent"});
      if (parent_frame) changes.push_back({pose_of(parent), point + ".frame"});
      wired_[std::size_t(i)] = parent;
    }
    if (!changes.empty()) reference_.parts().reconnect(changes);
  }

  /// Every vehicle's pose at (t, x), from the derivatives (its rates), and the positions.
  struct Poses {
    std::vector<VehiclePose> poses;
    std::vector<Point3> positions;
  };
  Poses poses(double t, const double* x) const {
    double* dx = scratch_.data();
    derivatives(t, x, dx);
    Poses p;
    p.poses.resize(std::size_t(vehicles()) + 1);
    p.positions.resize(p.poses.size());
    p.poses[1] = reference_.leader().pose(x, dx);
    for (int i = 2; i <= vehicles(); ++i) {
      p.poses[std::size_t(i)] = follower_->pose(x + follower_offset(i), dx + follower_offset(i));
      p.positions[std::size_t(i)] = p.poses[std::size_t(i)].position;
    }
    return p;
  }
  /// Vehicle i's surroundings at time t (none in calm).
  Surroundings around(double t, int vehicle) const {
    return FollowerBlock::surroundings(environment_.get(), *follower_, t, vehicle);
  }
  /// The environment, if any.
  const Environment* environment() const { return environment_.get(); }
  /// Vehicle i's filtered acceleration at the last evaluation.
  const double* command(int vehicle) const {
    return reference_.parts().last_output(safety_index_, std::size_t(vehicle - 2));
  }

  /// No two vehicles start in contact: closer than the sum of their sizes.
  void check_clear_start(const std::vector<VehiclePose>& pose) const {
    std::vector<Point3> at;
    for (std::size_t i = 1; i < pose.size(); ++i) at.push_back(pose[i].position);
    const double reach = 2 * vehicle_radius();
    NeighbourGrid::Pair overlap;
    NeighbourGrid().pairs_within(at, reach, reference_.spatial(), [&](int i, int j, double d) {
      if (overlap.i < 0 || i < overlap.i || (i == overlap.i && j < overlap.j)) overlap = {i, j, d};
    });
    if (overlap.i >= 0)
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("vehicle formation: vehicles ", overlap.i + 1, " and ", overlap.j + 1, " start ",
                                      overlap.distance, " m apart, closer than their sizes allow (", reach,
                                      " m: two of radius ", vehicle_radius(),
                                      " m); start the links apart (initial_distance_m)"));
  }

  /// Every follower starts clear of every obstacle by the margin, and of every other by the
  /// separation (the barriers hold at the start, so they hold for ever).
  void check_safe_start(const std::vector<VehiclePose>& pose) const {
    const auto& c = safety_->filter().config();
    const bool spatial = reference_.spatial();
    for (int i = 2; i <= vehicles(); ++i) {
      const Point3 p = pose[std::size_t(i)].position;
      for (std::size_t k = 0; k < c.obstacles.size(); ++k)
        if (const double clear = c.obstacles[k].clearance(p, spatial); clear < c.margin)
          throw InputError(ErrorCode::invalid_argument,
                           detail::concat("vehicle formation: obstacle ", k + 1, " overlaps the start of vehicle ", i,
                                          " (clearance ", clear, " m, margin ", c.margin, " m)"));
      for (int j = i + 1; j <= vehicles(); ++j)
        if (const double dist = norm(p - pose[std::size_t(j)].position); dist < c.separation)
          throw InputError(ErrorCode::invalid_argument,
                           detail::concat("vehicle formation: vehicles ", i, " and ", j, " start ", dist,
                                          " m apart, within the separation ", c.separation,
                                          " m (start the links apart: initial_distance_m)"));
    }
  }

  VehicleFormationConfig c_;
  std::shared_ptr<const Follower> follower_;
  std::shared_ptr<const Environment> environment_;  ///< before reference_, whose diagram's blocks hold it
  Formation reference_;
  std::vector<FollowerBlock*> vehicle_;  ///< the blocks, owned by the formation's diagram, index 2..m
  std::vector<TensegrityPoint*> point_;
  SafetyBlock* safety_ = nullptr;
  std::vector<std::size_t> index_, point_index_;  ///< each follower's blocks in the diagram
  std::size_t safety_index_ = 0;
  std::vector<int> wired_;          ///< whose pose each point reads
  std::size_t reference_columns_ = 0, actuators_ = 0;  ///< output counts, not rebuilt per sample
  mutable std::vector<double> scratch_;  ///< the derivatives of the const evaluations
};

}  // namespace tfc
