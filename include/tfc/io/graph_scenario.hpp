#pragma once
/// \file
/// Scenario kind "graph" (docs/graphs.md, docs/scenarios.md): a formation over a graph,
/// [graph] (by name or as an edge list), [shape] (each vehicle's place), [start], [law]
/// (consensus of the first or second order, or the distance-based gradient law) and,
/// for consensus, [leader]. Everything the run would refuse is refused here, by key: a
/// graph consensus cannot run on (naming its components), a shape the distance law cannot
/// hold (naming its flex).

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "tfc/graph/consensus.hpp"
#include "tfc/graph/distance_law.hpp"
#include "tfc/graph/rigidity.hpp"
#include "tfc/io/toml_reader.hpp"
#include "tfc/sim/random.hpp"

namespace tfc::io {

struct GraphScenario {
  enum class Law { consensus, distance } law = Law::consensus;
  std::optional<Graph> graph;
  GraphAnalysis analysis;
  std::string topology;               ///< as named in [graph], or "edges"
  ConsensusConfig consensus;          ///< the shape, the start and the law (both laws)
  double distance_gain = 1;           ///< the distance law's k
  std::optional<RigidityAnalysis> rigidity;  ///< the distance law's shape

  DistanceFormationConfig distance() const {
    return {consensus.dimensions, distance_gain, consensus.shape, consensus.positions};
  }
};

namespace detail {
using tfc::detail::concat;  // tfc::io::detail hides tfc::detail inside tfc::io
inline Point3 to_point(const std::vector<double>& v) { return {v[0], v[1], v.size() > 2 ? v[2] : 0.0}; }

/// [shape]: layout "circle" (radius_m), "line" (spacing_m), "grid" (spacing_m, columns)
/// or "points" (points_m, one [x, y] or [x, y, z] per vehicle).
inline std::vector<Point3> read_shape(TableReader& t, int n, int d) {
  const auto layout = t.string("layout", "circle", {"circle", "line", "grid", "points"});
  std::vector<Point3> shape;
  if (layout == "points") {
    for (const auto& p : t.rows("points_m", std::size_t(d), std::size_t(d), d == 2 ? "[x, y] points" : "[x, y, z] points"))
      shape.push_back(to_point(p));
    if (int(shape.size()) != n)
      t.fail("points_m", nullptr, tfc::detail::concat(shape.size(), " points for ", n, " vehicles"));
  } else if (layout == "circle") {
    const double r = t.number("radius_m", 10.0, 1e-6, 1e7);
    for (int i = 0; i < n; ++i) shape.push_back({r * std::cos(2 * pi * i / n), r * std::sin(2 * pi * i / n), 0});
  } else {
    const double s = t.number("spacing_m", 5.0, 1e-6, 1e7);
    const int columns = layout == "line" ? n : int(t.integer("columns", std::int64_t(std::ceil(std::sqrt(double(n)))), 1, n));
    for (int i = 0; i < n; ++i) shape.push_back({s * (i % columns), -s * (i / columns), 0});
  }
  t.finish();
  return shape;
}

/// [graph]: topology chain, ring, complete, star, grid (rows x columns), k_nearest (k,
/// on the shape's places) or edges ([from, to] or [from, to, weight], `directed`).
inline Graph read_graph(TableReader& t, std::string& topology, int n, const std::vector<Point3>& shape) {
  topology = t.string("topology", std::nullopt, {"chain", "ring", "complete", "star", "grid", "k_nearest", "edges"});
  try {
    if (topology == "edges") {
      std::vector<GraphEdge> edges;
      for (const auto& e : t.rows("edges", 2, 3, "[from, to] or [from, to, weight]")) {
        if (std::floor(e[0]) != e[0] || std::floor(e[1]) != e[1])
          t.fail("edges", nullptr, tfc::detail::concat("the vehicles of an edge are whole numbers, not ", e[0], " and ", e[1]));
        edges.push_back({int(e[0]), int(e[1]), e.size() > 2 ? e[2] : 1.0});
      }
      const bool directed = t.boolean("directed", false);
      return Graph(n, std::move(edges), directed);
    }
    if (topology == "chain") return Graph::chain(n);
    if (topology == "ring") return Graph::ring(n);
    if (topology == "complete") return Graph::complete(n);
    if (topology == "star") return Graph::star(n);
    if (topology == "grid") {
      const auto rows = int(t.integer("rows", std::nullopt, 1, n));
      if (n % rows != 0) t.fail("rows", nullptr, tfc::detail::concat(n, " vehicles do not fill ", rows, " rows"));
      return Graph::grid(rows, n / rows);
    }
    return Graph::k_nearest(shape, int(t.integer("k", std::nullopt, 1, 1000000)));
  } catch (const InputError& e) {
    const std::string key = topology == "edges" ? "edges" : topology == "k_nearest" ? "k" : "topology";
    t.fail(key, t.raw(key), e.what());
  }
}
}  // namespace detail

/// The kind's tables; root is the scenario's top level.
inline GraphScenario read_graph_scenario(TableReader& root) {
  GraphScenario s;
  auto& c = s.consensus;
  TableReader g = root.table("graph");
  const int n = int(g.integer("vehicles", std::nullopt, 2, 100000));
  {
    TableReader t = root.table("shape");
    c.dimensions = int(t.integer("dimensions", 2, 2, 3));
    c.shape = detail::read_shape(t, n, c.dimensions);
  }
  s.graph = detail::read_graph(g, s.topology, n, c.shape);
  try {
    s.analysis = require_consensus_graph(*s.graph, "a formation over a graph");
  } catch (const InputError& e) {
    const std::string key = s.topology == "edges" ? "edges" : "topology";
    g.fail(key, g.raw(key), e.what());
  }
  g.finish();
  {  // [start]: points_m, or each place moved by a uniform draw in [-scatter_m, scatter_m] per axis
    TableReader t = root.table("start");
    if (t.has("points_m")) {
      for (const auto& p : t.rows("points_m", std::size_t(c.dimensions), std::size_t(c.dimensions), "points of the shape's dimensions"))
        c.positions.push_back(detail::to_point(p));
      if (int(c.positions.size()) != n)
        t.fail("points_m", nullptr, tfc::detail::concat(c.positions.size(), " points for ", n, " vehicles"));
    } else {
      const double scatter = t.number("scatter_m", 5.0, 0.0, 1e7);
      sim::Random random(std::uint64_t(t.integer("seed", 1, 0)));
      for (const auto& place : c.shape) {
        const auto draw = [&] { return scatter * (2 * random.uniform() - 1); };
        const double x = draw(), y = draw(), z = c.dimensions == 3 ? draw() : 0.0;
        c.positions.push_back({place.x + x, place.y + y, place.z + z});
      }
    }
    t.finish();
  }
  TableReader t = root.table("law");
  const auto type = t.string("type", "consensus", {"consensus", "distance"});
  if (type == "distance") {
    s.law = GraphScenario::Law::distance;
    s.distance_gain = t.number("gain", 1.0, 1e-9, 1e6);
    t.finish();
    if (root.has("leader")) root.fail("leader", root.raw("leader"), "the distance law follows no leader (a consensus law does)");
    try {
      if (s.graph->directed()) throw InputError(ErrorCode::invalid_argument, "the distance law needs an undirected graph");
      s.rigidity = require_rigid(*s.graph, c.shape, c.dimensions, "the distance law");
    } catch (const InputError& e) {
      root.fail("shape", root.raw("shape"), e.what());
    }
    return s;
  }
  c.order = t.integer("order", 1, 1, 2) == 1 ? ConsensusConfig::Order::first : ConsensusConfig::Order::second;
  if (c.order == ConsensusConfig::Order::second) {
    c.kp = t.number("kp", 1.0, 1e-9, 1e6);
    c.kd = t.number("kd", 1.0, 1e-9, 1e6);
  }
  if (t.has("command_limit")) c.command_limit = t.number("command_limit", std::nullopt, 1e-9, 1e9);
  c.delay = t.number("delay_s", 0.0, 0.0, 1e6);
  c.delay_samples = int(t.integer("delay_samples", 100, 1, 100000));
  c.delay_own_states = t.boolean("delay_own_states", true);
  t.finish();
  if (root.has("leader")) {
    TableReader l = root.table("leader");
    ConsensusConfig::Leader leader;
    const auto vector = [&](const char* key) {
      const auto v = l.numbers(key, std::vector<double>(std::size_t(c.dimensions), 0.0), -1e9, 1e9);
      if (int(v.size()) != c.dimensions) l.fail(key, nullptr, tfc::detail::concat("needs ", c.dimensions, " numbers"));
      return detail::to_point(v);
    };
    leader.position = vector("position_m");
    leader.velocity = vector("velocity_m_s");
    for (const double r : l.numbers("readers", std::vector<double>{1.0}, 1, n)) {
      if (std::floor(r) != r) l.fail("readers", nullptr, tfc::detail::concat("a vehicle is a whole number, not ", r));
      leader.readers.push_back(int(r));
    }
    leader.gain = l.number("gain", 1.0, 1e-9, 1e6);
    l.finish();
    c.leader = leader;
  }
  return s;
}

}  // namespace tfc::io
