#pragma once
/// \file
/// A formation's topology as a graph (issue 28): vehicles 1..n, weighted edges, directed
/// or not, given as an edge list or by name (chain, ring, complete, star, grid,
/// k_nearest). An edge j -> i says that vehicle i reads vehicle j (a_ij = its weight); an
/// undirected edge reads both ways. The Laplacian L = D - A (D the in-degrees: what each
/// vehicle reads) is what consensus runs on (tfc/graph/consensus.hpp), and its spectrum
/// says how fast: first-order disagreement decays as exp(-lambda_2 t) on an undirected
/// graph, and a uniform delay tau keeps it stable exactly while tau < pi / (2 lambda_max).
/// A graph that is disconnected, or directed without a spanning tree (no vehicle that
/// every other one hears from, directly or through others), cannot reach consensus: it is
/// refused, naming its parts.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"
#include "tfc/guidance/point_tracking.hpp"

namespace tfc {

struct GraphEdge {
  int from = 0, to = 0;  ///< vehicles 1..n: `to` reads `from` (both ways if undirected)
  double weight = 1;
};

/// What the Laplacian's spectrum and the graph's structure say (Graph::analyse).
struct GraphAnalysis {
  /// L's eigenvalues, by real part (complex for a directed graph); empty past the size
  /// the dense solver takes (Graph::max_spectrum_size).
  std::vector<std::complex<double>> eigenvalues;
  double lambda2 = 0;     ///< the algebraic connectivity: the smallest real part but the zero one's
  double lambda_max = 0;  ///< the largest modulus
  bool connected = false;     ///< undirected: one component; directed: a spanning tree
  std::vector<std::vector<int>> components;  ///< undirected: the components; directed: the strong
                                             ///< components no other one is heard by (roots)
  std::vector<double> degrees;  ///< each vehicle's in-degree (the sum of the weights it reads)
  /// The uniform delay that first-order consensus keeps stable below: pi / (2 lambda_max).
  double delay_margin() const { return lambda_max > 0 ? pi / (2 * lambda_max) : 0.0; }
};

class Graph {
 public:
  /// The largest graph whose spectrum Graph::analyse computes (dense, O(n^3)).
  static constexpr int max_spectrum_size = 2000;

  /// Vehicles 1..n; every edge's ends in range, no loop, a positive finite weight, no
  /// edge given twice. Refused naming the edge.
  Graph(int vertices, std::vector<GraphEdge> edges, bool directed)
      : n_(vertices), edges_(std::move(edges)), directed_(directed) {
    if (n_ < 1) throw InputError(ErrorCode::invalid_argument, "graph: needs at least one vehicle");
    std::vector<std::pair<int, int>> seen;
    for (std::size_t k = 0; k < edges_.size(); ++k) {
      const auto& e = edges_[k];
      const std::string where = detail::concat("graph: edge ", k + 1, " (", e.from, " -> ", e.to, ")");
      if (e.from < 1 || e.from > n_ || e.to < 1 || e.to > n_)
        throw InputError(ErrorCode::invalid_argument, detail::concat(where, ": the vehicles are 1..", n_));
      if (e.from == e.to) throw InputError(ErrorCode::invalid_argument, where + ": a vehicle cannot read itself");
      if (!(e.weight > 0) || !std::isfinite(e.weight))
        throw InputError(ErrorCode::invalid_argument, detail::concat(where, ": the weight must be > 0, not ", e.weight));
      seen.emplace_back(directed_ ? e.from : std::min(e.from, e.to), directed_ ? e.to : std::max(e.from, e.to));
    }
    std::vector<std::pair<int, int>> sorted = seen;
    std::sort(sorted.begin(), sorted.end());
    if (const auto twice = std::adjacent_find(sorted.begin(), sorted.end()); twice != sorted.end())
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("graph: the edge ", twice->first, (directed_ ? " -> " : " -- "), twice->second,
                                      " is given twice"));
    reads_.assign(std::size_t(n_) + 1, {});
    for (const auto& e : edges_) {
      reads_[std::size_t(e.to)].push_back({e.from, e.weight});
      if (!directed_) reads_[std::size_t(e.from)].push_back({e.to, e.weight});
    }
    for (auto& r : reads_) std::sort(r.begin(), r.end(), [](const Read& a, const Read& b) { return a.vehicle < b.vehicle; });
  }

  /// 1 -- 2 -- ... -- n.
  static Graph chain(int n) {
    std::vector<GraphEdge> e;
    for (int i = 2; i <= n; ++i) e.push_back({i - 1, i});
    return {n, e, false};
  }
  /// The chain closed: n -- 1 (n >= 3).
  static Graph ring(int n) {
    if (n < 3) throw InputError(ErrorCode::invalid_argument, detail::concat("graph: a ring needs 3 vehicles, not ", n));
    auto e = chain(n).edges_;
    e.push_back({n, 1});
    return {n, e, false};
  }
  /// Every pair.
  static Graph complete(int n) {
    std::vector<GraphEdge> e;
    for (int i = 1; i <= n; ++i)
      for (int j = i + 1; j <= n; ++j) e.push_back({i, j});
    return {n, e, false};
  }
  /// Vehicle 1 with every other.
  static Graph star(int n) {
    std::vector<GraphEdge> e;
    for (int i = 2; i <= n; ++i) e.push_back({1, i});
    return {n, e, false};
  }
  /// rows x cols, vehicle (r, c) = r cols + c + 1, each with its 4 neighbours.
  static Graph grid(int rows, int cols) {
    if (rows < 1 || cols < 1)
      throw InputError(ErrorCode::invalid_argument, detail::concat("graph: a grid of ", rows, " x ", cols));
    std::vector<GraphEdge> e;
    const auto at = [cols](int r, int c) { return r * cols + c + 1; };
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        if (c + 1 < cols) e.push_back({at(r, c), at(r, c + 1)});
        if (r + 1 < rows) e.push_back({at(r, c), at(r + 1, c)});
      }
    return {rows * cols, e, false};
  }
  /// Each vehicle with its k nearest others at `points` (ties by number), both ways.
  static Graph k_nearest(const std::vector<Point3>& points, int k) {
    const int n = int(points.size());
    if (k < 1 || k >= n)
      throw InputError(ErrorCode::invalid_argument, detail::concat("graph: k_nearest needs 1 <= k < ", n, ", not ", k));
    std::vector<std::pair<int, int>> pairs;
    std::vector<int> others;
    for (int i = 0; i < n; ++i) {
      const auto d2 = [&](int j) {
        const Point3 d = points[std::size_t(j)] - points[std::size_t(i)];
        return d.x * d.x + d.y * d.y + d.z * d.z;
      };
      others.clear();
      for (int j = 0; j < n; ++j)
        if (j != i) others.push_back(j);
      std::partial_sort(others.begin(), others.begin() + k, others.end(),
                        [&](int a, int b) { return d2(a) < d2(b) || (d2(a) == d2(b) && a < b); });
      for (int m = 0; m < k; ++m) pairs.emplace_back(std::min(i, others[std::size_t(m)]) + 1, std::max(i, others[std::size_t(m)]) + 1);
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    std::vector<GraphEdge> e;
    for (const auto& [a, b] : pairs) e.push_back({a, b});
    return {n, e, false};
  }

  int vertices() const { return n_; }
  bool directed() const { return directed_; }
  const std::vector<GraphEdge>& edges() const { return edges_; }
  /// Whom vehicle i reads, and with what weight (a_ij), in vehicle order.
  struct Read {
    int vehicle = 0;
    double weight = 1;
  };
  const std::vector<Read>& reads(int vehicle) const { return reads_[std::size_t(vehicle)]; }

  /// L = D - A, L(i, j) = -a_ij (rows and columns 0..n-1 for vehicles 1..n).
  Eigen::MatrixXd laplacian() const {
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n_, n_);
    for (int i = 1; i <= n_; ++i)
      for (const auto& r : reads(i)) {
        L(i - 1, r.vehicle - 1) -= r.weight;
        L(i - 1, i - 1) += r.weight;
      }
    return L;
  }

  /// Without `spectrum`, the structure alone (connected, components, degrees): O(edges).
  GraphAnalysis analyse(bool spectrum = true) const {
    GraphAnalysis a;
    for (int i = 1; i <= n_; ++i) {
      double d = 0;
      for (const auto& r : reads(i)) d += r.weight;
      a.degrees.push_back(d);
    }
    a.components = directed_ ? root_components() : weak_components();
    a.connected = a.components.size() == 1 && (directed_ || int(a.components[0].size()) == n_);
    if (!spectrum || n_ > max_spectrum_size) return a;
    const Eigen::MatrixXd L = laplacian();
    if (directed_) {
      const Eigen::VectorXcd v = Eigen::EigenSolver<Eigen::MatrixXd>(L, false).eigenvalues();
      a.eigenvalues.assign(v.data(), v.data() + v.size());
    } else {
      const Eigen::VectorXd v = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(L, Eigen::EigenvaluesOnly).eigenvalues();
      for (const double x : v) a.eigenvalues.emplace_back(x, 0.0);
    }
    std::sort(a.eigenvalues.begin(), a.eigenvalues.end(),
              [](const auto& p, const auto& q) { return p.real() < q.real() || (p.real() == q.real() && p.imag() < q.imag()); });
    for (const auto& x : a.eigenvalues) a.lambda_max = std::max(a.lambda_max, std::abs(x));
    // The zero eigenvalue (one per component or root): the smallest real parts; the next
    // is lambda_2 (0 where the graph is not connected).
    if (a.connected && n_ > 1) a.lambda2 = a.eigenvalues[1].real();
    return a;
  }

 private:
  /// Undirected: the components, each in vehicle order, by their first vehicle.
  std::vector<std::vector<int>> weak_components() const {
    std::vector<int> part(std::size_t(n_) + 1);
    std::iota(part.begin(), part.end(), 0);
    const std::function<int(int)> root = [&](int i) { return part[std::size_t(i)] == i ? i : part[std::size_t(i)] = root(part[std::size_t(i)]); };
    for (const auto& e : edges_) part[std::size_t(root(e.from))] = root(e.to);
    return group_by(root);
  }
  /// Directed: the strong components that hear from no other one (a spanning tree exists
  /// iff there is exactly one: every vehicle then hears from it).
  std::vector<std::vector<int>> root_components() const {
    // Kosaraju: the finishing order on the edges as given, then the components on the
    // reversed edges (who reads whom).
    std::vector<std::vector<int>> out(std::size_t(n_) + 1), in(std::size_t(n_) + 1);
    for (const auto& e : edges_) out[std::size_t(e.from)].push_back(e.to), in[std::size_t(e.to)].push_back(e.from);
    std::vector<int> finished, state(std::size_t(n_) + 1, 0);
    for (int s = 1; s <= n_; ++s) {  // iterative depth first search
      if (state[std::size_t(s)]) continue;
      std::vector<std::pair<int, std::size_t>> stack{{s, 0}};
      state[std::size_t(s)] = 1;
      while (!stack.empty()) {
        auto& [v, next] = stack.back();
        if (next < out[std::size_t(v)].size()) {
          const int w = out[std::size_t(v)][next++];
          if (!state[std::size_t(w)]) state[std::size_t(w)] = 1, stack.push_back({w, 0});
        } else {
          finished.push_back(v);
          stack.pop_back();
        }
      }
    }
    std::vector<int> comp(std::size_t(n_) + 1, -1);
    int count = 0;
    for (auto it = finished.rbegin(); it != finished.rend(); ++it) {
      if (comp[std::size_t(*it)] >= 0) continue;
      std::vector<int> todo{*it};
      comp[std::size_t(*it)] = count;
      while (!todo.empty()) {
        const int v = todo.back();
        todo.pop_back();
        for (const int w : in[std::size_t(v)])
          if (comp[std::size_t(w)] < 0) comp[std::size_t(w)] = count, todo.push_back(w);
      }
      ++count;
    }
    std::vector<char> heard(std::size_t(count), 0);  // a component that reads another one
    for (const auto& e : edges_)
      if (comp[std::size_t(e.from)] != comp[std::size_t(e.to)]) heard[std::size_t(comp[std::size_t(e.to)])] = 1;
    std::vector<std::vector<int>> roots;
    std::vector<int> index(std::size_t(count), -1);
    for (int v = 1; v <= n_; ++v) {
      const int c = comp[std::size_t(v)];
      if (heard[std::size_t(c)]) continue;
      if (index[std::size_t(c)] < 0) index[std::size_t(c)] = int(roots.size()), roots.emplace_back();
      roots[std::size_t(index[std::size_t(c)])].push_back(v);
    }
    return roots;
  }
  template <typename Root>
  std::vector<std::vector<int>> group_by(const Root& root) const {
    std::vector<std::vector<int>> groups;
    std::vector<int> index(std::size_t(n_) + 1, -1);
    for (int v = 1; v <= n_; ++v) {
      const int r = root(v);
      if (index[std::size_t(r)] < 0) index[std::size_t(r)] = int(groups.size()), groups.emplace_back();
      groups[std::size_t(index[std::size_t(r)])].push_back(v);
    }
    return groups;
  }

  int n_;
  std::vector<GraphEdge> edges_;
  bool directed_;
  std::vector<std::vector<Read>> reads_;  ///< per vehicle 1..n
};

/// "{1, 2, 3}".
inline std::string vehicle_set(const std::vector<int>& vehicles) {
  std::string s = "{";
  for (std::size_t k = 0; k < vehicles.size(); ++k) s += (k ? ", " : "") + std::to_string(vehicles[k]);
  return s + "}";
}

/// The analysis of a graph consensus can run on; refused otherwise, naming the parts:
/// an undirected graph's components, a directed graph's strong components that hear from
/// no other (at most one may). `where` leads the message (a scenario's key); `spectrum` as
/// Graph::analyse's.
inline GraphAnalysis require_consensus_graph(const Graph& g, const std::string& where, bool spectrum = true) {
  auto a = g.analyse(spectrum);
  if (a.connected) return a;
  std::string parts;
  for (std::size_t k = 0; k < a.components.size(); ++k)
    parts += (k == 0 ? "" : k + 1 == a.components.size() ? " and " : ", ") + vehicle_set(a.components[k]);
  if (g.directed())
    throw InputError(ErrorCode::invalid_argument,
                     where + ": the directed graph has no spanning tree: no vehicle is heard by every other; " +
                         std::to_string(a.components.size()) + " groups hear from no one outside them: " + parts);
  throw InputError(ErrorCode::invalid_argument,
                   where + ": the graph is disconnected: " + std::to_string(a.components.size()) + " components " + parts);
}

}  // namespace tfc
