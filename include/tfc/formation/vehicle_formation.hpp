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
/// the actual positions, as it re-forms on eq. 4.1's in the kinematic formation. States: the
/// formation's, then each follower's (vehicles 2..m).

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include "tfc/formation/follower.hpp"
#include "tfc/formation/formation.hpp"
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
};

class VehicleFormation final : public sim::HybridSystem {
 public:
  explicit VehicleFormation(VehicleFormationConfig config)
      : c_(std::move(config)), reference_(c_.formation), follower_(c_.follower) {
    if (!follower_) throw InputError(ErrorCode::invalid_argument, "vehicle formation: no follower model");
    if (c_.safety) {
      if (!follower_->commands_acceleration())
        throw InputError(ErrorCode::invalid_argument,
                         "vehicle formation: the safety filter needs followers commanded by an acceleration "
                         "('point_mass'), not '" + follower_->model() + "'");
      filter_.emplace(*c_.safety);
    }
    for (const auto& e : c_.formation.events)
      if (sim::same_instant(e.t, 0.0))
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("vehicle formation: vehicle ", e.vehicle,
                                        "'s event at t = 0: a follower that is a vehicle starts in the chain"));
    // Fail and re-join re-hang links on where the vehicles are.
    reference_.use_positions([this](double t, const double* x) {
      derivatives(t, x, scratch_.data());
      std::vector<Point3> q(poses_.size());
      for (std::size_t i = 1; i < q.size(); ++i) q[i] = poses_[i].position;
      return q;
    });
    base_ = reference_.state_size();
    n_ = std::size_t(follower_->states());
    const auto m = std::size_t(vehicles()) + 1;
    poses_.resize(m);
    targets_.resize(m);
    filtered_.resize(m);
    scratch_.resize(state_size());
    reference_columns_ = reference_.output_names().size();
    actuators_ = follower_->actuator_names().size();
  }

  VehicleFormation(const VehicleFormation&) = delete;  // the formation holds a callback into this
  VehicleFormation& operator=(const VehicleFormation&) = delete;

  int vehicles() const { return c_.formation.vehicles; }
  const Formation& reference() const { return reference_; }
  const Follower& follower() const { return *follower_; }
  const VehicleFormationConfig& config() const { return c_; }
  /// Where follower i's states (2..m) start in the state vector.
  std::size_t follower_offset(int vehicle) const { return base_ + n_ * std::size_t(vehicle - 2); }

  std::size_t state_size() const override { return base_ + n_ * std::size_t(vehicles() - 1); }

  /// Each follower starts at its tensegrity point, moving with it; a visitor where it is
  /// given, with its velocity.
  void initial_state(double* x) override {
    reference_.initial_state(x);
    double* dx = scratch_.data();
    reference_.derivatives(0.0, x, dx);
    poses_[1] = reference_.leader().pose(x, dx);
    for (int i : reference_.chain().order()) {
      auto target = reference_.chain().active(i) ? target_of(i, 0.0, x) : TrackingTarget{};
      for (const auto& v : c_.formation.visitors)
        if (v.vehicle == i) target = {v.position, v.velocity};
      VehiclePose start = frame_of(i);
      start.position = target.position;
      start.velocity = target.velocity;
      if (std::hypot(target.velocity.x, target.velocity.y) > 0) start.heading = std::atan2(target.velocity.y, target.velocity.x);
      double* xi = x + follower_offset(i);
      follower_->initial_state(start, xi);
      follower_->derivatives(target, xi, dx + follower_offset(i));
      poses_[std::size_t(i)] = follower_->pose(xi, dx + follower_offset(i));
    }
    if (filter_) check_safe_start();
  }

  /// The safety filter (none without one).
  const SafetyFilter* safety_filter() const { return filter_ ? &*filter_ : nullptr; }

  void derivatives(double t, const double* x, double* dx) const override {
    reference_.derivatives(t, x, dx);
    track(t, x, dx);
  }

  /// Groups: the virtual vehicle, each link, each follower. A follower depends on its own
  /// states, its link's, its parent's and the virtual vehicle's, where its parent's pose is
  /// a function of the parent's states (Follower::pose_from_states); unknown otherwise,
  /// and with a safety filter (every follower sees every other).
  sim::JacobianPattern jacobian_pattern() const override {
    if (filter_ || !follower_->pose_from_states()) return {};
    const int m = vehicles();
    sim::JacobianPattern p;
    p.offsets.push_back(0);
    p.offsets.push_back(int(reference_.link_offset(2)));
    for (int i = 2; i <= m; ++i) p.offsets.push_back(int(reference_.link_offset(i + 1)));
    for (int i = 2; i <= m; ++i) p.offsets.push_back(int(follower_offset(i + 1)));
    const auto follower_group = [m](int vehicle) { return m + vehicle - 2; };
    p.depends.assign(std::size_t(2 * m - 1), {});
    for (int i = 2; i <= m; ++i) {
      auto& d = p.depends[std::size_t(follower_group(i))];
      d = {0, i - 1};
      // Before the start, the chain as configured (each on the one before); a superset
      // would do as well: the pattern is asked again at every Jacobian.
      if (const int parent = reference_.chain().started() ? reference_.chain().parent(i) : i - 1; parent >= 2)
        d.push_back(follower_group(parent));
    }
    return p;
  }

  // The formation's events: the waypoints, the relays' switches, the scheduled steps.
  int root_count() const override { return reference_.root_count(); }
  void roots(double t, const double* x, double* g) const override { reference_.roots(t, x, g); }
  std::vector<int> root_directions() const override { return reference_.root_directions(); }
  int on_roots(double t, double* x, const int* crossed) override { return reference_.on_roots(t, x, crossed); }
  double next_scheduled(double t) const override { return reference_.next_scheduled(t); }
  int on_scheduled(double t, double* x) override { return reference_.on_scheduled(t, x); }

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
    if (filter_)  // the safety filter: clearances, and what it did
      for (int i = 2; i <= vehicles(); ++i)
        for (const char* s : {"_clearance_m", "_separation_m", "_filtered", "_barriers", "_slack_m_s2"})
          names.push_back("uv" + std::to_string(i) + s);
    return names;
  }
  void outputs(double t, const double* x, double* out) const override {
    double* dx = scratch_.data();
    derivatives(t, x, dx);
    reference_.outputs(t, x, out);
    const std::size_t columns = reference_columns_, m = std::size_t(vehicles());
    for (std::size_t i = 2; i <= m; ++i) {  // uv<i>_x_m, uv<i>_y_m lead the formation's columns
      out[2 * (i - 1)] = poses_[i].position.x;
      out[2 * (i - 1) + 1] = poses_[i].position.y;
      if (reference_.spatial()) out[columns - 1 - m + (i - 1)] = poses_[i].position.z;  // uv<i>_z_m, before gamma_deg
    }
    out += columns;
    for (int i = 2; i <= vehicles(); ++i) {
      const auto& target = targets_[std::size_t(i)];
      const auto& pose = poses_[std::size_t(i)];
      const double* xi = x + follower_offset(i);
      const bool active = reference_.chain().active(i);
      *out++ = target.position.x;
      *out++ = target.position.y;
      *out++ = norm(pose.velocity);
      *out++ = active ? norm(target.position - pose.position) : 0.0;
      *out++ = active ? (follower_->saturated(target, xi) ? 1.0 : 0.0) : 0.0;
      if (reference_.spatial()) *out++ = target.position.z;
      if (active && filter_)
        follower_->actuators_under(filtered_[std::size_t(i)].acceleration, xi, out);
      else if (active)
        follower_->actuators(target, xi, out);
      else  // coasting
        std::fill(out, out + actuators_, 0.0);
      out += actuators_;
    }
    for (int i = 2; i <= vehicles(); ++i) {  // the angle between the actual and the designed direction
      const Point3 r = poses_[std::size_t(i)].position - poses_[std::size_t(reference_.chain().parent(i))].position;
      const VehiclePose& frame = frame_of(i);
      const Point3 u = link_direction(reference_.chain().geometry().theta(i, t), reference_.chain().geometry().phi(i, t), frame.heading, frame.flight_path);
      const double d = norm(r), along = d > 0 ? (r.x * u.x + r.y * u.y + r.z * u.z) / d : 1.0;
      *out++ = d;
      *out++ = rad2deg(std::acos(std::clamp(along, -1.0, 1.0)));
    }
    if (filter_)
      for (int i = 2; i <= vehicles(); ++i) {
        const Point3 p = poses_[std::size_t(i)].position;
        double nearest = std::numeric_limits<double>::infinity();
        for (int j = 2; j <= vehicles(); ++j)
          if (j != i) nearest = std::min(nearest, norm(p - poses_[std::size_t(j)].position));
        const auto& r = filtered_[std::size_t(i)];
        const bool active = reference_.chain().active(i);
        *out++ = filter_->clearance(p, reference_.spatial());
        *out++ = nearest;
        *out++ = active && r.modified ? 1.0 : 0.0;
        *out++ = active ? r.active : 0.0;
        *out++ = active ? r.slack : 0.0;
      }
  }

 private:
  /// The frame vehicle i's link is placed in (poses_ of its parent filled).
  const VehiclePose& frame_of(int vehicle) const {
    return c_.frame == VehicleFormationConfig::Frame::leader ? poses_[1]
                                                              : poses_[std::size_t(reference_.chain().parent(vehicle))];
  }
  TrackingTarget target_of(int vehicle, double t, const double* x) const {
    const auto shape = reference_.chain().geometry().shape(vehicle, t, x + reference_.link_offset(vehicle));
    return link_target(poses_[std::size_t(reference_.chain().parent(vehicle))], frame_of(vehicle), shape);
  }
  /// The followers in chain order (every parent before its followers): each one's target
  /// from its parent's pose, its derivatives, its own pose.
  void track(double t, const double* x, double* dx) const {
    poses_[1] = reference_.leader().pose(x, dx);
    if (filter_)  // where every vehicle is, for the others' barriers
      for (int i = 2; i <= vehicles(); ++i) poses_[std::size_t(i)] = follower_->pose(x + follower_offset(i), zeros());
    for (int i : reference_.chain().order()) {
      auto& target = targets_[std::size_t(i)];
      const double* xi = x + follower_offset(i);
      double* dxi = dx + follower_offset(i);
      if (reference_.chain().active(i)) {
        target = target_of(i, t, x);
        if (filter_) {
          auto& r = filtered_[std::size_t(i)];
          r = filter_->filter(poses_[std::size_t(i)].position, poses_[std::size_t(i)].velocity,
                              follower_->tracking_acceleration(target, xi), follower_->acceleration_limit(),
                              neighbours_of(i), reference_.spatial());
          follower_->derivatives_under(r.acceleration, xi, dxi);
        } else {
          follower_->derivatives(target, xi, dxi);
        }
      } else {  // failed: no commands
        follower_->coast(xi, dxi);
      }
      poses_[std::size_t(i)] = follower_->pose(xi, dxi);
    }
  }

  /// Every other follower, as vehicle i's filter sees it (from poses_).
  std::vector<Neighbour> neighbours_of(int vehicle) const {
    std::vector<Neighbour> out;
    for (int j = 2; j <= vehicles(); ++j)
      if (j != vehicle) out.push_back({poses_[std::size_t(j)].position, poses_[std::size_t(j)].velocity, reference_.chain().active(j)});
    return out;
  }
  const double* zeros() const {
    zeros_.assign(std::size_t(n_), 0.0);
    return zeros_.data();
  }
  /// Every follower starts clear of every obstacle by the margin, and of every other by the
  /// separation (the barriers hold at the start, so they hold for ever).
  void check_safe_start() const {
    const auto& c = filter_->config();
    for (int i = 2; i <= vehicles(); ++i) {
      const Point3 p = poses_[std::size_t(i)].position;
      for (std::size_t k = 0; k < c.obstacles.size(); ++k)
        if (const double clear = c.obstacles[k].clearance(p, reference_.spatial()); clear < c.margin)
          throw InputError(ErrorCode::invalid_argument,
                           detail::concat("vehicle formation: obstacle ", k + 1, " overlaps the start of vehicle ", i,
                                          " (clearance ", clear, " m, margin ", c.margin, " m)"));
      for (int j = i + 1; j <= vehicles(); ++j)
        if (const double d = norm(p - poses_[std::size_t(j)].position); d < c.separation)
          throw InputError(ErrorCode::invalid_argument,
                           detail::concat("vehicle formation: vehicles ", i, " and ", j, " start ", d,
                                          " m apart, within the separation ", c.separation,
                                          " m (start the links apart: initial_distance_m)"));
    }
  }

  VehicleFormationConfig c_;
  Formation reference_;
  std::shared_ptr<const Follower> follower_;
  std::size_t base_ = 0, n_ = 0;
  std::size_t reference_columns_ = 0, actuators_ = 0;  ///< output counts, not rebuilt per sample
  // Scratch of the const evaluations (one engine thread per system).
  mutable std::vector<VehiclePose> poses_;
  mutable std::vector<TrackingTarget> targets_;
  mutable std::vector<double> scratch_;
  std::optional<SafetyFilter> filter_;
  mutable std::vector<FilterResult> filtered_;  ///< each follower's filter at the last evaluation
  mutable std::vector<double> zeros_;
};

}  // namespace tfc
