#pragma once
/// \file
/// The distance-based formation (issue 28): each vehicle p' = u drives the length of each
/// edge it reads toward the shape's, down the gradient of
///   V = 1/4 sum over edges (|p_i - p_j|^2 - d_ij^2)^2:
///   u_i = -k sum_j a_ij (|p_i - p_j|^2 - d_ij^2) (p_i - p_j),
/// with d_ij = |delta_i - delta_j| from the shape. Only the lengths are held, so the
/// formation settles at the shape up to a translation and a rotation, where the shape is
/// rigid (tfc/graph/rigidity.hpp; refused otherwise) and the start near enough to it. It
/// is nonlinear: CVODE runs it.

#include <string>
#include <vector>

#include "tfc/graph/consensus.hpp"
#include "tfc/graph/rigidity.hpp"

namespace tfc {

struct DistanceFormationConfig {
  int dimensions = 2;
  double gain = 1;               ///< k (> 0)
  std::vector<Point3> shape;     ///< delta_i: the lengths d_ij = |delta_i - delta_j|
  std::vector<Point3> positions; ///< where each vehicle starts
};

/// Vehicle i's gradient law: inputs "self" and "from<j>" (positions), output "u".
class DistanceLaw final : public sim::Block {
 public:
  DistanceLaw(const Graph& graph, int vehicle, const DistanceFormationConfig& c)
      : reads_(graph.reads(vehicle)), d_(c.dimensions), gain_(c.gain) {
    for (const auto& r : reads_) {
      const Point3 e = c.shape[std::size_t(vehicle - 1)] - c.shape[std::size_t(r.vehicle - 1)];
      target_.push_back(e.x * e.x + e.y * e.y + e.z * e.z);
    }
  }
  std::vector<sim::PortInfo> input_ports() const override {
    std::vector<sim::PortInfo> p{{"self", d_}};
    for (const auto& r : reads_) p.push_back({"from" + std::to_string(r.vehicle), d_});
    return p;
  }
  std::vector<sim::PortInfo> output_ports() const override { return {{"u", d_}}; }
  void output(const sim::BlockContext& c, double* y) const override {
    std::fill(y, y + d_, 0.0);
    for (std::size_t j = 0; j < reads_.size(); ++j) {
      double r[3] = {0, 0, 0}, length2 = 0;
      for (int k = 0; k < d_; ++k) r[k] = c.u[0][k] - c.u[j + 1][k], length2 += r[k] * r[k];
      const double push = gain_ * reads_[j].weight * (length2 - target_[j]);
      for (int k = 0; k < d_; ++k) y[k] -= push * r[k];
    }
  }

 private:
  std::vector<Graph::Read> reads_;
  int d_;
  double gain_;
  std::vector<double> target_;  ///< d_ij^2, per vehicle read
};

/// The distance-based formation as a diagram (kinematic vehicles "UV<i>", laws "law<i>").
/// Refused: a graph that is not connected, a shape its edges do not hold rigid (naming a
/// flex), a gain that is not positive, lists not one per vehicle.
inline sim::Diagram distance_diagram(const Graph& graph, const DistanceFormationConfig& c) {
  const int n = graph.vertices();
  const char* where = "distance formation";
  if (graph.directed()) throw InputError(ErrorCode::invalid_argument, "distance formation: the graph must be undirected (each edge's length held from both ends)");
  require_consensus_graph(graph, where, false);
  if (!(c.gain > 0)) throw InputError(ErrorCode::invalid_argument, detail::concat("distance formation: the gain must be > 0, not ", c.gain));
  detail::require_per_vehicle(c.positions, n, "positions", false, where);
  detail::require_per_vehicle(c.shape, n, "places in the shape", false, where);
  require_rigid(graph, c.shape, c.dimensions, where);
  return detail::graph_diagram(graph, c.dimensions, false, c.positions, {}, [&](int i) { return DistanceLaw(graph, i, c); });
}

}  // namespace tfc
