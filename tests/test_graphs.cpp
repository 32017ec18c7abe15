// Formations over graphs (tfc/graph): the Laplacian's spectrum of the named graphs against
// its closed forms, the refusals of graphs consensus cannot run on, and the consensus laws
// as blocks: first-order disagreement decaying at lambda_2 in simulation, the second-order
// law's rate from its closed loop on each Laplacian mode.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <tfc/graph/consensus.hpp>
#include <tfc/graph/delay_margin.hpp>
#include <tfc/graph/distance_law.hpp>
#include <tfc/graph/rigidity.hpp>
#include <tfc/sim/block_system.hpp>
#include <tfc/sim/exact_simulator.hpp>
#include <tfc/sim/simulator.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_graphs {

using tfc::Graph;

/// A graph that is none of the named ones: a kite (a square with a diagonal) and a tail.
Graph kite() { return Graph(5, {{1, 2}, {1, 3}, {2, 3}, {2, 4}, {3, 4}, {4, 5}}, false); }

std::vector<double> real_parts(const tfc::GraphAnalysis& a) {
  std::vector<double> r;
  for (const auto& x : a.eigenvalues) r.push_back(x.real());
  return r;
}

TEST_CASE("graphs: the named graphs' Laplacian spectra are their closed forms") {
  const double pi = tfc::pi;
  SECTION("ring") {
    const auto a = Graph::ring(8).analyse();
    CHECK(a.connected);
    CHECK(a.lambda2 == Approx(2 - 2 * std::cos(2 * pi / 8)));
    CHECK(a.lambda_max == Approx(4));
    CHECK(a.delay_margin() == Approx(pi / 8));
    CHECK(a.degrees == std::vector<double>(8, 2.0));
  }
  SECTION("chain") {
    const auto a = Graph::chain(6).analyse();
    CHECK(a.lambda2 == Approx(2 - 2 * std::cos(pi / 6)));
    CHECK(a.lambda_max == Approx(2 - 2 * std::cos(5 * pi / 6)));
  }
  SECTION("complete, star, grid") {
    const auto k = Graph::complete(6).analyse();
    CHECK(k.lambda2 == Approx(6));
    CHECK(k.lambda_max == Approx(6));
    const auto s = Graph::star(5).analyse();
    CHECK(real_parts(s)[0] == Approx(0).margin(1e-12));
    CHECK(s.lambda2 == Approx(1));
    CHECK(s.lambda_max == Approx(5));
    CHECK(s.degrees == std::vector<double>{4, 1, 1, 1, 1});
    const auto g = Graph::grid(3, 4).analyse();  // the product of two chains' spectra
    CHECK(g.lambda2 == Approx(2 - 2 * std::cos(pi / 4)));
    CHECK(g.lambda_max == Approx(2 - 2 * std::cos(2 * pi / 3) + 2 - 2 * std::cos(3 * pi / 4)));
  }
  SECTION("k nearest") {
    std::vector<tfc::Point3> line;
    for (int i = 0; i < 6; ++i) line.push_back({double(i * i), 0, 0});  // spaced 1, 3, 5, 7, 9
    const auto g = Graph::k_nearest(line, 1);
    CHECK(g.edges().size() == 5);  // each with its nearest: the chain
    CHECK(g.analyse().connected);
    // k = 2 at x = 0, 1, 4, 9, 16, 25: 0-1, 0-4, 1-4, 4-9, 9-16, 9-25, 16-25.
    CHECK(Graph::k_nearest(line, 2).edges().size() == 7);
  }
  SECTION("weighted and directed") {
    const auto w = Graph(2, {{1, 2, 3.0}}, false).analyse();
    CHECK(w.lambda2 == Approx(6));
    // 1 -> 2 -> 3 (each reads the one before): a spanning tree from 1; L's eigenvalues 0, 1, 1.
    const auto d = Graph(3, {{1, 2}, {2, 3}}, true).analyse();
    CHECK(d.connected);
    CHECK(d.components == std::vector<std::vector<int>>{{1}});
    CHECK(d.lambda2 == Approx(1));
    CHECK(d.degrees == std::vector<double>{0, 1, 1});
  }
}

TEST_CASE("graphs: a graph consensus cannot run on is refused, naming its parts", "[errors]") {
  using Catch::Matchers::Contains;
  const Graph split(5, {{1, 2}, {2, 3}, {4, 5}}, false);
  CHECK_FALSE(split.analyse().connected);
  CHECK_THROWS_WITH(tfc::require_consensus_graph(split, "graph"),
                    Contains("graph: the graph is disconnected: 2 components {1, 2, 3} and {4, 5}"));
  // 1 -> 2 <- 3: vehicles 1 and 3 hear from no one, so no vehicle is heard by all.
  const Graph two_roots(3, {{1, 2}, {3, 2}}, true);
  CHECK_THROWS_WITH(tfc::require_consensus_graph(two_roots, "graph"),
                    Contains("no spanning tree") && Contains("2 groups hear from no one outside them: {1} and {3}"));
  CHECK_THROWS_WITH(Graph(3, {{1, 4}}, false), Contains("edge 1 (1 -> 4): the vehicles are 1..3"));
  CHECK_THROWS_WITH(Graph(3, {{2, 2}}, false), Contains("a vehicle cannot read itself"));
  CHECK_THROWS_WITH(Graph(3, {{1, 2}, {2, 1}}, false), Contains("the edge 1 -- 2 is given twice"));
  CHECK_THROWS_WITH(Graph(3, {{1, 2, -1.0}}, false), Contains("the weight must be > 0, not -1"));
  CHECK_THROWS_WITH(Graph::ring(2), Contains("a ring needs 3 vehicles"));
  tfc::ConsensusConfig c;
  c.positions.assign(5, {});
  CHECK_THROWS_WITH(tfc::consensus_diagram(split, c), Contains("consensus formation: the graph is disconnected"));
  c.positions.assign(4, {});
  CHECK_THROWS_WITH(tfc::consensus_diagram(kite(), c), Contains("4 positions for 5 vehicles"));
}

/// Starts spread out (a fixed pseudo-random layout), in the shape on a circle of radius 5.
tfc::ConsensusConfig spread(int n, tfc::ConsensusConfig::Order order) {
  tfc::ConsensusConfig c;
  c.order = order;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * tfc::pi * i / n;
    c.shape.push_back({5 * std::cos(a), 5 * std::sin(a), 0});
    c.positions.push_back({std::fmod(37.0 * (i + 1), 23.0), std::fmod(11.0 * (i + 3) * (i + 1), 17.0), 0});
  }
  return c;
}

/// The disagreement with the shape: sqrt(sum_i |p_i - delta_i - mean|^2) at every sample.
std::vector<double> disagreement(const tfc::sim::SimulationResult& r, const tfc::ConsensusConfig& c) {
  const int n = int(c.positions.size());
  std::vector<std::vector<double>> p;
  for (int i = 1; i <= n; ++i)
    for (const char* axis : {"_1", "_2"}) p.push_back(r.table.column("uv" + std::to_string(i) + axis));
  std::vector<double> e(p[0].size());
  for (std::size_t k = 0; k < e.size(); ++k) {
    double mx = 0, my = 0;
    for (int i = 0; i < n; ++i) mx += p[std::size_t(2 * i)][k] - c.shape[std::size_t(i)].x, my += p[std::size_t(2 * i + 1)][k] - c.shape[std::size_t(i)].y;
    mx /= n, my /= n;
    double s = 0;
    for (int i = 0; i < n; ++i) {
      const double dx = p[std::size_t(2 * i)][k] - c.shape[std::size_t(i)].x - mx, dy = p[std::size_t(2 * i + 1)][k] - c.shape[std::size_t(i)].y - my;
      s += dx * dx + dy * dy;
    }
    e[k] = std::sqrt(s);
  }
  return e;
}

TEST_CASE("graphs: first-order consensus settles into the shape, its disagreement decaying at lambda_2") {
  // Measured: the slope of ln e over a window after the faster modes have gone (their
  // share below 1e-3), on the exact engine (the diagram is linear) and on CVODE.
  for (const auto& [name, graph] : {std::pair{"ring of 8", Graph::ring(8)}, std::pair{"complete 6", Graph::complete(6)},
                                    std::pair{"kite", kite()}}) {
    INFO(name);
    const auto a = graph.analyse();
    const auto c = spread(graph.vertices(), tfc::ConsensusConfig::Order::first);
    double next = 0;  // the next distinct eigenvalue above lambda_2
    for (const auto& x : a.eigenvalues)
      if (x.real() > a.lambda2 * (1 + 1e-9)) next = next > 0 ? next : x.real();
    const double t1 = next > 0 ? 7 / (next - a.lambda2) : 1 / a.lambda2, t2 = t1 + 3 / a.lambda2;
    tfc::sim::BlockSystem system(tfc::consensus_diagram(graph, c));
    REQUIRE(system.affine());
    tfc::sim::SimulationOptions options(0, t2, t2 / 200);
    options.solver.relative_tolerance = 1e-11, options.solver.absolute_tolerance = 1e-13;
    for (const bool exact : {true, false}) {
      INFO((exact ? "exact" : "CVODE"));
      const auto r = exact ? tfc::sim::simulate_exact(system, options) : tfc::sim::simulate(system, options);
      const auto e = disagreement(r, c);
      const auto t = r.table.column("t");
      const auto k1 = std::size_t(std::lower_bound(t.begin(), t.end(), t1) - t.begin());
      const double rate = std::log(e[k1] / e.back()) / (t.back() - t[k1]);
      CHECK(rate == Approx(tfc::consensus_rate(graph, a, c)).epsilon(0.02));
      CHECK(e.back() < 0.06 * e.front());  // three time constants 1 / lambda_2 at least
    }
  }
}

TEST_CASE("graphs: with one uniform delay, first-order consensus holds exactly below pi / (2 lambda_max)") {
  // At 0.98 and 1.02 times the margin: the disagreement's peak late in the run against its
  // peak early, the slowest-growing mode's e^(Re s T) apart (Re s about +-0.03 to 0.05 there).
  // The delay is sampled (100 periods a delay, realised within half a period either way:
  // 0.5 %); the exact engine runs the ticks.
  for (const auto& [name, graph] : {std::pair{"ring of 8", Graph::ring(8)}, std::pair{"complete 5", Graph::complete(5)},
                                    std::pair{"kite", kite()}}) {
    const auto a = graph.analyse();
    const double margin = a.delay_margin(), T = 400 * margin;
    for (const double share : {0.98, 1.02}) {
      INFO(name << ", delay " << share << " of the margin " << margin << " s");
      auto c = spread(graph.vertices(), tfc::ConsensusConfig::Order::first);
      c.delay = share * margin;
      tfc::sim::BlockSystem system(tfc::consensus_diagram(graph, c));
      const auto r = tfc::sim::simulate_exact(system, tfc::sim::SimulationOptions(0, T, T / 400));
      const auto e = disagreement(r, c);
      const auto peak = [&](double from, double to) {
        return *std::max_element(e.begin() + std::ptrdiff_t(from * 400), e.begin() + std::ptrdiff_t(to * 400));
      };
      const double growth = peak(0.8, 1.0) / peak(0.2, 0.4);
      if (share < 1) CHECK(growth < 0.2);
      else CHECK(growth > 5);
    }
  }
}

TEST_CASE("graphs: consensus with a leader takes the shape about it, a moving one too") {
  // A ring of 6; the leader read by vehicle 1 alone, or by all. Second order: a leader at
  // constant velocity is tracked with no error by every vehicle; first order, with its
  // velocity fed forward to the readers: where every vehicle reads it, or it stands still.
  // The run lasts 20 time constants of the slowest mode: the least eigenvalue mu of the
  // Laplacian grounded at the readers (L + b on their diagonal), -Re s of
  // s^2 + k_d mu s + k_p mu for the second order.
  const auto graph = Graph::ring(6);
  const auto error_at_end = [&](const tfc::ConsensusConfig& c) {
    tfc::sim::BlockSystem system(tfc::consensus_diagram(graph, c));
    REQUIRE(system.affine());
    Eigen::MatrixXd grounded = graph.laplacian();
    for (const int r : c.leader->readers) grounded(r - 1, r - 1) += c.leader->gain;
    double rate = std::numeric_limits<double>::infinity();
    const Eigen::VectorXd modes = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(grounded).eigenvalues();
    for (const double mu : modes) {
      if (c.order == tfc::ConsensusConfig::Order::first) rate = std::min(rate, mu);
      else {
        const std::complex<double> b = c.kd * mu, root = (-b + std::sqrt(b * b - 4.0 * c.kp * mu)) / 2.0;
        rate = std::min(rate, -root.real());
      }
    }
    const double T = 20 / rate;
    const auto r = tfc::sim::simulate_exact(system, tfc::sim::SimulationOptions(0, T, 1));
    const tfc::Point3 leader = c.leader->position + T * c.leader->velocity;
    CHECK(r.table.column("leader_1").back() == Approx(leader.x));
    double worst = 0;
    for (int i = 1; i <= 6; ++i) {
      const double ex = r.table.column("uv" + std::to_string(i) + "_1").back() - leader.x - c.shape[std::size_t(i - 1)].x;
      const double ey = r.table.column("uv" + std::to_string(i) + "_2").back() - leader.y - c.shape[std::size_t(i - 1)].y;
      worst = std::max(worst, std::hypot(ex, ey));
    }
    return worst;
  };
  using Order = tfc::ConsensusConfig::Order;
  auto second = spread(6, Order::second);
  second.kd = 1.5;
  second.leader = tfc::ConsensusConfig::Leader{{3, -2, 0}, {1.5, 0.5, 0}, {1}, 1.0};
  CHECK(error_at_end(second) < 1e-6);
  auto first = spread(6, Order::first);
  first.leader = tfc::ConsensusConfig::Leader{{3, -2, 0}, {0, 0, 0}, {1}, 1.0};
  CHECK(error_at_end(first) < 1e-6);
  first.leader->velocity = {1.5, 0.5, 0};
  first.leader->readers = {1, 2, 3, 4, 5, 6};
  CHECK(error_at_end(first) < 1e-6);
  first.leader->readers = {1};  // the others do not know its velocity: they lag
  CHECK(error_at_end(first) > 0.1);

  using Catch::Matchers::Contains;
  first.leader->readers = {};
  CHECK_THROWS_WITH(tfc::consensus_diagram(graph, first), Contains("the leader needs a reader and a gain > 0"));
  first.leader->readers = {7};
  CHECK_THROWS_WITH(tfc::consensus_diagram(graph, first), Contains("the leader's reader 7 is not a vehicle 1..6"));
}

TEST_CASE("graphs: the second-order law's rate is its closed loop's on each Laplacian mode") {
  // The least -Re s of s^2 + k_d lambda s + k_p lambda over the modes, against the
  // eigenvalues of the diagram's composed A (all 4n of them: zero on the consensus modes of
  // the two axes, p and v each) on three graphs, and in simulation on the complete graph,
  // whose modes share one lambda.
  for (const auto& [name, graph] : {std::pair{"ring of 6", Graph::ring(6)}, std::pair{"star of 5", Graph::star(5)},
                                    std::pair{"kite", kite()}}) {
    INFO(name);
    auto c = spread(graph.vertices(), tfc::ConsensusConfig::Order::second);
    c.kp = 1, c.kd = 0.8;
    const auto A = tfc::consensus_diagram(graph, c).linear()->A;
    const Eigen::VectorXcd s = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
    std::vector<double> re(std::size_t(s.size()));
    for (Eigen::Index k = 0; k < s.size(); ++k) re[std::size_t(k)] = s(k).real();
    std::sort(re.begin(), re.end());
    // The consensus modes are Jordan blocks of 0 (p drifts with v): computed within sqrt(eps).
    CHECK(re.back() == Approx(0).margin(1e-6));
    CHECK(re[re.size() - 4] == Approx(0).margin(1e-6));
    CHECK(-re[re.size() - 5] == Approx(tfc::consensus_rate(graph, c)).epsilon(1e-9));
  }
  auto c = spread(5, tfc::ConsensusConfig::Order::second);
  c.kp = 1, c.kd = 1;  // lambda = 5: s^2 + 5 s + 5, s = -1.382 and -3.618
  const auto a = Graph::complete(5).analyse();
  CHECK(tfc::consensus_rate(Graph::complete(5), a, c) == Approx((5 - std::sqrt(5.0)) / 2));
  tfc::sim::BlockSystem system(tfc::consensus_diagram(Graph::complete(5), c));
  tfc::sim::SimulationOptions options(0, 8, 1);
  const auto e = disagreement(tfc::sim::simulate_exact(system, options), c);
  CHECK(std::log(e[5] / e[8]) / 3 == Approx(tfc::consensus_rate(Graph::complete(5), a, c)).epsilon(0.02));
}

TEST_CASE("graphs: a shape is rigid by its rigidity matrix's rank, and a flexible one is refused naming its flex", "[errors]") {
  using Catch::Matchers::Contains;
  using P = tfc::Point3;
  const std::vector<P> square{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const auto ring = tfc::analyse_rigidity(Graph::ring(4), square, 2);  // a square shears
  CHECK(ring.rank == 4);
  CHECK(ring.needed == 5);
  CHECK_FALSE(ring.rigid);
  CHECK(ring.moved == std::vector<int>{1, 2, 3, 4});
  CHECK((tfc::rigidity_matrix(Graph::ring(4), square, 2) * ring.flex).norm() < 1e-12);  // keeps every length
  auto braced = Graph::ring(4).edges();
  braced.push_back({1, 3});
  CHECK(tfc::analyse_rigidity(Graph(4, braced, false), square, 2).rigid);  // with a diagonal
  // Three in a row, all three edges: the middle one flexes across the line.
  const auto row = tfc::analyse_rigidity(Graph::complete(3), {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, 2);
  CHECK(row.rank == 2);
  CHECK(row.moved == std::vector<int>{2});
  // K(3,3) with its parts on two lines: 9 = 2n - 3 edges, flexible; moved off the lines, rigid.
  std::vector<tfc::GraphEdge> k33;
  for (int i = 1; i <= 3; ++i)
    for (int j = 4; j <= 6; ++j) k33.push_back({i, j});
  const Graph bipartite(6, k33, false);
  std::vector<P> lines{{0, 0, 0}, {1, 0, 0}, {3, 0, 0}, {0, 1, 0}, {2, 1, 0}, {5, 1, 0}};
  const auto on_lines = tfc::analyse_rigidity(bipartite, lines, 2);
  CHECK(on_lines.rank == 8);
  CHECK_FALSE(on_lines.rigid);
  lines[2].y = 0.4, lines[5].y = 1.7;
  CHECK(tfc::analyse_rigidity(bipartite, lines, 2).rigid);
  // In space: a tetrahedron is rigid (3n - 6 = 6), a triangle is (3 lengths for 3 points).
  const auto tetra = tfc::analyse_rigidity(Graph::complete(4), {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, 3);
  CHECK(tetra.rank == 6);
  CHECK(tetra.rigid);
  CHECK(tfc::analyse_rigidity(Graph::complete(3), {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 3).rigid);

  tfc::DistanceFormationConfig c;
  c.shape = square;
  c.positions = square;
  CHECK_THROWS_WITH(tfc::distance_diagram(Graph::ring(4), c),
                    Contains("distance formation: the shape is not rigid: its rigidity matrix has rank 4 of the 5 needed "
                             "(2n - 3); a flex that keeps every edge's length moves vehicles {1, 2, 3, 4}"));
}

TEST_CASE("graphs: the distance-based gradient law brings a rigid shape's lengths to their targets") {
  // A braced square of side 4 from a start 20 degrees turned, moved and pulled out of shape.
  const std::vector<tfc::Point3> shape{{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}};
  auto edges = Graph::ring(4).edges();
  edges.push_back({1, 3});
  const Graph graph(4, edges, false);
  tfc::DistanceFormationConfig c;
  c.shape = shape;
  c.gain = 0.05;
  const double turn = 20 * tfc::pi / 180;
  const double pull[4][2] = {{0.3, -0.2}, {-0.4, 0.1}, {0.2, 0.5}, {-0.1, -0.3}};
  for (int i = 0; i < 4; ++i) {
    const auto& p = shape[std::size_t(i)];
    c.positions.push_back({std::cos(turn) * p.x - std::sin(turn) * p.y + 10 + pull[i][0],
                           std::sin(turn) * p.x + std::cos(turn) * p.y - 3 + pull[i][1], 0});
  }
  tfc::sim::BlockSystem system(tfc::distance_diagram(graph, c));
  CHECK_FALSE(system.affine());  // nonlinear: CVODE runs it
  tfc::sim::SimulationOptions options(0, 40, 1);
  options.solver.relative_tolerance = 1e-10, options.solver.absolute_tolerance = 1e-12;
  const auto r = tfc::sim::simulate(system, options);
  const auto at = [&](int i) {
    return tfc::Point3{r.table.column("uv" + std::to_string(i) + "_1").back(), r.table.column("uv" + std::to_string(i) + "_2").back(), 0};
  };
  for (const auto& e : graph.edges()) {
    INFO(e.from << " -- " << e.to);
    CHECK(norm(at(e.from) - at(e.to)) == Approx(norm(shape[std::size_t(e.from - 1)] - shape[std::size_t(e.to - 1)])).epsilon(1e-6));
  }
  CHECK(norm(at(2) - at(4)) == Approx(4 * std::sqrt(2.0)).epsilon(1e-6));  // the other diagonal too: the shape itself
}

}  // namespace tfc_test_graphs

namespace tfc_test_graphs {

TEST_CASE("graphs: a large consensus formation runs on the exact engine's sparse flow, to its closed form") {
  // 150 vehicles (300 states: past sim::dense_states) on their 4 nearest
  // places in a 10 x 15 grid: A is read off the diagram through its Jacobian's pattern,
  // never composed dense, and the state advanced by the action of its exponential.
  // Held against the closed form of first-order consensus, p(t) - delta = e^{-L t}
  // (p(0) - delta) on each axis, from L's eigenvectors; and with a delay (its ticks are
  // scheduled events, each a new b) against CVODE.
  std::vector<tfc::Point3> places;
  for (int i = 0; i < 150; ++i) places.push_back({10.0 * (i % 15), -10.0 * (i / 15), 0});
  const auto graph = Graph::k_nearest(places, 4);
  tfc::ConsensusConfig c;
  c.shape = places;
  for (int i = 0; i < 150; ++i)
    c.positions.push_back(places[std::size_t(i)] + tfc::Point3{std::fmod(7.3 * i, 5.0) - 2.5, std::fmod(3.1 * i * i, 5.0) - 2.5, 0});
  tfc::sim::BlockSystem system(tfc::consensus_diagram(graph, c));
  REQUIRE(tfc::sim::exact_runs_sparse(system));
  const double T = 40;
  const auto r = tfc::sim::simulate_exact(system, tfc::sim::SimulationOptions(0, T, 4));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(graph.laplacian());
  const Eigen::MatrixXd flow = eig.eigenvectors() * (-T * eig.eigenvalues()).array().exp().matrix().asDiagonal() *
                               eig.eigenvectors().transpose();
  double worst = 0, scale = 0;
  for (const int axis : {0, 1}) {
    Eigen::VectorXd start(150);
    for (int i = 0; i < 150; ++i) {
      const tfc::Point3 d = c.positions[std::size_t(i)] - places[std::size_t(i)];
      start(i) = axis == 0 ? d.x : d.y;
    }
    const Eigen::VectorXd expected = flow * start;
    for (int i = 0; i < 150; ++i) {
      const double place = axis == 0 ? places[std::size_t(i)].x : places[std::size_t(i)].y;
      const double got = r.table.column("uv" + std::to_string(i + 1) + (axis == 0 ? "_1" : "_2")).back() - place;
      worst = std::max(worst, std::abs(got - expected(i)));
      scale = std::max(scale, std::abs(place) + std::abs(start(i)));
    }
  }
  CHECK(worst < 1e-12 * scale);  // measured 1.9e-11 m on positions of up to 140 m + 2.5 m: rounding
  CHECK(r.stats.solver.steps == 0);

  c.delay = 0.5 * graph.analyse().delay_margin();
  c.delay_samples = 10;
  tfc::sim::BlockSystem delayed(tfc::consensus_diagram(graph, c));
  tfc::sim::SimulationOptions options(0, 10, 0.5);
  const auto exact = tfc::sim::simulate_exact(delayed, options);
  options.solver.relative_tolerance = 1e-10, options.solver.absolute_tolerance = 1e-12;
  const auto cvode = tfc::sim::simulate(delayed, options);
  CHECK(exact.stats.scheduled_events == cvode.stats.scheduled_events);
  CHECK(exact.stats.scheduled_events > 100);
  worst = 0;
  for (int i = 1; i <= 150; ++i)
    for (const char* axis : {"_1", "_2"}) {
      const auto a = exact.table.column("uv" + std::to_string(i) + axis), b = cvode.table.column("uv" + std::to_string(i) + axis);
      for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
    }
  CHECK(worst < 1e-9);  // measured 2.8e-13 m
}

}  // namespace tfc_test_graphs

namespace tfc_test_graphs {

TEST_CASE("graphs: a bounded command keeps within its limit and still reaches the shape") {
  // First-order consensus on a ring of 8 from the spread start, its commands (speeds)
  // bounded at 2 m/s, direction kept (as the point masses bound their thrust): no longer
  // linear, so CVODE runs it. Every sample's command within the bound; the disagreement
  // still decays (each vehicle still moves toward its neighbours' average), later than
  // unbounded.
  auto c = spread(8, tfc::ConsensusConfig::Order::first);
  const auto free_run = [&](const tfc::ConsensusConfig& config) {
    tfc::sim::BlockSystem system(tfc::consensus_diagram(Graph::ring(8), config));
    tfc::sim::SimulationOptions options(0, 60, 0.1);
    options.solver.relative_tolerance = 1e-9, options.solver.absolute_tolerance = 1e-11;
    return std::pair{system.affine(), tfc::sim::simulate(system, options)};
  };
  const auto [free_affine, unbounded] = free_run(c);
  c.command_limit = 2;
  const auto [bounded_affine, bounded] = free_run(c);
  CHECK(free_affine);
  CHECK_FALSE(bounded_affine);
  double peak = 0;
  for (int i = 1; i <= 8; ++i) {
    const auto ux = bounded.table.column("u" + std::to_string(i) + "_1"), uy = bounded.table.column("u" + std::to_string(i) + "_2");
    for (std::size_t k = 0; k < ux.size(); ++k) peak = std::max(peak, std::hypot(ux[k], uy[k]));
  }
  CHECK(peak <= 2 * (1 + 1e-12));
  CHECK(peak >= 2 * (1 - 1e-12));  // the start is far enough for the bound to hold some
  const auto e_free = disagreement(unbounded, c), e_bounded = disagreement(bounded, c);
  CHECK(e_bounded.back() < 1e-6 * e_bounded.front());
  const auto settled = [](const std::vector<double>& e) {  // the first sample below 1 % of the start
    return std::size_t(std::find_if(e.begin(), e.end(), [&](double x) { return x < 0.01 * e.front(); }) - e.begin());
  };
  CHECK(settled(e_bounded) > settled(e_free) + 20);  // over 2 s later
  CHECK_THROWS_WITH([&] {
    c.command_limit = 0;
    (void)tfc::consensus_diagram(Graph::ring(8), c);
  }(), Catch::Matchers::Contains("the command limit must be > 0, not 0"));
}

}  // namespace tfc_test_graphs

namespace tfc_test_graphs {

TEST_CASE("graphs: a delay on what the vehicles read of the others alone leaves first-order consensus stable") {
  // The bound pi / (2 lambda_max) is the uniform delay's, own states included. Delayed on
  // the neighbours' states alone (the network's delay), first-order consensus over an
  // undirected graph holds at any delay (Moreau 2004): on the kite, at 1.5 and 5 times the
  // bound, the disagreement decays; at 1.5 times with its own states delayed too, it grows.
  const auto graph = kite();
  const double margin = graph.analyse().delay_margin();
  const auto growth = [&](double share, bool own) {
    auto c = spread(graph.vertices(), tfc::ConsensusConfig::Order::first);
    c.delay = share * margin;
    c.delay_samples = 20;
    c.delay_own_states = own;
    tfc::sim::BlockSystem system(tfc::consensus_diagram(graph, c));
    const double T = 200 * margin;
    const auto e = disagreement(tfc::sim::simulate_exact(system, tfc::sim::SimulationOptions(0, T, T / 400)), c);
    const auto peak = [&](double from, double to) {
      return *std::max_element(e.begin() + std::ptrdiff_t(from * 400), e.begin() + std::ptrdiff_t(to * 400));
    };
    return peak(0.8, 1.0) / peak(0.2, 0.4);
  };
  CHECK(growth(1.5, false) < 1e-3);
  CHECK(growth(5, false) < 0.2);
  CHECK(growth(1.5, true) > 1e3);
}

}  // namespace tfc_test_graphs

namespace tfc_test_graphs {

TEST_CASE("graphs: a delay on what the vehicles read of the others breaks second-order consensus at the margin found") {
  // tfc::neighbour_delay_margin scans the frequencies where a mode of the delayed loop meets
  // the unit circle. Held in simulation, with a leader at rest heard by vehicle 1: at 0.9 of
  // the margin the error with the shape decays, at 1.1 it grows. The path's modes come in
  // pairs mu, -mu (a bipartite graph): the margin is the smaller delay of the two.
  using Order = tfc::ConsensusConfig::Order;
  struct Case {
    const char* name;
    Graph graph;
    double kd;
    double margin;  // as found once; within 1 % of the runs' edge below
  };
  const std::vector<Case> cases{{"path of 4", Graph::chain(4), 1.0, 1.53272},
                                {"ring of 5", Graph::ring(5), 0.5, 0.948451},
                                {"kite", kite(), 0.5, 0.0}};
  for (const auto& k : cases) {
    INFO(k.name);
    auto c = spread(k.graph.vertices(), Order::second);
    c.kp = 1, c.kd = k.kd;
    c.leader = tfc::ConsensusConfig::Leader{{0, 0, 0}, {0, 0, 0}, {1}, 1.0};
    const double margin = tfc::neighbour_delay_margin(k.graph, c);
    REQUIRE(std::isfinite(margin));
    if (k.margin > 0) CHECK(margin == Approx(k.margin).epsilon(1e-4));
    const auto growth = [&](double share) {
      c.delay = share * margin, c.delay_samples = 40, c.delay_own_states = false;
      tfc::sim::BlockSystem system(tfc::consensus_diagram(k.graph, c));
      const double T = 150 * c.delay;
      const auto r = tfc::sim::simulate_exact(system, tfc::sim::SimulationOptions(0, T, T / 400));
      std::vector<double> e(r.table.column("t").size(), 0.0);
      for (int i = 1; i <= k.graph.vertices(); ++i)
        for (int axis = 1; axis <= 2; ++axis) {
          const auto p = r.table.column("uv" + std::to_string(i) + "_" + std::to_string(axis));
          const double place = axis == 1 ? c.shape[std::size_t(i - 1)].x : c.shape[std::size_t(i - 1)].y;
          for (std::size_t j = 0; j < e.size(); ++j) e[j] += (p[j] - place) * (p[j] - place);
        }
      const auto peak = [&](double from, double to) {
        return std::sqrt(*std::max_element(e.begin() + std::ptrdiff_t(from * 400), e.begin() + std::ptrdiff_t(to * 400)));
      };
      return peak(0.8, 1.0) / peak(0.2, 0.4);
    };
    CHECK(growth(0.9) < 0.2);
    CHECK(growth(1.1) > 1.2);
  }
  // First order over an undirected graph: no delay on the others breaks it (Moreau 2004).
  auto first = spread(8, Order::first);
  first.leader = tfc::ConsensusConfig::Leader{{0, 0, 0}, {0, 0, 0}, {1}, 1.0};
  CHECK(std::isinf(tfc::neighbour_delay_margin(Graph::ring(8), first)));
  // Nobody reads anyone: no delay in the loop.
  CHECK(std::isinf(tfc::neighbour_delay_margin(Eigen::MatrixXd::Identity(3, 3), Order::second)));
  CHECK_THROWS_WITH(tfc::neighbour_delay_margin(Eigen::MatrixXd::Zero(2, 3), Order::second),
                    Catch::Matchers::Contains("M is 2 x 3, not square"));
}

}  // namespace tfc_test_graphs
