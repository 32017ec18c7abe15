#pragma once
/// \file
/// Second-order consensus on the tensegrity formation's own task (issue 28's comparison):
/// the same virtual vehicle UV1 on its route, the same setpoints, disturbance and vehicle
/// losses (a tfc::FormationConfig), but each follower a point mass of the link's mass in
/// the plane, steered to its place in the chain's shape by a consensus law over a graph
/// instead of by a spring to one reference vehicle.
///  - The places: vehicle i sits at r_i = q_1 + l R(psi) c_i, with c_i the sum of the unit
///    vectors of the chain's links from UV1 to i (eq. 4.1 with every link at the filtered
///    setpoint l), R(psi) the rotation by UV1's heading.
///  - The graph: each vehicle with its `neighbours` nearest places (c_i, UV1 at the origin),
///    both ways; the followers next to UV1 read it (tfc::Graph::k_nearest).
///  - The law, on e_i = p_i - r_i: u_i = -sum_j a_ij (k_p (e_i - e_j) + k_d (s_i - s_j))
///    - b_i (k_p e_i + k_d s_i), b_i the weight of i's edge to UV1, s_i = v_i - r_i' the
///    velocity against the shape moving rigidly with UV1 (q_1' and the turn psi' at the
///    present l; not the setpoint's rate l', as a link's damper acts on d' alone). Every
///    vehicle reads UV1's pose and l (as every tensegrity link reads psi and l); UV1's
///    position cancels in the differences e_i - e_j, and only UV1's readers act on their
///    own e_i. No feed-forward of UV1's acceleration (the links have none). The force's norm is
///    bounded by `force_limit` (its direction kept; none by default, as the links).
///  - The disturbance: w(t) along the direction of vehicle i's link, as on its link.
///  - A lost vehicle stops where it is; the others drop their edges to it until it
///    re-joins (then its law resumes from where it stopped).
///  - With the formation's network (tfc/formation/network.hpp's channel), what a vehicle
///    reads of another (its error against its place, PlaceError) passes a sim::Channel of
///    its own sender (one broadcast per vehicle and clock tick, all clocks in phase), held;
///    UV1's pose is read as it is (the tensegrity links read psi so too).

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tfc/core/state_space.hpp"
#include "tfc/formation/formation_blocks.hpp"
#include "tfc/formation/formation_config.hpp"
#include "tfc/graph/consensus.hpp"
#include "tfc/graph/graph.hpp"
#include "tfc/sim/channel.hpp"
#include "tfc/sim/random.hpp"
#include "tfc/sim/simulation_options.hpp"

namespace tfc {

struct ChainConsensusConfig {
  FormationConfig formation;  ///< the task: UV1, setpoints, disturbance, events, the network; its theta the shape
  int neighbours = 3;         ///< k of the k-nearest graph on the places
  double kp = 1, kd = 2;      ///< the law's gains per unit edge weight [N/m], [N s/m]
  double force_limit = std::numeric_limits<double>::infinity();  ///< [N] on each force's norm
};

/// c_i for vehicles 1..m (c_1 = 0): the places at unit link length, in UV1's frame.
inline std::vector<Point3> chain_places(const FormationConfig& f) {
  std::vector<Point3> c{{0, 0, 0}};
  for (int i = 2; i <= f.vehicles; ++i) {
    const double theta = f.theta[std::size_t(i - 2)];
    c.push_back(c.back() + Point3{std::cos(theta), std::sin(theta), 0});
  }
  return c;
}

/// The graph over vehicles 1..m (UV1 is vertex 1).
inline Graph chain_consensus_graph(const ChainConsensusConfig& c) {
  return Graph::k_nearest(chain_places(c.formation), std::min(c.neighbours, c.formation.vehicles - 1));
}

namespace detail {
/// Who is lost now: a flag per vehicle (index 1..m), toggled at the events by the vehicles'
/// blocks and read by every law.
using LostFlags = std::shared_ptr<std::vector<char>>;

/// The place's offset from UV1 for c at heading psi and length l, and the offset's rate as
/// it turns with psi' (at l held: the damping does not act on the setpoint's rate).
inline void place_offset(const Point3& c, double psi, double psi_rate, double l, double* r, double* r_rate) {
  const double cs = std::cos(psi), sn = std::sin(psi);
  const double x = cs * c.x - sn * c.y, y = sn * c.x + cs * c.y;  // R(psi) c
  r[0] = l * x, r[1] = l * y;
  r_rate[0] = -l * psi_rate * y, r_rate[1] = l * psi_rate * x;
}
}  // namespace detail

/// Follower i: a point mass in the plane, states p and v; inputs "u" (its law's force),
/// "force" (the disturbance) and "frame" (UV1's pose, for its link's direction); output
/// "state" (p, v). Its failures and re-joins are its events; lost, it stops where it is.
class ConsensusVehicle final : public sim::Block {
 public:
  ConsensusVehicle(const ChainConsensusConfig& c, int vehicle, detail::LostFlags lost, const VehiclePose& start)
      : vehicle_(vehicle), mass_(c.formation.link_dynamics.m), theta_(c.formation.theta[std::size_t(vehicle - 2)]),
        lost_(std::move(lost)), start_(start) {
    for (const auto& e : c.formation.events)
      if (e.vehicle == vehicle) events_.push_back(e);
  }
  std::vector<sim::PortInfo> input_ports() const override { return {{"u", 2}, {"force", 1}, {"frame", pose_signal_size}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"state", 4}}; }
  bool feeds_through() const override { return false; }
  Eigen::Index state_size() const override { return 4; }
  void initial_state(double* x, double* /*xd*/) const override {
    const double x0[4] = {start_.position.x, start_.position.y, start_.velocity.x, start_.velocity.y};
    std::copy(x0, x0 + 4, x);
  }
  void output(const sim::BlockContext& c, double* y) const override { std::copy(c.x, c.x + 4, y); }
  void derivatives(const sim::BlockContext& c, double* dx) const override {
    if ((*lost_)[std::size_t(vehicle_)]) {
      std::fill(dx, dx + 4, 0.0);
      return;
    }
    const double w = c.u[1][0], psi = c.u[2][6];
    dx[0] = c.x[2], dx[1] = c.x[3];
    dx[2] = (c.u[0][0] + w * std::cos(theta_ + psi)) / mass_;
    dx[3] = (c.u[0][1] + w * std::sin(theta_ + psi)) / mass_;
  }
  double next_event(double t) const override {
    double next = sim::never;
    for (const auto& e : events_) next = sim::earlier_after(t, e.t, next);
    return next;
  }
  int on_event(const sim::BlockContext& c, double* x, double* /*xd*/) override {
    for (const auto& e : events_)
      if (sim::detail::close_in_time(e.t, c.t)) {
        (*lost_)[std::size_t(vehicle_)] = !e.rejoin;
        x[2] = x[3] = 0;  // lost: it stops; re-joining: from rest
      }
    return 1;
  }

 private:
  int vehicle_;
  double mass_, theta_;
  detail::LostFlags lost_;
  VehiclePose start_;
  std::vector<VehicleEvent> events_;
};

/// Follower i's error against its place: inputs "state" (its p, v), "frame" (UV1's pose)
/// and "spacing" (l); output "e": e_i = p_i - r_i and s_i = v_i - (q_1' and
/// the turn psi' of the offset at the present l). Computed on board: what a vehicle sends
/// the others is its error, so that a late message is a late error, not a late position
/// set against a frame that has moved on.
class PlaceError final : public sim::Block {
 public:
  explicit PlaceError(const Point3& place) : place_(place) {}
  std::vector<sim::PortInfo> input_ports() const override { return {{"state", 4}, {"frame", pose_signal_size}, {"spacing", 1}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"e", 4}}; }
  void output(const sim::BlockContext& c, double* e) const override {
    const double *x = c.u[0], *frame = c.u[1];
    double r[2], r_rate[2];
    detail::place_offset(place_, frame[6], frame[7], c.u[2][0], r, r_rate);
    for (int k = 0; k < 2; ++k) {
      e[k] = x[k] - frame[k] - r[k];
      e[2 + k] = x[2 + k] - frame[3 + k] - r_rate[k];
    }
  }

 private:
  Point3 place_;
};

/// Follower i's law: inputs "self" (its e_i, s_i) and "from<j>" (each j it reads: e_j,
/// s_j; PlaceError); output "u" (its force).
class ChainConsensusLaw final : public sim::Block {
 public:
  ChainConsensusLaw(const ChainConsensusConfig& c, const Graph& g, int vehicle, detail::LostFlags lost)
      : vehicle_(vehicle), kp_(c.kp), kd_(c.kd), limit_(c.force_limit), lost_(std::move(lost)) {
    for (const auto& r : g.reads(vehicle)) {
      if (r.vehicle == 1) leader_gain_ += r.weight;
      else reads_.push_back(r);
    }
  }
  /// Whom it reads among the followers (UV1, through its own error, is not among them).
  const std::vector<Graph::Read>& reads() const { return reads_; }
  std::vector<sim::PortInfo> input_ports() const override {
    std::vector<sim::PortInfo> p{{"self", 4}};
    for (const auto& r : reads_) p.push_back({"from" + std::to_string(r.vehicle), 4});
    return p;
  }
  std::vector<sim::PortInfo> output_ports() const override { return {{"u", 2}}; }
  void output(const sim::BlockContext& c, double* y) const override {
    y[0] = y[1] = 0;
    if ((*lost_)[std::size_t(vehicle_)]) return;
    const double* e = c.u[0];
    for (int k = 0; k < 2; ++k) y[k] -= leader_gain_ * (kp_ * e[k] + kd_ * e[2 + k]);
    for (std::size_t j = 0; j < reads_.size(); ++j) {
      if ((*lost_)[std::size_t(reads_[j].vehicle)]) continue;
      const double* ej = c.u[j + 1];
      for (int k = 0; k < 2; ++k) y[k] -= reads_[j].weight * (kp_ * (e[k] - ej[k]) + kd_ * (e[2 + k] - ej[2 + k]));
    }
    detail::bound_norm(y, 2, limit_);
  }

 private:
  int vehicle_;
  double kp_, kd_, limit_;
  detail::LostFlags lost_;
  double leader_gain_ = 0;  ///< b_i
  std::vector<Graph::Read> reads_;
};

/// What the others read of one vehicle through the network: a signal of 4 (its error)
/// offered to a sim::Channel at every clock tick, the newest delivered held (its discrete
/// states; before the first, `start`).
class BroadcastHold final : public sim::Block {
 public:
  BroadcastHold(const sim::ChannelConfig& channel, std::uint64_t seed, std::vector<double> start)
      : channel_(channel), random_(seed), start_(std::move(start)) {}
  std::vector<sim::PortInfo> input_ports() const override { return {{"u", 4}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"y", 4}}; }
  bool feeds_through() const override { return false; }
  Eigen::Index discrete_size() const override { return 4; }
  double period() const override { return channel_.config().period; }
  void initial_state(double* /*x*/, double* xd) const override { std::copy(start_.begin(), start_.end(), xd); }
  void output(const sim::BlockContext& c, double* y) const override { std::copy(c.xd, c.xd + 4, y); }
  void sample(const sim::BlockContext& c, double* xd) override {
    if (!ticks_at(c.t)) return;
    channel_.send(c.t, std::vector<double>(c.u[0], c.u[0] + 4), random_);
    deliver(c.t, xd);
  }
  double next_event(double /*t*/) const override { return channel_.next_delivery(); }
  int on_event(const sim::BlockContext& c, double* /*x*/, double* xd) override {
    deliver(c.t, xd);
    return 0;
  }
  const sim::Channel<std::vector<double>>& channel() const { return channel_; }

 private:
  void deliver(double t, double* xd) {
    if (channel_.receive(t)) std::copy(channel_.held()->value.begin(), channel_.held()->value.end(), xd);
  }
  sim::Channel<std::vector<double>> channel_;
  sim::Random random_;
  std::vector<double> start_;
};

/// The consensus formation as a diagram: "UV1" (tfc::LeaderBlock), "setpoint" and
/// "disturbance" (the formation's sources), "spacing" (the setpoint's first-order filter,
/// l, from the formation's initial distance), and per follower i "UV<i>"
/// (ConsensusVehicle), "place<i>" (PlaceError), "law<i>" (ChainConsensusLaw) and, with a
/// network, "net<i>" (BroadcastHold of its error). Exported: "uv1" (UV1's pose),
/// "spacing", "uv<i>" (p, v) and "u<i>".
inline sim::Diagram chain_consensus_diagram(const ChainConsensusConfig& c, const Graph& g) {
  const auto& f = c.formation;
  check_formation(f);
  if (in_space(f))
    throw InputError(ErrorCode::invalid_argument, "chain consensus: the formation must lie in the plane (no aircraft, no phi)");
  if (!(c.force_limit > 0))
    throw InputError(ErrorCode::invalid_argument, detail::concat("chain consensus: the force limit must be > 0, not ", c.force_limit));
  if (!(c.kp > 0 && c.kd > 0))
    throw InputError(ErrorCode::invalid_argument, detail::concat("chain consensus: k_p and k_d must be > 0, not ", c.kp, " and ", c.kd));
  auto lost = std::make_shared<std::vector<char>>(std::size_t(f.vehicles) + 1, 0);
  VehiclePose start;  // UV1's at the start
  {
    VirtualVehicle uv1(f.leader);
    double x[VirtualVehicle::states], dx[VirtualVehicle::states];
    uv1.initial_state(x);
    uv1.derivatives(x, dx);
    start = uv1.pose(x, dx);
  }
  const auto places = chain_places(f);
  sim::DiagramBuilder b;
  b.add("UV1", LeaderBlock(f.leader, true));
  b.add("setpoint", sim::SignalSource(f.setpoints));
  b.add("disturbance", sim::SignalSource(f.disturbance ? f.disturbance : std::make_shared<sim::Constant>(0.0)));
  {
    const double tau = f.setpoint_time_constant;
    StateSpace<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> filter(
        Eigen::MatrixXd::Constant(1, 1, -1 / tau), Eigen::MatrixXd::Constant(1, 1, 1 / tau),
        Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Zero(1, 1));
    filter.x0(0) = f.initial_distance;
    b.add("spacing", std::move(filter));
  }
  b.connect("setpoint.y", "spacing.u");
  b.export_output("UV1.pose", "uv1");
  b.export_output("spacing.y", "spacing");
  for (int i = 2; i <= f.vehicles; ++i) {
    const std::string id = std::to_string(i);
    VehiclePose p = start;  // at its place at the initial distance, moving with UV1
    double r[2], r_rate[2];
    detail::place_offset(places[std::size_t(i - 1)], start.heading, start.heading_rate, f.initial_distance, r, r_rate);
    p.position.x += r[0], p.position.y += r[1], p.velocity.x += r_rate[0], p.velocity.y += r_rate[1];
    b.add("UV" + id, ConsensusVehicle(c, i, lost, p));
    b.add("place" + id, PlaceError(places[std::size_t(i - 1)]));
    b.add("law" + id, ChainConsensusLaw(c, g, i, lost));
    if (f.network)  // it sends its error, zero at its place
      b.add("net" + id, BroadcastHold(f.network->channel, f.network->seed + std::uint64_t(i), {0.0, 0.0, 0.0, 0.0}));
  }
  for (int i = 2; i <= f.vehicles; ++i) {
    const std::string id = std::to_string(i), uv = "UV" + id, law = "law" + id, place = "place" + id;
    b.connect(uv + ".state", place + ".state");
    b.connect("UV1.pose", place + ".frame");
    b.connect("spacing.y", place + ".spacing");
    if (f.network) b.connect(place + ".e", "net" + id + ".u");
    b.connect(place + ".e", law + ".self");
    for (const auto& r : g.reads(i))
      if (r.vehicle != 1)
        b.connect((f.network ? "net" : "place") + std::to_string(r.vehicle) + (f.network ? ".y" : ".e"),
                  law + ".from" + std::to_string(r.vehicle));
    b.connect(law + ".u", uv + ".u");
    b.connect("disturbance.y", uv + ".force");
    b.connect("UV1.pose", uv + ".frame");
    b.export_output(uv + ".state", "uv" + id);
    b.export_output(law + ".u", "u" + id);
  }
  return b.build();
}

}  // namespace tfc
