// The block layer: diagrams (ports checked by name and size, algebraic loops, nesting,
// the composed linear model, independent parts), and diagrams run on every engine.
#include <algorithm>
#include <tfc/control/lqr.hpp>
#include <tfc/control/servo_feedback.hpp>
#include <tfc/control/state_feedback.hpp>
#include <tfc/core/state_space.hpp>
#include <tfc/sim/block_system.hpp>
#include <tfc/sim/diagram_dot.hpp>
#include <tfc/sim/diagram_part.hpp>
#include <tfc/sim/engine.hpp>
#include <tfc/sim/run_by_parts.hpp>
#include <tfc/sim/exact_simulator.hpp>
#include <tfc/sim/signal_source.hpp>
#include <tfc/sim/simulator.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_blocks {

using tfc::ErrorCode;
using tfc::sim::BlockContext;
using tfc::sim::DiagramBuilder;
using tfc::sim::PortInfo;

using Scalar1 = Eigen::Matrix<double, 1, 1>;
tfc::StateSpace<double, 1, 1, 1> integrator(double x0 = 0) {
  tfc::StateSpace<double, 1, 1, 1> s(Scalar1::Zero(), Scalar1::Ones(), Scalar1::Ones(), Scalar1::Zero());
  s.x0 << x0;
  return s;
}
tfc::StateSpace<double, 0, 1, 1> gain(double k) {
  return {Eigen::Matrix<double, 0, 0>(), Eigen::Matrix<double, 0, 1>(), Eigen::Matrix<double, 1, 0>(), Scalar1::Constant(k)};
}
/// `plant` under u = -K x, its output y exported as `output`.
template <typename Plant>
tfc::sim::BlockSystem lqr_loop(const Plant& plant, const Eigen::MatrixXd& K, const std::string& output) {
  DiagramBuilder loop;
  loop.add("plant", plant);
  loop.add("lqr", tfc::state_feedback(K));
  loop.connect("plant.x", "lqr.x");
  loop.connect("lqr.u", "plant.u");
  loop.export_output("plant.y", output);
  return tfc::sim::BlockSystem(loop.build());
}

/// A zero-order hold: samples its input every `period` s and holds it (a discrete state).
class Hold final : public tfc::sim::Block {
 public:
  explicit Hold(double period) : period_(period) {}
  std::vector<PortInfo> input_ports() const override { return {{"u", 1}}; }
  std::vector<PortInfo> output_ports() const override { return {{"y", 1}}; }
  Eigen::Index discrete_size() const override { return 1; }
  double period() const override { return period_; }
  bool feeds_through() const override { return false; }
  void initial_state(double*, double* xd) const override { xd[0] = 1; }  // the sample at t = 0
  void output(const BlockContext& c, double* y) const override { y[0] = c.xd[0]; }
  void update(const BlockContext& c, double* next) const override { next[0] = c.u[0][0]; }
  std::optional<tfc::sim::LinearModel> linear() const override {  // y = xd: the constant of the output
    return tfc::sim::LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 1), Eigen::MatrixXd(1, 0),
                                 Eigen::MatrixXd::Zero(1, 1)};
  }

 private:
  double period_;
};

/// A relay with hysteresis: +1 until its input rises through 1, then -1 until it falls
/// through -1 (root functions u - 1 rising, u + 1 falling).
class Relay final : public tfc::sim::Block {
 public:
  std::vector<PortInfo> input_ports() const override { return {{"u", 1}}; }
  std::vector<PortInfo> output_ports() const override { return {{"y", 1}}; }
  Eigen::Index discrete_size() const override { return 1; }
  bool feeds_through() const override { return false; }
  void initial_state(double*, double* xd) const override { xd[0] = 1; }
  void output(const BlockContext& c, double* y) const override { y[0] = c.xd[0]; }
  int root_count() const override { return 2; }
  void roots(const BlockContext& c, double* g) const override {
    g[0] = c.u[0][0] - 1;
    g[1] = c.u[0][0] + 1;
  }
  std::vector<int> root_directions() const override { return {1, -1}; }
  int on_roots(const BlockContext&, double*, double* xd, const int* crossed) override {
    xd[0] = crossed[0] ? -1 : crossed[1] ? 1 : xd[0];
    return 1;
  }
  std::optional<tfc::sim::LinearModel> linear() const override {
    return tfc::sim::LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 1), Eigen::MatrixXd(1, 0),
                                 Eigen::MatrixXd::Zero(1, 1)};
  }
};

TEST_CASE("diagram: ports are checked by name and size where they are connected") {
  DiagramBuilder b;
  b.add("plant", tfc::StateSpace<double, 2, 1, 1>(Eigen::Matrix2d::Zero(), Eigen::Vector2d::Ones(),
                                                   Eigen::RowVector2d::Ones(), Scalar1::Zero()));
  b.add("law", gain(2));
  REQUIRE_TFC_ERROR(b.connect("plant.x", "law.u"), ErrorCode::dimension_mismatch,
                    "'plant.x' gives 2 values, 'law.u' takes 1");
  REQUIRE_TFC_ERROR(b.connect("plant.z", "law.u"), ErrorCode::invalid_argument,
                    "block 'plant' has no output port 'z' (its outputs: 'y', 'x')");
  REQUIRE_TFC_ERROR(b.connect("pump.y", "law.u"), ErrorCode::invalid_argument, "no block 'pump'");
  REQUIRE_TFC_ERROR(b.connect("plant", "law.u"), ErrorCode::invalid_argument, "'plant' names no port");
  REQUIRE_TFC_ERROR(b.add("law", gain(1)), ErrorCode::invalid_argument, "two blocks named 'law'");
  REQUIRE_TFC_ERROR(b.add("a.b", gain(1)), ErrorCode::invalid_argument, "letters, digits");
  b.connect("plant.y", "law.u");
  REQUIRE_TFC_ERROR(b.connect("plant.y", "law.u"), ErrorCode::invalid_argument, "'law.u' is connected twice");
  REQUIRE_TFC_ERROR(b.build(), ErrorCode::invalid_argument, "the input 'plant.u' is connected to nothing");
}

TEST_CASE("diagram: an algebraic loop is refused, naming its blocks") {
  DiagramBuilder b;
  b.add("a", gain(0.5));
  b.add("b", gain(0.5));
  b.add("plant", integrator());
  b.connect("a.y", "b.u");
  b.connect("b.y", "a.u");
  b.connect("a.y", "plant.u");
  REQUIRE_TFC_ERROR(b.build(), ErrorCode::invalid_argument, "algebraic loop");
  DiagramBuilder c;
  c.add("a", gain(0.5));
  c.add("b", gain(0.5));
  c.connect("a.y", "b.u");
  c.connect("b.y", "a.u");
  try {
    c.build();
    FAIL("no error");
  } catch (const tfc::Error& e) {
    const std::string m = e.what();
    CHECK_THAT(m, Catch::Matchers::Contains("'a'") && Catch::Matchers::Contains("'b'"));
  }
  // Through a block without feedthrough (the integrator) a loop is no algebraic loop.
  DiagramBuilder d;
  d.add("k", gain(-1));
  d.add("plant", integrator(1));
  d.connect("plant.y", "k.u");
  d.connect("k.y", "plant.u");
  CHECK_NOTHROW(d.build());
}

/// x' = A x + B u, u = -K x for a 2-state plant; the diagram and its linear model.
struct Loop {
  Eigen::Matrix2d A = (Eigen::Matrix2d() << 0, 1, -2, -0.5).finished();
  Eigen::Vector2d B{0, 1};
  Eigen::RowVector2d K{3, 1.5};
  tfc::sim::Diagram diagram(bool nested) const {
    tfc::StateSpace<double, 2, 1, 1> plant(A, B, Eigen::RowVector2d(1, 0), Scalar1::Zero());
    plant.x0 << 1, 0;
    DiagramBuilder inner;
    inner.add("plant", plant);
    inner.add("law", tfc::state_feedback(K));
    inner.connect("plant.x", "law.x");
    inner.connect("law.u", "plant.u");
    inner.export_output("plant.y", "y");
    inner.export_output("law.u", "u");
    if (!nested) return inner.build();
    DiagramBuilder outer;  // the loop inside a diagram, beside a second, independent one
    outer.add("loop", inner.build());
    outer.add("k", gain(-1));
    outer.add("other", integrator(2));
    outer.connect("other.y", "k.u");
    outer.connect("k.y", "other.u");
    outer.export_output("loop.y", "y");
    outer.export_output("loop.u", "u");
    outer.export_output("other.y", "z");
    return outer.build();
  }
};

TEST_CASE("diagram: the composed linear model is the closed loop's") {
  const Loop loop;
  const auto d = loop.diagram(false);
  const auto model = d.linear();
  REQUIRE(model);
  const Eigen::Matrix2d closed = loop.A - loop.B * loop.K;
  CHECK((model->A - closed).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(model->C.rows() == 2);
  CHECK((model->C.row(1) + loop.K).cwiseAbs().maxCoeff() < 1e-15);  // the exported u = -K x
  CHECK(model->B.cols() == 0);
  // A series of two blocks with an exported input: y = C2 (s - A2)^-1 B2 (C1 x1 + D1 w) + ...
  DiagramBuilder s;
  s.add("first", tfc::StateSpace<double, 1, 1, 1>(Scalar1::Constant(-1), Scalar1::Constant(2), Scalar1::Constant(3),
                                                   Scalar1::Constant(0.5)));
  s.add("second", tfc::StateSpace<double, 1, 1, 1>(Scalar1::Constant(-4), Scalar1::Constant(1), Scalar1::Constant(1),
                                                    Scalar1::Constant(0.25)));
  s.connect("first.y", "second.u");
  s.export_input("first.u", "w");
  s.export_output("second.y", "y");
  const auto series = s.build();
  CHECK(series.feeds_through());
  const auto m = series.linear();
  REQUIRE(m);
  const Eigen::Matrix2d A = (Eigen::Matrix2d() << -1, 0, 3, -4).finished();  // x2' = -4 x2 + 3 x1 + 0.5 w
  CHECK((m->A - A).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((m->B - Eigen::Vector2d(2, 0.5)).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((m->C - Eigen::RowVector2d(0.25 * 3, 1)).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(m->D(0, 0) == Approx(0.125));
}

TEST_CASE("diagram: nested diagrams run as the flat one, and independent parts are found") {
  const Loop loop;
  tfc::sim::BlockSystem flat(loop.diagram(false)), nested(loop.diagram(true));
  const auto& d = dynamic_cast<const tfc::sim::Diagram&>(nested.block());
  CHECK(d.independent_parts() == std::vector<int>{2, 1});
  CHECK(nested.jacobian_blocks() == std::vector<int>{2, 1});
  CHECK(flat.jacobian_blocks().empty());
  CHECK(d.dependencies()[d.index_of("other")] == std::vector<int>{int(d.index_of("other"))});
  CHECK(nested.output_names() == std::vector<std::string>{"y", "u", "z"});
  const tfc::sim::SimulationOptions options(0, 5, 0.5);
  const auto a = tfc::sim::simulate(flat, options), b = tfc::sim::simulate(nested, options);
  const auto ya = a.table.column("y"), yb = b.table.column("y"), z = b.table.column("z");
  REQUIRE(ya.size() == yb.size());
  for (std::size_t i = 0; i < ya.size(); ++i) {
    CHECK(ya[i] == Approx(yb[i]).margin(1e-12));
    CHECK(z[i] == Approx(2 * std::exp(-0.5 * double(i))).epsilon(1e-6));
  }
  // The exact engine takes the declared A and agrees with CVODE.
  REQUIRE(nested.affine());
  const auto e = tfc::sim::simulate_exact(nested, options);
  const auto ye = e.table.column("y");
  for (std::size_t i = 0; i < ya.size(); ++i) CHECK(ye[i] == Approx(yb[i]).margin(1e-7));
}

TEST_CASE("diagram: drawn as Graphviz text from its own connections") {
  const Loop loop;
  const auto d = loop.diagram(true);
  const auto dot = tfc::sim::to_dot(d, "a \"quoted\" title\n");
  CHECK_THAT(dot, Catch::Matchers::StartsWith("digraph \"a \\\"quoted\\\" title\" {"));  // escaped, newline dropped
  CHECK_THAT(dot, Catch::Matchers::Contains("\"other\" -> \"k\" [label=\"y -> u (1)\"]"));
  CHECK_THAT(dot, Catch::Matchers::Contains("\"loop\" -> \"out:y\" [label=\"y -> y (1)\"]"));
  CHECK_THAT(dot, Catch::Matchers::Contains("\"loop\" [label=\"loop\\n2 states\\nlinear\"]"));
  CHECK(d.connections().size() == 5);
}

TEST_CASE("diagram: reconnect re-wires an input between events, its dependencies anew, and refuses what breaks it", "[errors]") {
  // x1' = 1, x2' = x1, x3' = g(x1) with g = 3 x (a gain), and x5' = 1 apart; then g reads x2.
  DiagramBuilder b;
  b.add("one", tfc::sim::SignalSource(std::make_shared<tfc::sim::Constant>(1.0)));
  b.add("x1", integrator());
  b.add("x2", integrator());
  b.add("g", gain(3));
  b.add("g2", gain(-1));
  b.add("x3", integrator());
  b.add("x5", integrator());
  tfc::StateSpace<double, 2, 1, 2> pair(Eigen::Matrix2d::Zero(), Eigen::Vector2d::Ones(), Eigen::Matrix2d::Identity(),
                                        Eigen::Vector2d::Zero());
  b.add("pair", pair);
  b.connect("one.y", "x1.u");
  b.connect("x1.y", "x2.u");
  b.connect("x1.y", "g.u");
  b.connect("g.y", "g2.u");
  b.connect("g2.y", "x3.u");
  b.connect("one.y", "x5.u");
  b.connect("one.y", "pair.u");
  auto d = b.build();
  REQUIRE(d.independent_parts().size() == 3);  // {x1, x2, x3}, {x5}, {pair}
  const auto at = [&](const std::string& name) { return std::size_t(d.state_offset(d.index_of(name))); };
  std::vector<double> x(std::size_t(d.state_size()), 0.0), dx(x.size());
  x[at("x1")] = 2, x[at("x2")] = 5;
  const auto x3_rate = [&] {
    d.derivatives({0.0, x.data()}, dx.data());
    return dx[at("x3")];
  };
  const auto depends = [&](const std::string& name) {
    std::vector<std::string> names;
    for (int j : d.dependencies()[d.index_of(name)]) names.push_back(d.block_name(std::size_t(j)));
    return names;
  };
  CHECK(x3_rate() == -6);
  CHECK(depends("x3") == std::vector<std::string>{"x1", "x3"});

  d.reconnect({{"x2.y", "g.u"}});
  CHECK(x3_rate() == -15);
  CHECK(depends("x3") == std::vector<std::string>{"x2", "x3"});
  CHECK(std::count_if(d.connections().begin(), d.connections().end(),
                      [](const auto& c) { return c.from == "x2.y" && c.to == "g.u"; }) == 1);
  const auto pattern = tfc::sim::jacobian_pattern(d);
  CHECK(pattern.offsets.back() == d.state_size());
  CHECK(pattern.depends.size() == 5);  // x1, x2, x3, x5, pair

  // Refused, each leaving the diagram as it was: a loop through the gains, another size,
  // another part, a port that is not there.
  CHECK_THROWS_WITH(d.reconnect({{"g2.y", "g.u"}}), Catch::Matchers::Contains("algebraic loop") &&
                                                       Catch::Matchers::Contains("'g'") && Catch::Matchers::Contains("'g2'"));
  CHECK_THROWS_WITH(d.reconnect({{"pair.y", "g.u"}}), Catch::Matchers::Contains("'pair.y' gives 2 values, 'g.u' takes 1"));
  CHECK_THROWS_WITH(d.reconnect({{"x5.y", "g.u"}}),
                    Catch::Matchers::Contains("join the independent parts of 'x5' and 'x3'"));
  CHECK_THROWS_WITH(d.reconnect({{"x2.z", "g.u"}}), Catch::Matchers::Contains("'x2.z' names no output port"));
  CHECK(x3_rate() == -15);
  CHECK(depends("x3") == std::vector<std::string>{"x2", "x3"});
  // Several at once: a change that is a loop only halfway through is not one.
  d.reconnect({{"g2.y", "g.u"}, {"x1.y", "g2.u"}, {"g.y", "x3.u"}});
  CHECK(x3_rate() == -6);
  CHECK(depends("x3") == std::vector<std::string>{"x1", "x3"});
}

TEST_CASE("block system: a block with an input left open is refused") {
  REQUIRE_TFC_ERROR(tfc::sim::BlockSystem(integrator()), ErrorCode::invalid_argument, "the input 'u' left open");
}

TEST_CASE("diagram: a sampled block holds its value between its ticks, on both engines") {
  // x' = u_held, u = -x sampled every 0.5 s: x(k T) = (1 - T)^k.
  const double T = 0.5;
  DiagramBuilder b;
  b.add("plant", integrator(1));
  b.add("minus", gain(-1));
  b.add("hold", Hold(T));
  b.connect("plant.y", "minus.u");
  b.connect("minus.y", "hold.u");
  b.connect("hold.y", "plant.u");
  b.export_output("plant.y", "x");
  tfc::sim::BlockSystem system(b.build());
  // The hold's own initial state (1) is replaced by its sample at t = 0, -x(0) = -1.
  const tfc::sim::SimulationOptions options(0, 3, T);
  for (const bool exact : {false, true}) {
    const auto r = exact ? tfc::sim::simulate_exact(system, options) : tfc::sim::simulate(system, options);
    const auto x = r.table.column("x");
    INFO((exact ? "exact" : "CVODE"));
    REQUIRE(x.size() == 7);
    for (std::size_t k = 1; k < x.size(); ++k) CHECK(x[k] == Approx(x[k - 1] * (1 - T)).epsilon(1e-6));
    CHECK(x[1] == Approx(0.5).epsilon(1e-7));
    CHECK(r.stats.scheduled_events == 6);
  }
}

TEST_CASE("diagram: a discrete LQR (tfc::dlqr) sampled every T on a continuous plant is the discrete loop") {
  // A double integrator under u_k = -K x(kT), K from dlqr on its exact discretisation:
  // x((k + 1) T) = (Ad - Bd K) x(kT), on CVODE and on the exact engine.
  const double T = 0.2;
  const Eigen::Matrix2d A = (Eigen::Matrix2d() << 0, 1, 0, 0).finished();
  const Eigen::Vector2d B(0, 1);
  const Eigen::Matrix2d Ad = (Eigen::Matrix2d() << 1, T, 0, 1).finished();
  const Eigen::Vector2d Bd(T * T / 2, T);
  // On dynamic matrices: the Riccati solver compiled once (a fixed size compiles its own).
  const auto design = tfc::dlqr(Eigen::MatrixXd(Ad), Eigen::MatrixXd(Bd), Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Ones(1, 1));
  tfc::StateSpace<double, 2, 1, 1> plant(A, B, Eigen::RowVector2d(1, 0), Scalar1::Zero());
  plant.x0 << 1, 0;
  DiagramBuilder b;
  b.add("plant", plant);
  b.add("dlqr", tfc::sampled_state_feedback(design.K, T));
  b.connect("plant.x", "dlqr.x");
  b.connect("dlqr.u", "plant.u");
  b.export_output("plant.x", "x");
  tfc::sim::BlockSystem system(b.build());
  REQUIRE(system.affine());
  const Eigen::Matrix2d closed = Ad - Bd * design.K;
  tfc::sim::SimulationOptions options(0, 10, T);
  options.solver.relative_tolerance = 1e-11, options.solver.absolute_tolerance = 1e-12;
  for (const bool exact : {false, true}) {
    const auto r = exact ? tfc::sim::simulate_exact(system, options) : tfc::sim::simulate(system, options);
    INFO((exact ? "exact" : "CVODE"));
    const auto x1 = r.table.column("x_1"), x2 = r.table.column("x_2");
    Eigen::Vector2d expected(1, 0);
    double gap = 0;
    for (std::size_t k = 0; k < x1.size(); ++k, expected = closed * expected)
      gap = std::max(gap, (Eigen::Vector2d(x1[k], x2[k]) - expected).cwiseAbs().maxCoeff());
    CHECK(gap < (exact ? 1e-12 : 1e-8));
    CHECK(std::abs(x1.back()) < 1e-3);  // regulated
  }
  REQUIRE_TFC_ERROR(tfc::sampled_state_feedback(design.K, 0.0), ErrorCode::invalid_argument, "the period must be > 0");
}

/// A double integrator's position y = x1 under a servo block, its reference stepping to
/// values[k] at times[k]; `port` exported as `name`.
template <typename Servo>
tfc::sim::BlockSystem servo_loop(std::vector<double> times, std::vector<double> values, Servo servo, const char* port,
                                 const char* name) {
  const Eigen::MatrixXd A = (Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished(), B = Eigen::Vector2d(0, 1);
  DiagramBuilder b;
  b.add("ref", tfc::sim::SignalSource(std::make_shared<tfc::sim::StepSequence>(std::move(times), std::move(values))));
  b.add("plant", tfc::StateSpace<double, 2, 1, 1>(A, B, Eigen::RowVector2d(1, 0), Scalar1::Zero()));
  b.add("servo", std::move(servo));
  b.connect("ref.y", "servo.r");
  b.connect("plant.x", "servo.x");
  b.connect("servo.u", "plant.u");
  b.export_output(port, name);
  return tfc::sim::BlockSystem(b.build());
}

TEST_CASE("diagram: the LQR servo as a block tracks a stepped reference, its closed loop the design's") {
  // A double integrator's position under xi' = r - y, u = -Ki xi - Kx x (tfc::lqr_servo),
  // r stepping 1 -> 2 at 5 s: the diagram's A has the design's poles, it runs exact, and
  // the integrator removes the steady error.
  const Eigen::MatrixXd A = (Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished(), B = Eigen::Vector2d(0, 1);
  const Eigen::MatrixXd C = Eigen::RowVector2d(1, 0);
  const auto design = tfc::lqr_servo(A, B, C, Eigen::MatrixXd(Eigen::Vector3d(10, 1, 1).asDiagonal()), Eigen::MatrixXd::Ones(1, 1));
  auto system = servo_loop({0, 5}, {1, 2}, tfc::servo_feedback(design, C), "plant.y", "y");
  REQUIRE(system.affine());
  Eigen::MatrixXd closed(3, 3);
  REQUIRE(system.state_matrix(closed.data()));
  // Its characteristic polynomial s^3 - tr s^2 + m2 s - det is the poles' (no eigen-solver
  // compiled for a 3 x 3: the coefficients from the trace, the principal minors, the
  // determinant).
  const auto& p = design.poles;
  const double trace = closed.trace(), det = Eigen::Matrix3d(closed).determinant();
  double minors = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) minors += closed(i, i) * closed(j, j) - closed(i, j) * closed(j, i);
  CHECK(std::abs((p(0) + p(1) + p(2)) - trace) < 1e-9);
  CHECK(std::abs((p(0) * p(1) + p(0) * p(2) + p(1) * p(2)) - minors) < 1e-9);
  CHECK(std::abs(p(0) * p(1) * p(2) - det) < 1e-9);
  tfc::sim::SimulationOptions options(0, 40, 0.1);
  options.solver.relative_tolerance = 1e-11, options.solver.absolute_tolerance = 1e-12;
  const auto cvode = tfc::sim::simulate(system, options), exact = tfc::sim::simulate_exact(system, options);
  const auto y = cvode.table.column("y"), z = exact.table.column("y");
  double gap = 0;
  for (std::size_t k = 0; k < y.size(); ++k) gap = std::max(gap, std::abs(y[k] - z[k]));
  CHECK(gap < 1e-8);
  CHECK(y[50] == Approx(1).margin(0.02));  // settled on the first step by 5 s
  CHECK(y.back() == Approx(2).margin(1e-6));
  CHECK(exact.stats.scheduled_events == 1);
  REQUIRE_TFC_ERROR(tfc::ServoFeedback(design.Ki, design.Kx, Eigen::MatrixXd::Ones(2, 2)), ErrorCode::dimension_mismatch,
                    "servo feedback: Ki is 1 x 1, Kx 1 x 2 and C 2 x 2; they must be m x p, m x n and p x n");
}

TEST_CASE("exact engine: a 20-state loop runs at its own size, as CVODE runs it") {
  // Ten unit masses on unit springs in a row, the last pushed by u under an LQR (tfc::lqr):
  // past the 5 states the engine pads to, it runs at run-time size (no capacity).
  const int masses = 10, n = 2 * masses;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, 1);
  for (int i = 0; i < masses; ++i) {
    A(i, masses + i) = 1;  // positions, then velocities
    A(masses + i, i) = -2;
    if (i > 0) A(masses + i, i - 1) = 1;
    if (i + 1 < masses) A(masses + i, i + 1) = 1;
  }
  A(2 * masses - 1, masses - 1) = -1;  // the last mass has one spring
  B(n - 1, 0) = 1;
  const auto design = tfc::lqr(A, B, Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(1, 1));
  tfc::StateSpace<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> plant(A, B, Eigen::MatrixXd::Identity(1, n),
                                                                              Eigen::MatrixXd::Zero(1, 1));
  plant.x0 = Eigen::VectorXd::Zero(n);
  plant.x0(0) = 1;
  auto system = lqr_loop(plant, design.K, "first");
  REQUIRE(system.affine());
  tfc::sim::SimulationOptions options(0, 30, 0.1);
  options.solver.relative_tolerance = 1e-11, options.solver.absolute_tolerance = 1e-12;
  const auto cvode = tfc::sim::simulate(system, options), exact = tfc::sim::simulate_exact(system, options);
  const auto y = cvode.table.column("first"), z = exact.table.column("first");
  REQUIRE(y.size() == z.size());
  double gap = 0;
  for (std::size_t k = 0; k < y.size(); ++k) gap = std::max(gap, std::abs(y[k] - z[k]));
  INFO("largest gap " << gap << ", first mass at 30 s " << z.back());
  CHECK(gap < 1e-8);
  CHECK(std::abs(z.front() - 1) < 1e-15);
  CHECK(std::abs(z.back()) < 0.5);  // the LQR takes energy out of the chain through its last mass
  CHECK(exact.stats.solver.steps == 0);
}

TEST_CASE("diagram: the discrete LQR servo (tfc::dlqr_servo) sampled every T is the discrete servo loop") {
  // z = [xi; x]: z[k+1] = (A_aug - B_aug K) z[k] + [T r; 0] at the samples of the
  // continuous double integrator, on CVODE and on the exact engine.
  const double T = 0.25;
  const Eigen::MatrixXd Ad = (Eigen::MatrixXd(2, 2) << 1, T, 0, 1).finished(), Bd = Eigen::Vector2d(T * T / 2, T);
  const Eigen::MatrixXd C = Eigen::RowVector2d(1, 0);
  const auto design = tfc::dlqr_servo(Ad, Bd, C, Eigen::MatrixXd(Eigen::Vector3d(1, 1, 1).asDiagonal()), Eigen::MatrixXd::Ones(1, 1), T);
  auto system = servo_loop({0}, {1}, tfc::sampled_servo_feedback(design, C, T), "plant.x", "x");
  REQUIRE(system.affine());
  const Eigen::MatrixXd closed = design.A_aug - design.B_aug * design.K;
  tfc::sim::SimulationOptions options(0, 20, T);
  options.solver.relative_tolerance = 1e-11, options.solver.absolute_tolerance = 1e-12;
  for (const bool exact : {false, true}) {
    const auto r = exact ? tfc::sim::simulate_exact(system, options) : tfc::sim::simulate(system, options);
    INFO((exact ? "exact" : "CVODE"));
    const auto x1 = r.table.column("x_1"), x2 = r.table.column("x_2");
    Eigen::Vector3d z = Eigen::Vector3d::Zero();
    double gap = 0;
    for (std::size_t k = 0; k < x1.size(); ++k) {
      gap = std::max(gap, std::max(std::abs(x1[k] - z(1)), std::abs(x2[k] - z(2))));
      z = closed * z + Eigen::Vector3d(T, 0, 0);
    }
    CHECK(gap < (exact ? 1e-11 : 1e-8));
    CHECK(x1.back() == Approx(1).margin(1e-4));  // the discrete integrator removes the error
  }
}

TEST_CASE("diagram: a block's root functions are located, on both engines") {
  // x' = relay(x): a triangle between -1 and 1, switches at t = 1, 3, 5, 7, 9.
  DiagramBuilder b;
  b.add("plant", integrator(0));
  b.add("relay", Relay());
  b.connect("plant.y", "relay.u");
  b.connect("relay.y", "plant.u");
  b.export_output("plant.y", "x");
  tfc::sim::BlockSystem system(b.build());
  const tfc::sim::SimulationOptions options(0, 10, 0.5);
  for (const bool exact : {false, true}) {
    const auto r = exact ? tfc::sim::simulate_exact(system, options) : tfc::sim::simulate(system, options);
    INFO((exact ? "exact" : "CVODE"));
    CHECK(r.stats.switches == 5);
    const auto x = r.table.column("x");
    CHECK(x[2] == Approx(1).epsilon(1e-7));    // t = 1
    CHECK(x[6] == Approx(-1).epsilon(1e-7));   // t = 3
    CHECK(x[20] == Approx(0).margin(1e-6));    // t = 10
  }
}

/// Three independent parts: a 2-state plant under u = -K x (fed back through a block
/// without states), an integrator under its own gain, and a lag driven by a stepped source.
tfc::sim::Diagram three_parts() {
  DiagramBuilder b;
  tfc::StateSpace<double, 2, 1, 2> plant((Eigen::Matrix2d() << 0, 1, -2, -0.5).finished(), Eigen::Vector2d(0, 1),
                                        Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero());
  plant.x0 << 1, 0;
  b.add("plant", plant);
  b.add("lqr", tfc::state_feedback(Eigen::RowVector2d(1, 0.5)));
  b.connect("plant.y", "lqr.x");
  b.connect("lqr.u", "plant.u");
  b.add("other", integrator(2));
  b.add("k", gain(-0.5));
  b.connect("other.y", "k.u");
  b.connect("k.y", "other.u");
  b.add("step", tfc::sim::SignalSource(std::make_shared<tfc::sim::StepSequence>(std::vector<double>{0.0, 2.0}, std::vector<double>{0.0, 1.0})));
  b.add("lag", tfc::StateSpace<double, 1, 1, 1>(Scalar1::Constant(-1), Scalar1::Ones(), Scalar1::Ones(), Scalar1::Zero()));
  b.connect("step.y", "lag.u");
  b.export_output("plant.y", "p");
  b.export_output("other.y", "z");
  b.export_output("lag.y", "w");
  return b.build();
}

TEST_CASE("engines by parts: any diagram's independent parts, each on its own flow or integrator, run as the whole") {
  tfc::sim::BlockSystem whole(three_parts());
  auto& d = dynamic_cast<tfc::sim::Diagram&>(whole.block());
  REQUIRE(d.independent_parts() == std::vector<int>{2, 1, 1});
  const auto parts = tfc::sim::DiagramPart::split(d);
  REQUIRE(parts.size() == 3);
  // Each part's A composed from its own blocks: the closed loop, the integrator's, the lag's.
  const auto A = parts[0]->state_matrix();
  REQUIRE(A);
  CHECK((*A - (Eigen::Matrix2d() << 0, 1, -3, -1).finished()).cwiseAbs().maxCoeff() < 1e-15);
  CHECK((*parts[1]->state_matrix())(0, 0) == -0.5);
  CHECK((*parts[2]->state_matrix())(0, 0) == -1);
  CHECK(parts[2]->name() == "lag");
  CHECK(parts[2]->offset() == 3);

  tfc::sim::SimulationOptions options(0, 8, 0.25);
  options.solver.relative_tolerance = 1e-10;
  options.solver.absolute_tolerance = 1e-12;
  const auto reference = tfc::sim::simulate(whole, options);
  for (const auto engine : {tfc::sim::Engine::exact, tfc::sim::Engine::partitioned}) {
    INFO(tfc::sim::to_string(engine));
    auto o = options;
    o.engine = engine;
    const auto r = engine == tfc::sim::Engine::exact ? tfc::sim::simulate_by_parts(whole, d, o, engine)
                                                     : tfc::sim::simulate_on_engine(whole, o);
    REQUIRE(r.table.rows() == reference.table.rows());
    for (const char* column : {"p_1", "p_2", "z", "w"}) {
      const auto a = reference.table.column(column), b = r.table.column(column);
      for (std::size_t i = 0; i < a.size(); ++i) CHECK(b[i] == Approx(a[i]).margin(1e-8));
    }
    CHECK(r.stats.scheduled_events == 1);  // the step at t = 2
    if (engine == tfc::sim::Engine::exact) CHECK(r.stats.solver.steps == 0);  // every part linear: no integrator
    else CHECK(r.stats.solver.steps > 0);
  }
  // The lag's closed form: w = 1 - e^-(t - 2) after the step.
  const auto w = reference.table.column("w");
  CHECK(w[32] == Approx(1 - std::exp(-6.0)).epsilon(1e-8));
}

TEST_CASE("engines by parts: a block they cannot run is refused by name", "[errors]") {
  DiagramBuilder b;
  b.add("plant", integrator(0));
  b.add("hold", Hold(0.5));
  b.connect("plant.y", "hold.u");
  b.connect("hold.y", "plant.u");
  b.export_output("plant.y", "x");
  tfc::sim::BlockSystem system(b.build());
  auto& d = dynamic_cast<tfc::sim::Diagram&>(system.block());
  REQUIRE_TFC_ERROR(tfc::sim::simulate_by_parts(system, d, tfc::sim::SimulationOptions(0, 1, 0.5), tfc::sim::Engine::exact),
                    ErrorCode::invalid_argument, "block 'hold' has discrete states");
  tfc::sim::BlockSystem whole(three_parts());
  auto o = tfc::sim::SimulationOptions(0, 1, 0.5);
  o.engine = tfc::sim::Engine::partitioned;
  CHECK_NOTHROW(tfc::sim::simulate_on_engine(whole, o));
}

TEST_CASE("examples/mimo_lqr's loop: a 2-input, 2-output plant under an LQR, CVODE against exact to 1e-8") {
  const double m = 2, c = 0.4;
  Eigen::MatrixXd A(4, 4), B(4, 2);
  A << 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -c / m, 0, 0, 0, 0, -c / m;
  B << 0, 0, 0, 0, 1 / m, 0, 0, 1 / m;
  tfc::StateSpace<double, 4, 2, 2> plant(A, B, Eigen::Matrix<double, 2, 4>::Identity(), Eigen::Matrix2d::Zero());
  plant.x0 << 10, -5, 0, 0;
  const auto design = tfc::lqr(A, B, Eigen::MatrixXd(Eigen::Vector4d(1, 1, 0.1, 0.1).asDiagonal()), Eigen::MatrixXd::Identity(2, 2));
  auto system = lqr_loop(plant, design.K, "position");
  const auto model = system.block().linear();
  REQUIRE(model);
  CHECK((model->A - (A - B * design.K)).cwiseAbs().maxCoeff() < 1e-14);
  tfc::sim::SimulationOptions options(0, 20, 0.01);
  const auto exact = tfc::sim::simulate_exact(system, options);
  options.solver.relative_tolerance = 1e-12, options.solver.absolute_tolerance = 1e-13;
  const auto cvode = tfc::sim::simulate(system, options);
  for (const char* name : {"position_1", "position_2"}) {
    const auto a = cvode.table.column(name), e = exact.table.column(name);
    double gap = 0;
    for (std::size_t i = 0; i < a.size(); ++i) gap = std::max(gap, std::abs(a[i] - e[i]));
    CHECK(gap < 1e-8);
  }
  CHECK(std::abs(exact.table.column("position_1").back()) < 1e-2);
}

}  // namespace tfc_test_blocks
