#pragma once
/// \file
/// Whether a shape held by distances is rigid (issue 28): the rigidity matrix R of a graph
/// at the shape's points has a row per edge (i, j), (p_i - p_j)^T under vehicle i's
/// columns and (p_j - p_i)^T under j's; R v = 0 says v moves no edge's length to first
/// order. Translations and rotations always do so; the shape is infinitesimally rigid when
/// nothing else does: rank R = d n - d (d + 1) / 2, that is 2n - 3 in the plane and 3n - 6 in
/// space (Asimow & Roth). A shape that is not is refused, naming a flex: the motion that
/// keeps every length and is neither a translation nor a rotation, by the vehicles it moves.
/// Counting edges is not enough: points on two lines, or three in a row, can flex with
/// 2n - 3 edges.

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "tfc/graph/graph.hpp"

namespace tfc {

struct RigidityAnalysis {
  Eigen::Index rank = 0, needed = 0;  ///< rank R and the rank rigidity needs
  bool rigid = false;
  /// Not rigid: a flex (d n values, vehicle by vehicle, unit norm), orthogonal to the
  /// translations and rotations, and the vehicles it moves most (at least half as far as
  /// the one it moves farthest).
  Eigen::VectorXd flex;
  std::vector<int> moved;
};

/// The rigidity matrix of `g` at `points` (vehicle i at points[i - 1]) in d = 2 or 3.
inline Eigen::MatrixXd rigidity_matrix(const Graph& g, const std::vector<Point3>& points, int d) {
  const auto n = Eigen::Index(g.vertices());
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(Eigen::Index(g.edges().size()), d * n);
  for (std::size_t k = 0; k < g.edges().size(); ++k) {
    const auto& e = g.edges()[k];
    const Point3 r = points[std::size_t(e.from - 1)] - points[std::size_t(e.to - 1)];
    const double v[3] = {r.x, r.y, r.z};
    for (int c = 0; c < d; ++c) {
      R(Eigen::Index(k), d * (e.from - 1) + c) = v[c];
      R(Eigen::Index(k), d * (e.to - 1) + c) = -v[c];
    }
  }
  return R;
}

/// Infinitesimal rigidity of the shape `points` held by the lengths of g's edges.
inline RigidityAnalysis analyse_rigidity(const Graph& g, const std::vector<Point3>& points, int d) {
  const int n = g.vertices();
  if (int(points.size()) != n)
    throw InputError(ErrorCode::dimension_mismatch, detail::concat("rigidity: ", points.size(), " points for ", n, " vehicles"));
  if (d != 2 && d != 3) throw InputError(ErrorCode::invalid_argument, detail::concat("rigidity: d must be 2 or 3, not ", d));
  RigidityAnalysis a;
  // Fewer vehicles than d + 1 span a lower dimension: n (n - 1) / 2 distances at most.
  const Eigen::Index dn = Eigen::Index(d) * n;
  a.needed = n <= d ? Eigen::Index(n) * (n - 1) / 2 : dn - d * (d + 1) / 2;
  const Eigen::MatrixXd R = rigidity_matrix(g, points, d);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(R.rows() > 0 ? R : Eigen::MatrixXd::Zero(1, dn), Eigen::ComputeFullV);
  svd.setThreshold(1e-9);
  a.rank = R.rows() > 0 ? svd.rank() : 0;
  a.rigid = a.rank >= a.needed;
  if (a.rigid) return a;
  // The trivial motions: d translations and the rotations (1 in the plane, 3 in space).
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(dn, d == 2 ? 3 : 6);
  for (int i = 0; i < n; ++i) {
    const Point3& p = points[std::size_t(i)];
    for (int c = 0; c < d; ++c) T(d * i + c, c) = 1;
    if (d == 2) {
      T(2 * i, 2) = -p.y, T(2 * i + 1, 2) = p.x;
    } else {
      T(3 * i + 1, 3) = -p.z, T(3 * i + 2, 3) = p.y;   // about x
      T(3 * i, 4) = p.z, T(3 * i + 2, 4) = -p.x;       // about y
      T(3 * i, 5) = -p.y, T(3 * i + 1, 5) = p.x;       // about z
    }
  }
  // The null space of R, less its trivial part: the flex of largest norm after projecting
  // the trivial motions out.
  const Eigen::MatrixXd N = svd.matrixV().rightCols(dn - a.rank);
  Eigen::JacobiSVD<Eigen::MatrixXd> trivial(T, Eigen::ComputeThinU);  // a basis of them (points in a row turn about their line for nothing)
  trivial.setThreshold(1e-9);
  const Eigen::MatrixXd Q = trivial.matrixU().leftCols(trivial.rank());
  const Eigen::MatrixXd free = N - Q * (Q.transpose() * N);
  Eigen::Index best = 0;
  free.colwise().norm().maxCoeff(&best);
  a.flex = free.col(best).normalized();
  std::vector<std::pair<double, int>> motion;
  for (int i = 0; i < n; ++i) motion.emplace_back(a.flex.segment(d * i, d).norm(), i + 1);
  std::sort(motion.begin(), motion.end(), [](const auto& x, const auto& y) { return x.first > y.first || (x.first == y.first && x.second < y.second); });
  for (const auto& [size, vehicle] : motion)
    if (size > 0.5 * motion.front().first) a.moved.push_back(vehicle);
  std::sort(a.moved.begin(), a.moved.end());
  return a;
}

/// The analysis of a rigid shape; refused otherwise, naming the rank and the flex.
inline RigidityAnalysis require_rigid(const Graph& g, const std::vector<Point3>& points, int d, const std::string& where) {
  auto a = analyse_rigidity(g, points, d);
  if (a.rigid) return a;
  throw InputError(ErrorCode::invalid_argument,
                   detail::concat(where, ": the shape is not rigid: its rigidity matrix has rank ", a.rank, " of the ", a.needed,
                                  " needed (", d == 2 ? "2n - 3" : "3n - 6", "); a flex that keeps every edge's length moves vehicles ",
                                  vehicle_set(a.moved), " (add an edge across them, or move them off a line)"));
}

}  // namespace tfc
