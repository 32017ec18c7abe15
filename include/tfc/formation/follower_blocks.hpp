#pragma once
/// \file
/// The chapter 6 followers as blocks (tfc/sim/block.hpp), which tfc::VehicleFormation adds
/// to its formation's diagram (tfc/formation/formation.hpp):
///  - "point<i>", vehicle i's tensegrity point: eq. 4.1's end of its link ("link", the
///    link's states) from its parent's pose ("parent") in a frame ("frame": UV1's or the
///    parent's), with its velocity;
///  - "vehicle<i>", the follower itself: its states, tracking its point ("target"), or
///    under a safety filter moved by its filtered acceleration ("command"); its pose out;
///  - "safety", the safety filter, where there is one: every follower's command filtered
///    against the obstacles and every other follower.
/// Poses are signals of tfc::pose_signal_size values (tfc::write_pose), targets of six
/// (position, velocity). The connections follow the chain: a follower re-hung on another
/// vehicle is re-connected (sim::Diagram::reconnect), so the diagram's dependencies are the
/// Jacobian's pattern at every instant.

#include <algorithm>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "tfc/formation/follower.hpp"
#include "tfc/formation/formation.hpp"
#include "tfc/guidance/safety_filter.hpp"
#include "tfc/models/environment.hpp"
#include "tfc/sim/block.hpp"

namespace tfc {

constexpr int target_signal_size = 6;  ///< a TrackingTarget: position, velocity
inline void write_target(const TrackingTarget& p, double* y) {
  const double v[target_signal_size] = {p.position.x, p.position.y, p.position.z, p.velocity.x, p.velocity.y, p.velocity.z};
  std::copy(v, v + target_signal_size, y);
}
inline TrackingTarget read_target(const double* y) { return {{y[0], y[1], y[2]}, {y[3], y[4], y[5]}, {}}; }

/// Vehicle i's tensegrity point: inputs "parent", "frame" (poses), "link" (its link's
/// states); output "target". Its link's orientation is the formation's chain's (re-based
/// when the link is re-hung).
class TensegrityPoint final : public sim::Block {
 public:
  /// `formation`: the formation whose diagram the block is in (its chain read at evaluation).
  TensegrityPoint(const Formation* formation, int vehicle, Eigen::Index link_size)
      : formation_(formation), vehicle_(vehicle), link_size_(link_size) {}

  std::vector<sim::PortInfo> input_ports() const override {
    return {{"parent", pose_signal_size}, {"frame", pose_signal_size}, {"link", link_size_}};
  }
  std::vector<sim::PortInfo> output_ports() const override { return {{"target", target_signal_size}}; }
  void output(const sim::BlockContext& c, double* y) const override {
    if (active_) {
      const auto shape = formation_->chain().geometry().shape(vehicle_, c.t, c.u[2]);
      write_target(link_target(read_pose(c.u[0]), read_pose(c.u[1]), shape), last_);
    }
    std::copy(last_, last_ + target_signal_size, y);
  }
  /// Whether its vehicle is in the chain; out of it, the point stays where it was last.
  void set_active(bool active) { active_ = active; }
  /// A new run: no point yet (a visitor's is the origin until it joins).
  void restart() {
    active_ = true;
    std::fill(last_, last_ + target_signal_size, 0.0);
  }

 private:
  const Formation* formation_;
  int vehicle_;
  Eigen::Index link_size_;
  bool active_ = true;
  mutable double last_[target_signal_size] = {};  ///< the point at the last evaluation in the chain
};

/// A follower vehicle: its states (Follower::states); input "target" and, under a safety
/// filter, "command" (its filtered acceleration, 3 values); output "pose" and, under a
/// filter, "state" (its states, which the filter reads). It feeds its pose through from its
/// inputs only where its model's pose needs its command (Follower::pose_from_states false:
/// a point mass's turn rates) and a link reads the rates (a follower in its parent's
/// frame); otherwise the pose is its states' alone, a point mass's rates not a number
/// (no block reads them). A vehicle out of the chain coasts. In an environment, its
/// surroundings at the time (the current and the waves' drift, or the wind vehicle i
/// meets) move it: a source of time alone, so it adds no input and no dependence.
class FollowerBlock final : public sim::Block {
 public:
  FollowerBlock(std::shared_ptr<const Follower> follower, bool rates_read, bool filtered,
                std::shared_ptr<const Environment> environment = nullptr, int vehicle = 0)
      : follower_(std::move(follower)),
        through_(rates_read && !follower_->pose_from_states()),
        filtered_(filtered),
        environment_(std::move(environment)),
        vehicle_(vehicle),
        dx_(std::size_t(follower_->states())) {}

  /// The vehicle's surroundings at time t.
  Surroundings around(double t) const { return surroundings(environment_.get(), *follower_, t, vehicle_); }
  static Surroundings surroundings(const Environment* e, const Follower& f, double t, int vehicle) {
    if (!e) return {};
    switch (f.medium()) {
      case Medium::water: return {e->current(t), e->wave_drift(t, vehicle)};
      case Medium::air: return {e->wind(t, vehicle), {}};
      case Medium::ground: break;
    }
    return {};
  }

  const Follower& follower() const { return *follower_; }
  /// Whether the vehicle is in the chain (the formation's chain says).
  void set_active(bool active) { active_ = active; }
  bool active() const { return active_; }

  std::vector<sim::PortInfo> input_ports() const override {
    if (filtered_) return {{"target", target_signal_size}, {"command", 3}};
    return {{"target", target_signal_size}};
  }
  std::vector<sim::PortInfo> output_ports() const override {
    if (filtered_) return {{"pose", pose_signal_size}, {"state", state_size()}};
    return {{"pose", pose_signal_size}};
  }
  bool feeds_through() const override { return through_; }
  Eigen::Index state_size() const override { return follower_->states(); }

  void output(const sim::BlockContext& c, double* y) const override {
    if (through_) {
      derivatives(c, dx_.data());
    } else {
      // The rates of the positions (and, for such a model, of the heading) are its states'
      // under any command: those of coasting.
      follower_->coast(around(c.t), c.x, dx_.data());
    }
    auto pose = follower_->pose(c.x, dx_.data());
    if (!through_ && !follower_->pose_from_states())
      pose.heading_rate = pose.flight_path_rate = std::numeric_limits<double>::quiet_NaN();
    write_pose(pose, y);
    if (filtered_) std::copy(c.x, c.x + state_size(), y + pose_signal_size);
  }
  void derivatives(const sim::BlockContext& c, double* dx) const override {
    if (!active_) {
      follower_->coast(around(c.t), c.x, dx);
    } else if (filtered_) {
      follower_->derivatives_under({c.u[1][0], c.u[1][1], c.u[1][2]}, c.x, dx);
    } else {
      auto target = read_target(c.u[0]);
      target.around = around(c.t);
      follower_->derivatives(target, c.x, dx);
    }
  }

 private:
  std::shared_ptr<const Follower> follower_;
  bool through_, filtered_;
  std::shared_ptr<const Environment> environment_;
  int vehicle_;
  bool active_ = true;
  mutable std::vector<double> dx_;  ///< scratch of output() (one engine thread per system)
};

/// The safety filter on every follower (vehicles 2..m, commanded by an acceleration): inputs
/// "state<i>" (vehicle i's states) and "target<i>" (its point); outputs "command<i>" (its
/// filtered acceleration) and "report": per follower whether the filter changed the
/// command, how many barriers were active, and the slack [m/s^2].
class SafetyBlock final : public sim::Block {
 public:
  SafetyBlock(SafetyFilterConfig config, std::shared_ptr<const Follower> follower, int vehicles, bool spatial)
      : filter_(std::move(config)),
        follower_(std::move(follower)),
        vehicles_(vehicles),
        spatial_(spatial),
        active_(std::size_t(vehicles) + 1, true),
        zeros_(std::size_t(follower_->states()), 0.0) {}

  const SafetyFilter& filter() const { return filter_; }
  void set_active(int vehicle, bool active) { active_[std::size_t(vehicle)] = active; }

  std::vector<sim::PortInfo> input_ports() const override {
    std::vector<sim::PortInfo> p;
    for (int i = 2; i <= vehicles_; ++i) {
      p.push_back({"state" + std::to_string(i), follower_->states()});
      p.push_back({"target" + std::to_string(i), target_signal_size});
    }
    return p;
  }
  std::vector<sim::PortInfo> output_ports() const override {
    std::vector<sim::PortInfo> p;
    for (int i = 2; i <= vehicles_; ++i) p.push_back({"command" + std::to_string(i), 3});
    p.push_back({"report", 3 * (vehicles_ - 1)});
    return p;
  }
  void output(const sim::BlockContext& c, double* y) const override {
    const auto state = [&](int i) { return c.u[std::size_t(2 * (i - 2))]; };
    std::vector<Neighbour> all;
    for (int j = 2; j <= vehicles_; ++j) {  // where every vehicle is, for the others' barriers
      const auto p = follower_->pose(state(j), zeros_.data());
      all.push_back({p.position, p.velocity, active_[std::size_t(j)]});
    }
    double* report = y + 3 * (vehicles_ - 1);
    std::fill(y, y + 6 * (vehicles_ - 1), 0.0);
    for (int i = 2; i <= vehicles_; ++i) {
      if (!active_[std::size_t(i)]) continue;  // coasting: no command
      const auto& self = all[std::size_t(i - 2)];
      std::vector<Neighbour> others;
      for (int j = 2; j <= vehicles_; ++j)
        if (j != i) others.push_back(all[std::size_t(j - 2)]);
      const auto r = filter_.filter(self.position, self.velocity,
                                    follower_->tracking_acceleration(read_target(c.u[std::size_t(2 * (i - 2) + 1)]), state(i)),
                                    follower_->acceleration_limit(), others, spatial_);
      double* a = y + 3 * (i - 2);
      a[0] = r.acceleration.x, a[1] = r.acceleration.y, a[2] = r.acceleration.z;
      double* out = report + 3 * (i - 2);
      out[0] = r.modified ? 1.0 : 0.0;
      out[1] = r.active;
      out[2] = r.slack;
    }
  }

 private:
  SafetyFilter filter_;
  std::shared_ptr<const Follower> follower_;
  int vehicles_;
  bool spatial_;
  std::vector<bool> active_;
  std::vector<double> zeros_;
};

}  // namespace tfc
