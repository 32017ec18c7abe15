#pragma once
/// \file
/// Consensus formation laws over a graph (tfc/graph/graph.hpp; Ren & Beard, Olfati-Saber)
/// as blocks on the vehicles' own models, composed into a diagram: per vehicle i a vehicle
/// block "UV<i>" and a law block "law<i>" that reads the vehicle and every vehicle i reads.
///  - first order, on a kinematic vehicle p' = u:
///      u_i = -sum_j a_ij ((p_i - p_j) - (delta_i - delta_j));
///  - second order, on a double integrator p'' = u (states p, v):
///      u_i = -sum_j a_ij (k_p ((p_i - p_j) - (delta_i - delta_j)) + k_d (v_i - v_j)).
/// delta_i is vehicle i's place in the shape; the formation settles at the shape, moved as a
/// whole to where the vehicles' average (first order) or the average and its drift
/// (second order) take it. Both laws are linear, so the diagram is (the exact engine runs
/// it). What the Laplacian's spectrum predicts: first-order disagreement decays at the rate
/// lambda_2; the second-order law's closed loop on the Laplacian mode of eigenvalue lambda
/// is s^2 + k_d lambda s + k_p lambda, so its rate is the least -Re s over the modes
/// (consensus_rate); with one uniform delay tau on what the laws read, first-order consensus
/// is stable exactly while tau < pi / (2 lambda_max) (GraphAnalysis::delay_margin).

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "tfc/core/state_space.hpp"
#include "tfc/graph/graph.hpp"
#include "tfc/sim/block.hpp"
#include "tfc/sim/diagram.hpp"
#include "tfc/sim/sampled_delay.hpp"

namespace tfc {

struct ConsensusConfig {
  enum class Order { first, second } order = Order::first;
  int dimensions = 2;              ///< the plane (2) or space (3)
  double kp = 1, kd = 1;           ///< the second-order law's gains (> 0)
  std::vector<Point3> shape;       ///< delta_i, vehicle by vehicle (empty: all at one point)
  std::vector<Point3> positions;   ///< where each vehicle starts
  std::vector<Point3> velocities;  ///< second order: how each starts moving (empty: at rest)
  /// One uniform delay tau [s] on what every law reads, its own states too (0: none):
  /// u_i(t) from the states at t - tau, through a sampled delay (tfc/sim/sampled_delay.hpp)
  /// of `delay_samples` periods of tau / (delay_samples + 1/2), which realises tau on
  /// average (within half a period either way); before the start, the states at it.
  double delay = 0;
  int delay_samples = 100;
  /// Whether the delay is on the vehicles' own states too (sensing and actuation, the
  /// uniform delay of the bound) or only on what they read of the others (the network's):
  /// then first-order consensus on an undirected graph holds whatever the delay (Moreau
  /// 2004; Bliman & Ferrari-Trecate 2008).
  bool delay_own_states = true;
  /// A leader moving at a constant velocity (block "leader", its position exported as
  /// "leader"), read by the vehicles `readers` with the weight `gain`: each reader drives
  /// its place in the shape toward the leader's position (first order: plus the leader's
  /// velocity fed forward; second order: and its velocity toward the leader's). None: the
  /// formation settles where the vehicles' average takes it.
  struct Leader {
    Point3 position, velocity;
    std::vector<int> readers;
    double gain = 1;
  };
  std::optional<Leader> leader;
  /// The bound on every command's norm, as the chapter 6 point masses bound their thrust
  /// (tfc/models/point_mass.hpp): a command past it is scaled back to it, keeping its
  /// direction; first order a top speed [m/s], second order an acceleration [m/s^2]. The
  /// law is then not linear (CVODE runs it). Infinite: none.
  double command_limit = std::numeric_limits<double>::infinity();
};

namespace detail {
/// A command y of d values past `limit` in norm scaled back to it, its direction kept.
inline void bound_norm(double* y, int d, double limit) {
  if (!std::isfinite(limit)) return;
  double norm = 0;
  for (int k = 0; k < d; ++k) norm += y[k] * y[k];
  norm = std::sqrt(norm);
  if (norm > limit)
    for (int k = 0; k < d; ++k) y[k] *= limit / norm;
}
}  // namespace detail

/// Vehicle i's law: inputs "self" (its states: p, or p and v), "from<j>" for every j it
/// reads (their states) and, for a reader of the leader, "leader" (the leader's p and v);
/// output "u" (its command). Linear, with D read off the gains.
class ConsensusLaw final : public sim::Block {
 public:
  ConsensusLaw(const Graph& graph, int vehicle, const ConsensusConfig& c)
      : reads_(graph.reads(vehicle)), d_(c.dimensions), second_(c.order == ConsensusConfig::Order::second),
        kp_(second_ ? c.kp : 1.0), kd_(c.kd), limit_(c.command_limit) {
    // The shape's constant: sum_j a_ij (delta_i - delta_j).
    offset_.assign(std::size_t(d_), 0.0);
    if (!c.shape.empty())
      for (const auto& r : reads_) {
        const Point3 delta = c.shape[std::size_t(vehicle - 1)] - c.shape[std::size_t(r.vehicle - 1)];
        const double v[3] = {delta.x, delta.y, delta.z};
        for (int k = 0; k < d_; ++k) offset_[std::size_t(k)] += r.weight * v[k];
      }
    if (c.leader && std::count(c.leader->readers.begin(), c.leader->readers.end(), vehicle) > 0) {
      leader_gain_ = c.leader->gain;  // and the constant b delta_i
      const Point3 delta = c.shape.empty() ? Point3{} : c.shape[std::size_t(vehicle - 1)];
      const double v[3] = {delta.x, delta.y, delta.z};
      for (int k = 0; k < d_; ++k) offset_[std::size_t(k)] += leader_gain_ * v[k];
    }
  }

  std::vector<sim::PortInfo> input_ports() const override {
    std::vector<sim::PortInfo> p{{"self", state()}};
    for (const auto& r : reads_) p.push_back({"from" + std::to_string(r.vehicle), state()});
    if (leader_gain_ > 0) p.push_back({"leader", 2 * d_});
    return p;
  }
  std::vector<sim::PortInfo> output_ports() const override { return {{"u", d_}}; }
  void output(const sim::BlockContext& c, double* y) const override {
    const double* self = c.u[0];
    for (int k = 0; k < d_; ++k) {
      double u = 0;
      for (std::size_t j = 0; j < reads_.size(); ++j) {
        const double* other = c.u[j + 1];
        u -= reads_[j].weight * kp_ * (self[k] - other[k]);
        if (second_) u -= reads_[j].weight * kd_ * (self[d_ + k] - other[d_ + k]);
      }
      if (leader_gain_ > 0) {
        const double* leader = c.u[reads_.size() + 1];
        u -= leader_gain_ * kp_ * (self[k] - leader[k]);
        u += second_ ? -leader_gain_ * kd_ * (self[d_ + k] - leader[d_ + k]) : leader[d_ + k];
      }
      y[k] = u + kp_ * offset_[std::size_t(k)];
    }
    detail::bound_norm(y, d_, limit_);
  }
  std::optional<sim::LinearModel> linear() const override {
    if (std::isfinite(limit_)) return std::nullopt;  // the bound makes it piecewise
    const Eigen::Index n = state(), ports = Eigen::Index(reads_.size()) + 1, L = n * ports;
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(d_, L + (leader_gain_ > 0 ? 2 * d_ : 0));
    for (int k = 0; k < d_ && leader_gain_ > 0; ++k) {
      D(k, k) -= leader_gain_ * kp_;
      D(k, L + k) += leader_gain_ * kp_;
      if (second_) {
        D(k, d_ + k) -= leader_gain_ * kd_;
        D(k, L + d_ + k) += leader_gain_ * kd_;
      } else {
        D(k, L + d_ + k) += 1;
      }
    }
    for (std::size_t j = 0; j < reads_.size(); ++j) {
      const double a = reads_[j].weight;
      for (int k = 0; k < d_; ++k) {
        D(k, k) -= a * kp_;
        D(k, Eigen::Index(j + 1) * n + k) += a * kp_;
        if (second_) {
          D(k, d_ + k) -= a * kd_;
          D(k, Eigen::Index(j + 1) * n + d_ + k) += a * kd_;
        }
      }
    }
    return sim::LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, D.cols()), Eigen::MatrixXd(d_, 0), D};
  }

 private:
  Eigen::Index state() const { return second_ ? 2 * d_ : d_; }
  std::vector<Graph::Read> reads_;
  int d_;
  bool second_;
  double kp_, kd_;
  double limit_;
  double leader_gain_ = 0;  ///< b: > 0 for a reader of the leader
  std::vector<double> offset_;
};

namespace detail {
/// A graph formation as a diagram: per vehicle "UV<i>" (a tfc::StateSpace: p' = u, or with
/// `second` p' = v, v' = u; its states out on "x" and "y", exported as "uv<i>": p, then v)
/// and "law<i>" = make_law(i) (its command exported as "u<i>"), whose input "self" reads UV<i>'s states and
/// "from<j>" each j that i reads, and whose "u" drives UV<i>; with a delay > 0, every law
/// reads the states through "delay<i>" (ConsensusConfig::delay), its own too unless not
/// `delay_own_states`; `extend` adds and wires more blocks before the build.
template <typename MakeLaw>
sim::Diagram graph_diagram(const Graph& graph, int d, bool second, const std::vector<Point3>& positions,
                           const std::vector<Point3>& velocities, const MakeLaw& make_law, double delay = 0,
                           int delay_samples = 1, const std::function<void(sim::DiagramBuilder&)>& extend = {},
                           bool delay_own_states = true) {
  const int states = second ? 2 * d : d;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(states, states), B = Eigen::MatrixXd::Zero(states, d);
  if (second) A.topRightCorner(d, d).setIdentity();
  B.bottomRows(d).setIdentity();
  sim::DiagramBuilder b;
  for (int i = 1; i <= graph.vertices(); ++i) {
    StateSpace<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> vehicle(
        A, B, Eigen::MatrixXd::Identity(states, states), Eigen::MatrixXd::Zero(states, d));
    const Point3 p = positions[std::size_t(i - 1)], v = velocities.empty() ? Point3{} : velocities[std::size_t(i - 1)];
    const double p0[3] = {p.x, p.y, p.z}, v0[3] = {v.x, v.y, v.z};
    for (int k = 0; k < d; ++k) {
      vehicle.x0(k) = p0[k];
      if (second) vehicle.x0(d + k) = v0[k];
    }
    if (delay > 0)
      b.add("delay" + std::to_string(i),
            sim::SampledDelay(states, delay / (delay_samples + 0.5), delay_samples,
                              std::vector<double>(vehicle.x0.data(), vehicle.x0.data() + states)));
    b.add("UV" + std::to_string(i), std::move(vehicle));
    b.add("law" + std::to_string(i), make_law(i));
  }
  // What the laws read of vehicle j: its states, or them delayed.
  const auto seen = [delay](int j) { return (delay > 0 ? "delay" : "UV") + std::to_string(j) + (delay > 0 ? ".y" : ".x"); };
  for (int i = 1; i <= graph.vertices(); ++i) {
    const std::string uv = "UV" + std::to_string(i), law = "law" + std::to_string(i);
    if (delay > 0) b.connect(uv + ".x", "delay" + std::to_string(i) + ".u");
    b.connect(delay_own_states ? seen(i) : uv + ".x", law + ".self");
    for (const auto& r : graph.reads(i)) b.connect(seen(r.vehicle), law + ".from" + std::to_string(r.vehicle));
    b.connect(law + ".u", uv + ".u");
    b.export_output(uv + ".y", "uv" + std::to_string(i));
    b.export_output(law + ".u", "u" + std::to_string(i));
  }
  if (extend) extend(b);  // more blocks wired to these (a leader)
  return b.build();
}

/// Refuses a list of points that is not one per vehicle (an empty optional one passes).
inline void require_per_vehicle(const std::vector<Point3>& v, int n, const char* what, bool optional, const char* where) {
  if ((optional && v.empty()) || int(v.size()) == n) return;
  throw InputError(ErrorCode::dimension_mismatch, tfc::detail::concat(where, ": ", v.size(), " ", what, " for ", n, " vehicles"));
}
}  // namespace detail

/// The consensus formation as a diagram (detail::graph_diagram, with ConsensusLaw).
/// Refuses a graph consensus cannot run on (require_consensus_graph) and inputs of the
/// wrong sizes.
inline sim::Diagram consensus_diagram(const Graph& graph, const ConsensusConfig& c) {
  const int n = graph.vertices(), d = c.dimensions;
  const char* where = "consensus formation";
  require_consensus_graph(graph, where, false);
  if (d != 2 && d != 3)
    throw InputError(ErrorCode::invalid_argument, detail::concat("consensus formation: dimensions must be 2 or 3, not ", d));
  const bool second = c.order == ConsensusConfig::Order::second;
  if (second && !(c.kp > 0 && c.kd > 0))
    throw InputError(ErrorCode::invalid_argument,
                     detail::concat("consensus formation: k_p and k_d must be > 0, not ", c.kp, " and ", c.kd));
  detail::require_per_vehicle(c.positions, n, "positions", false, where);
  detail::require_per_vehicle(c.shape, n, "places in the shape", true, where);
  detail::require_per_vehicle(c.velocities, n, "velocities", true, where);
  if (!(c.command_limit > 0))
    throw InputError(ErrorCode::invalid_argument,
                     detail::concat("consensus formation: the command limit must be > 0, not ", c.command_limit));
  if (!(c.delay >= 0) || !std::isfinite(c.delay) || c.delay_samples < 1)
    throw InputError(ErrorCode::invalid_argument,
                     detail::concat("consensus formation: the delay must be >= 0 s and its samples >= 1, not ", c.delay, " and ",
                                    c.delay_samples));
  if (c.leader) {
    if (c.leader->readers.empty() || !(c.leader->gain > 0))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("consensus formation: the leader needs a reader and a gain > 0, not ",
                                      c.leader->readers.size(), " readers and ", c.leader->gain));
    for (const int r : c.leader->readers)
      if (r < 1 || r > n)
        throw InputError(ErrorCode::invalid_argument,
                         detail::concat("consensus formation: the leader's reader ", r, " is not a vehicle 1..", n));
  }
  return detail::graph_diagram(
      graph, d, second, c.positions, c.velocities, [&](int i) { return ConsensusLaw(graph, i, c); }, c.delay,
      c.delay_samples, [&](sim::DiagramBuilder& b) {
        if (!c.leader) return;
        const int states = 2 * d;  // p and v, v constant
        Eigen::MatrixXd A = Eigen::MatrixXd::Zero(states, states);
        A.topRightCorner(d, d).setIdentity();
        StateSpace<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> leader(
            A, Eigen::MatrixXd::Zero(states, 0), Eigen::MatrixXd::Identity(d, states), Eigen::MatrixXd::Zero(d, 0));
        const Point3 p = c.leader->position, v = c.leader->velocity;
        const double x0[6] = {p.x, p.y, p.z, v.x, v.y, v.z};
        for (int k = 0; k < d; ++k) leader.x0(k) = x0[k], leader.x0(d + k) = x0[3 + k];
        b.add("leader", std::move(leader));
        for (const int r : c.leader->readers) b.connect("leader.x", "law" + std::to_string(r) + ".leader");
        b.export_output("leader.y", "leader");
      },
      c.delay_own_states);
}

/// L + b diag(readers): the Laplacian grounded by the leader's readers (no leader: L).
inline Eigen::MatrixXd grounded_laplacian(const Graph& g, const ConsensusConfig& c) {
  Eigen::MatrixXd L = g.laplacian();
  if (c.leader)
    for (const int r : c.leader->readers) L(r - 1, r - 1) += c.leader->gain;
  return L;
}

/// The Laplacian eigenvalues the disagreement moves on: L's but its zero one (the
/// consensus mode), from the graph's analysis `a`; with a leader, every one of the
/// grounded L + b diag(readers), whose modes all decay (the leader is the consensus mode).
/// Dense: up to Graph::max_spectrum_size vehicles (empty beyond).
inline std::vector<std::complex<double>> disagreement_modes(const Graph& g, const GraphAnalysis& a, const ConsensusConfig& c) {
  if (g.vertices() > Graph::max_spectrum_size) return {};
  if (!c.leader) {
    if (a.eigenvalues.empty()) return {};
    return {a.eigenvalues.begin() + 1, a.eigenvalues.end()};
  }
  const Eigen::VectorXcd v = Eigen::EigenSolver<Eigen::MatrixXd>(grounded_laplacian(g, c), false).eigenvalues();
  return {v.data(), v.data() + v.size()};
}

/// Each mode's decay rates, slowest first: Re lambda for the first-order law; for the
/// second-order one -Re s of both roots of s^2 + k_d lambda s + k_p lambda.
inline std::vector<double> mode_rates(const std::vector<std::complex<double>>& modes, ConsensusConfig::Order order,
                                      double kp, double kd) {
  std::vector<double> rates;
  for (const auto& lambda : modes) {
    if (order == ConsensusConfig::Order::first) {
      rates.push_back(lambda.real());
      continue;
    }
    const std::complex<double> b = kd * lambda, disc = std::sqrt(b * b - 4.0 * kp * lambda);
    rates.push_back(-(-b + disc).real() / 2);
    rates.push_back(-(-b - disc).real() / 2);
  }
  std::sort(rates.begin(), rates.end());
  return rates;
}
inline std::vector<double> mode_rates(const std::vector<std::complex<double>>& modes, const ConsensusConfig& c) {
  return mode_rates(modes, c.order, c.kp, c.kd);
}

/// The rate at which disagreement decays, from the spectrum (the slowest of mode_rates):
/// lambda_2 for the first-order law without a leader; NaN where there is no spectrum.
inline double consensus_rate(const Graph& g, const GraphAnalysis& a, const ConsensusConfig& c) {
  const auto rates = mode_rates(disagreement_modes(g, a, c), c);
  return rates.empty() ? std::numeric_limits<double>::quiet_NaN() : rates.front();
}
inline double consensus_rate(const Graph& g, const ConsensusConfig& c) { return consensus_rate(g, g.analyse(), c); }

}  // namespace tfc
