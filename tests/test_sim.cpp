// Engine: CVODE and ARKODE wrappers, exact event location, signal sources, blocks and metrics.
#include <tfc/control/filters.hpp>
#include <tfc/control/law_loop.hpp>
#include <tfc/sim/exact_simulator.hpp>
#include <tfc/control/limits.hpp>
#include <tfc/control/pid.hpp>
#include <tfc/control/sliding_mode.hpp>
#include <tfc/sim.hpp>
#include <tfc/tfc.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_sim {

namespace {
// x' = relay(-x): a relay with hysteresis h and amplitude U around an integrator.
// From x = 0 with the relay high, it switches at t_k = h/U + 2 k h/U exactly.
class RelayIntegrator final : public tfc::sim::HybridSystem {
 public:
  tfc::HysteresisRelay relay{2.0, 0.05, 1};
  std::vector<double> switch_times;
  std::size_t state_size() const override { return 1; }
  void initial_state(double* x) override { x[0] = 0; }
  void derivatives(double, const double*, double* dx) const override { dx[0] = relay.output(); }
  int root_count() const override { return 1; }
  void roots(double, const double* x, double* g) const override { g[0] = relay.switching_function(-x[0]); }
  int on_roots(double t, double*, const int* crossed) override {
    if (!crossed[0]) return 0;
    switch_times.push_back(t);
    return relay.toggle();
  }
  std::vector<std::string> output_names() const override { return {"x"}; }
  void outputs(double, const double* x, double* out) const override { out[0] = x[0]; }
};
}  // namespace

TEST_CASE("relay switching times are located to the integration tolerance, by every method") {
  using tfc::sim::Method;
  for (const Method method : {Method::bdf, Method::adams, Method::rk45}) {
    INFO("method " << int(method));
    RelayIntegrator system;
    tfc::sim::SimulationOptions options;
    options.t_end = 10;
    options.output_interval = 0.01;
    options.solver.method = method;
    options.solver.relative_tolerance = 1e-10;
    options.solver.absolute_tolerance = 1e-12;
    const auto result = tfc::sim::simulate(system, options);
    const double h = 0.05, U = 2.0;
    const auto expected_count = static_cast<std::size_t>((10 - h / U) / (2 * h / U)) + 1;
    REQUIRE(system.switch_times.size() == expected_count);
    CHECK(result.stats.switches == long(expected_count));
    double worst = 0;
    for (std::size_t k = 0; k < system.switch_times.size(); ++k)
      worst = std::max(worst, std::abs(system.switch_times[k] - (h / U + 2.0 * k * h / U)));
    CHECK(worst < 1e-8);
    // The state never leaves the hysteresis band (no switch stepped over).
    for (double x : result.table.column("x")) CHECK(std::abs(x) <= h + 1e-9);
    CHECK(result.stats.solver.restarts == long(expected_count));
  }
}

namespace {
/// x' = -x + u, u stepping from 0 to 1 at t = 1 (a scheduled event): x = e^-t before,
/// 1 + (e^-1 - 1) e^-(t - 1) after.
class StepResponse final : public tfc::sim::HybridSystem {
 public:
  std::size_t state_size() const override { return 1; }
  void initial_state(double* x) override { x[0] = 1, u_ = 0; }
  void derivatives(double, const double* x, double* dx) const override { dx[0] = -x[0] + u_; }
  double next_scheduled(double t) const override { return t < 1 ? 1.0 : tfc::sim::never; }
  int on_scheduled(double, double*) override { return u_ = 1, 1; }
  std::vector<std::string> output_names() const override { return {"x"}; }
  void outputs(double, const double* x, double* out) const override { out[0] = x[0]; }
  static double exact(double t) { return t <= 1 ? std::exp(-t) : 1 + (std::exp(-1.0) - 1) * std::exp(-(t - 1)); }

 private:
  double u_ = 0;
};
}  // namespace

TEST_CASE("rk45 (ARKODE): the closed form across a scheduled step") {
  StepResponse system;
  tfc::sim::SimulationOptions options(0, 3, 0.1);
  options.solver.method = tfc::sim::Method::rk45;
  options.solver.relative_tolerance = 1e-10;
  options.solver.absolute_tolerance = 1e-12;
  const auto result = tfc::sim::simulate(system, options);
  const auto t = result.table.column("t"), x = result.table.column("x");
  double worst = 0;
  for (std::size_t k = 0; k < t.size(); ++k) worst = std::max(worst, std::abs(x[k] - StepResponse::exact(t[k])));
  CHECK(worst < 1e-9);
  CHECK(result.stats.scheduled_events == 1);
  CHECK(result.stats.solver.restarts == 1);
  CHECK(result.stats.solver.rhs_evaluations > 0);
}

namespace {
/// A blow-up and a model that throws, on either integrator: tfc errors, and the model's own
/// exception rethrown once the C library has returned.
template <typename Integrator>
void check_failures(const std::string& blow_up) {
  Integrator solver(
      1, [](double, const double* x, double* dx) { dx[0] = x[0] * x[0]; }, 0, nullptr);
  solver.state()[0] = 1;  // x' = x^2 blows up at t = 1
  solver.reset(0);
  REQUIRE_TFC_ERROR(solver.advance(2, 2), tfc::ErrorCode::solver_failure, blow_up);
  Integrator throwing(
      1,
      [](double t, const double*, double* dx) {
        if (t > 0.5) throw std::runtime_error("model broke");
        dx[0] = 1;
      },
      0, nullptr);
  throwing.reset(0);
  CHECK_THROWS_WITH(throwing.advance(1, 1), "model broke");
  REQUIRE_TFC_ERROR(Integrator(0, [](double, const double*, double*) {}, 0, nullptr), tfc::ErrorCode::invalid_argument,
                    "the system has no states");
}
}  // namespace

TEST_CASE("CVODE and ARKODE failures become tfc errors naming the call, the time and the flag") {
  check_failures<tfc::sim::Cvode>("CV_");
  check_failures<tfc::sim::Arkode>("ARKODE Evolve failed at t = ");
}

TEST_CASE("signal sources: steps, pulses, stairs and their sum") {
  const tfc::sim::StepSequence steps({0, 100, 200}, {26, 40, 20});
  CHECK(steps.value(-1) == 26);
  CHECK(steps.value(99.9) == 26);
  CHECK(steps.value(100) == 40);
  CHECK(steps.next_change(100) == 200);
  CHECK(steps.next_change(250) == tfc::sim::never);
  const tfc::sim::PulseTrain pulses(2, 100, 3);
  CHECK(pulses.value(0) == 2);
  CHECK(pulses.value(2.9) == 2);
  CHECK(pulses.value(3) == 0);
  CHECK(pulses.value(100.5) == 2);
  CHECK(pulses.next_change(0) == Approx(3));
  CHECK(pulses.next_change(3) == Approx(100));
  const tfc::sim::RepeatingStair stair({0, -1, -2, -3, -2, -1}, 50);
  CHECK(stair.value(0) == 0);
  CHECK(stair.value(50) == -1);
  CHECK(stair.value(175) == -3);
  CHECK(stair.value(300) == 0);
  CHECK(stair.next_change(50) == Approx(100));
  const tfc::sim::SignalSum sum({std::make_shared<tfc::sim::PulseTrain>(pulses),
                                 std::make_shared<tfc::sim::RepeatingStair>(stair)});
  CHECK(sum.value(151) == -3);
  CHECK(sum.value(201) == 2 - 2);
  CHECK(sum.next_change(3.5) == Approx(50));
  REQUIRE_TFC_ERROR(tfc::sim::StepSequence({0, 0}, {1, 2}), tfc::ErrorCode::invalid_argument, "increase");
}

TEST_CASE("blocks: PID derivative filter, anti-windup, filters, rate limiter") {
  tfc::Pid pid{2, 1, 3, 10};
  const double x[2] = {0.5, 0.25};
  const tfc::LoopSignals e1{1.0, 0.0, nullptr};
  CHECK(pid.output(e1, x) == Approx(2 * 1 + 1 * 0.5 + 3 * 10 * (1 - 0.25)));
  double dx[2];
  pid.derivatives(e1, x, dx);
  CHECK(dx[0] == 1.0);
  CHECK(dx[1] == Approx(10 * 0.75));
  pid.limit = 1;
  CHECK(pid.output(e1, x) == 1);
  pid.anti_windup = true;
  pid.derivatives(e1, x, dx);
  CHECK(dx[0] == 0.0);  // saturated and the error pushes further: hold
  const double unwinding[2] = {0.5, -5};  // saturated high, error now negative: integrate
  pid.derivatives({-1.0, 0.0, nullptr}, unwinding, dx);
  CHECK(dx[0] == -1.0);

  tfc::SecondOrderFilter f{300, 0.8};
  const double y[2] = {1, 0};
  f.derivatives(1, y, dx);
  CHECK(dx[0] == 0);
  CHECK(dx[1] == 0);
  tfc::RateLimiter limiter{2, 1, 0};
  CHECK(limiter.update(10, 0.5) == Approx(1));
  CHECK(limiter.update(-10, 0.5) == Approx(0.5));
}

TEST_CASE("step metrics: 2 % settling and overshoot of a sampled response") {
  std::vector<double> t, y;
  for (int i = 0; i <= 1000; ++i) {
    t.push_back(i * 0.1);
    const double s = i * 0.1;  // first-order response with time constant 10 s
    y.push_back(10 + 30 * (1 - std::exp(-s / 10)));
  }
  const auto m = tfc::sim::step_metrics(t, y, 0, 100, 10, 40);
  REQUIRE(m.settling_time);
  CHECK(*m.settling_time == Approx(10 * std::log(50.0)).margin(0.1));  // 39.1 s
  CHECK(m.overshoot_pct == 0);
  CHECK_FALSE(tfc::sim::step_metrics(t, y, 0, 20, 10, 40).settling_time);
}

// The user's view: a plant of their own, a law, a reference, composed and simulated.
TEST_CASE("feedback: a 2-state plant under an LQR servo tracks a step with zero steady-state error") {
  Eigen::Matrix2d A;
  A << 0, 1, -2, -0.5;
  const Eigen::Vector2d B(0, 1);
  const Eigen::RowVector2d C(1, 0);
  const auto design = tfc::lqr_servo(A, B, C, Eigen::Matrix3d(Eigen::Vector3d(10, 1, 1).asDiagonal()),
                                     Eigen::Matrix<double, 1, 1>::Constant(0.1));
  auto loop = tfc::sim::feedback(tfc::linear_plant(A, B, C), tfc::LqrServoLaw::from(design),
                                 std::make_shared<tfc::sim::StepSequence>(std::vector<double>{0, 10},
                                                                          std::vector<double>{1, -1}));
  const auto result = tfc::sim::simulate(loop, {0, 20, 0.01});
  const auto t = result.table.column("t"), y = result.table.column("y"), u = result.table.column("u");
  const auto first = tfc::sim::step_metrics(t, y, 0, 10, 0, 1);
  const auto second = tfc::sim::step_metrics(t, y, 10, 20, 1, -1);
  REQUIRE(first.settling_time);
  REQUIRE(second.settling_time);
  // The closed loop's slowest pole sets the settling time: 4 / |Re p| within the band.
  double slowest = 1e9;
  for (int i = 0; i < 3; ++i) slowest = std::min(slowest, -design.poles(i).real());
  INFO("slowest pole " << slowest << ", settling " << *first.settling_time << " s");
  CHECK(*first.settling_time < 5.0 / slowest);
  CHECK(*first.settling_time > 0.5 / slowest);
  CHECK(*second.settling_time == Approx(*first.settling_time).margin(0.02));  // linear: same shape
  CHECK(y.back() == Approx(-1).margin(1e-4));
  CHECK(u.front() == Approx(0).margin(1e-12));  // bumpless start
  CHECK(result.stats.scheduled_events == 1);
}

namespace {
// A user's own plant, written against the plant concept (tfc/core/plant.hpp) without any
// tfc base class: a DC motor's speed, J w' = -b w + k i, L i' = -R i - k w + v.
struct DcMotor {
  double J = 0.01, b = 0.1, k = 0.01, R = 1, L = 0.5;
  int states() const { return 2; }  // [w, i]
  void derivatives(const double* x, double v, double* dx) const {
    dx[0] = (-b * x[0] + k * x[1]) / J;
    dx[1] = (-R * x[1] - k * x[0] + v) / L;
  }
  double output(const double* x) const { return x[0]; }
  double output_rate(const double* x) const { return (-b * x[0] + k * x[1]) / J; }
  Eigen::Matrix2d A() const { return (Eigen::Matrix2d() << -b / J, k / J, -k / L, -R / L).finished(); }
  Eigen::Vector2d B() const { return {0, 1 / L}; }
};
}  // namespace

TEST_CASE("feedback: a user's plant struct of the plant concept under an LQR servo settles as its poles say") {
  const DcMotor motor;
  const auto design = tfc::lqr_servo(motor.A(), motor.B(), Eigen::RowVector2d(1, 0),
                                     Eigen::Matrix3d(Eigen::Vector3d(100, 1, 0.1).asDiagonal()),
                                     Eigen::Matrix<double, 1, 1>::Constant(0.01));
  auto loop = tfc::sim::feedback(motor, tfc::LqrServoLaw::from(design), 1.0);  // 1 rad/s
  const auto result = tfc::sim::simulate(loop, {0, 10, 0.005});
  const auto m = tfc::sim::step_metrics(result.table.column("t"), result.table.column("y"), 0, 10, 0, 1);
  double slowest = 1e9;
  for (int i = 0; i < 3; ++i) slowest = std::min(slowest, -design.poles(i).real());
  REQUIRE(m.settling_time);
  INFO("slowest pole " << slowest << ", settling " << *m.settling_time << " s");
  // A 2 % band is reached within 4 / |Re p| of a dominant real pole, give or take the others.
  CHECK(*m.settling_time > 0.5 / slowest);
  CHECK(*m.settling_time < 6 / slowest);
  CHECK(result.table.column("y").back() == Approx(1).margin(1e-3));
}

TEST_CASE("feedback: a relay SMC on a double integrator switches at located events and reaches the surface") {
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  tfc::sim::FeedbackOptions options;
  options.limit = 2;
  auto loop = tfc::sim::feedback(tfc::linear_plant(A, Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0)),
                                 tfc::RelaySmc({1, 1}, 1, 0.01), 1.0, options);
  const auto result = tfc::sim::simulate(loop, {0, 15, 0.01});
  const auto y = result.table.column("y"), u = result.table.column("u");
  CHECK(result.stats.switches > 10);  // sliding: the relay chatters along S = 0
  CHECK(result.stats.switches == result.stats.root_events);
  CHECK(std::abs(y.back() - 1) < 0.02);  // on S = e + e' = 0 the error decays as e^-t
  for (double v : u) CHECK(std::abs(v) == Approx(2));  // the loop's limit is the relay's amplitude
  tfc::sim::FeedbackOptions wrong;
  wrong.initial_state = {1, 2, 3};
  REQUIRE_TFC_ERROR(tfc::sim::feedback(tfc::linear_plant(A, Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0)),
                                       tfc::Pid{}, 1.0, wrong),
                    tfc::ErrorCode::dimension_mismatch, "initial state has 3 entries, the plant 2 states");
}

namespace {
// x' = -sign(x) through a relay without hysteresis (what the laws now refuse): at x = 0
// each switch puts x back across zero at once, a cascade of events at one instant.
class ZenoRelay final : public tfc::sim::HybridSystem {
 public:
  std::size_t state_size() const override { return 1; }
  void initial_state(double* x) override { x[0] = 1, sign_ = 1; }
  void derivatives(double, const double*, double* dx) const override { dx[0] = -sign_; }
  int root_count() const override { return 1; }
  void roots(double, const double* x, double* g) const override { g[0] = x[0]; }
  int on_roots(double, double*, const int*) override { return sign_ = -sign_, 1; }
  std::vector<std::string> output_names() const override { return {"x"}; }
  void outputs(double, const double* x, double* out) const override { out[0] = x[0]; }

 private:
  int sign_ = 1;
};

// x' = 1 from 0 with a root at x = 1 - 1e-10 and a scheduled event at t = 1, which the
// system, as the signals do, takes as passed within 1e-9: both happen.
class RootOnSchedule final : public tfc::sim::HybridSystem {
 public:
  int scheduled = 0, rooted = 0;
  std::size_t state_size() const override { return 1; }
  void initial_state(double* x) override { x[0] = 0; }
  void derivatives(double, const double*, double* dx) const override { dx[0] = 1; }
  int root_count() const override { return 1; }
  void roots(double, const double* x, double* g) const override { g[0] = x[0] - (1 - 1e-10); }
  int on_roots(double, double*, const int*) override { return ++rooted, 0; }
  double next_scheduled(double t) const override { return t + 1e-9 < 1 ? 1.0 : tfc::sim::never; }
  int on_scheduled(double, double*) override { return ++scheduled, 0; }
  std::vector<std::string> output_names() const override { return {"x"}; }
  void outputs(double, const double* x, double* out) const override { out[0] = x[0]; }
};
}  // namespace

TEST_CASE("simulate: a cascade of events (Zeno) stops with an error naming the time and the event") {
  ZenoRelay relay;
  try {
    tfc::sim::simulate(relay, {0, 5, 0.01});
    FAIL("a Zeno run must not complete");
  } catch (const tfc::SolverError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find("cascade of events (Zeno)") != std::string::npos);
    CHECK(what.find("the last: root function 0") != std::string::npos);
    CHECK(std::stod(what.substr(what.find("up to t = ") + 10)) == Approx(1).margin(1e-3));  // x reaches 0 at t = 1
  }
  // Before its first switch the same system runs.
  ZenoRelay tolerated;
  tfc::sim::SimulationOptions options(0, 0.999, 0.01);
  CHECK(tfc::sim::simulate(tolerated, options).stats.root_events == 0);
}

TEST_CASE("simulate: a root on a scheduled time does not swallow the scheduled event") {
  RootOnSchedule system;
  const auto result = tfc::sim::simulate(system, {0, 2, 0.1});
  CHECK(system.scheduled == 1);
  CHECK(system.rooted == 1);
  CHECK(result.stats.scheduled_events == 1);
}

TEST_CASE("simulate: a run whose output would exceed the limit is refused before it starts, with its size") {
  ZenoRelay system;
  tfc::sim::SimulationOptions options(0, 1e7, 1e-3);  // 1e10 samples x 2 columns
  REQUIRE_TFC_ERROR(tfc::sim::simulate(system, options), tfc::ErrorCode::invalid_argument,
                    "the output would hold 1e+10 samples x 2 columns = 2e+10 values, past the limit of 100000000");
  // progress is reported at every sample, up to t_end
  options = tfc::sim::SimulationOptions(0, 0.5, 0.1);
  double last = -1, end = 0;
  int calls = 0;
  options.progress = [&](double t, double t_end) { last = t, end = t_end, ++calls; };
  tfc::sim::simulate(system, options);
  CHECK(calls == 6);
  CHECK(end == 0.5);
  CHECK(last == Approx(0.5));
}

TEST_CASE("CVODE wrapper: a system without states is an input error, not a solver failure") {
  const auto rhs = [](double, const double*, double*) {};
  REQUIRE_TFC_ERROR(tfc::sim::Cvode(0, rhs, 0, nullptr), tfc::ErrorCode::invalid_argument, "the system has no states");
  CHECK_THROWS_AS(tfc::sim::Cvode(0, rhs, 0, nullptr), tfc::InputError);
}

namespace {
// x' = 1 from 0 with a root at x = t_end (1 - 5e-13) (t_end): the engines stop at the root
// within rounding of t_end, and must end the run there rather than sample it for ever.
class RootAtEnd final : public tfc::sim::HybridSystem {
 public:
  explicit RootAtEnd(double at) : at_(at) {}
  std::size_t state_size() const override { return 1; }
  void initial_state(double* x) override {
    x[0] = 0;
    initialised = true;
  }
  void derivatives(double, const double*, double* dx) const override {
    if (!initialised) throw std::logic_error("derivatives before initial_state");
    dx[0] = 1;
  }
  int root_count() const override { return 1; }
  void roots(double, const double* x, double* g) const override { g[0] = x[0] - at_; }
  int on_roots(double, double*, const int*) override { return 1; }
  bool affine() const override { return true; }
  std::vector<std::string> output_names() const override { return {"x"}; }
  void outputs(double, const double* x, double* out) const override { out[0] = x[0]; }
  bool initialised = false;

 private:
  double at_;
};
}  // namespace

TEST_CASE("simulate, simulate_exact: a root within rounding of t_end ends the run, and the exact run starts initialised") {
  const double t_end = 100;
  for (const bool exact : {false, true}) {
    INFO((exact ? "exact" : "monolithic"));
    RootAtEnd system(t_end * (1 - 5e-13));
    tfc::sim::SimulationOptions options(0, t_end, 10);
    options.solver.relative_tolerance = 1e-12;
    options.solver.absolute_tolerance = 1e-14;
    std::size_t rows = 0;
    options.on_sample = [&](const double*, std::size_t) {
      if (++rows > 100) throw std::runtime_error("the run samples for ever");
    };
    const auto result = exact ? tfc::sim::simulate_exact(system, options) : tfc::sim::simulate(system, options);
    CHECK(rows <= 13);
    CHECK(result.stats.root_events <= 1);
  }
}

TEST_CASE("no fixed capacity: differences, law_loop and the sampled update take any size") {
  // A Jacobian of 40 states: f(x) = M x, read back exactly enough.
  std::mt19937 rng(7);
  const Eigen::MatrixXd M = ::random_matrix(rng, 40, 40);
  const auto f = [&](const double* x, double* y) { Eigen::Map<Eigen::VectorXd>(y, 40) = M * Eigen::Map<const Eigen::VectorXd>(x, 40); };
  std::vector<double> x(40, 0.5), J(40 * 40);
  tfc::sim::difference_jacobian(f, x.data(), 40, J.data());
  CHECK((Eigen::Map<Eigen::MatrixXd>(J.data(), 40, 40) - M).cwiseAbs().maxCoeff() < 1e-6);
  // law_loop on a loop of 40 states (a PID's 2 on a 38-state chain of lags): its gain at
  // low frequency is the PID's integral over the chain's unit DC gain.
  const int n = 38;
  Eigen::MatrixXd A = -Eigen::MatrixXd::Identity(n, n);
  A.diagonal(-1).setOnes();  // x_k' = x_{k-1} - x_k: each a unit lag
  Eigen::VectorXd B = Eigen::VectorXd::Unit(n, 0);
  Eigen::RowVectorXd C = Eigen::RowVectorXd::Unit(n, n - 1);
  const tfc::Law pid = tfc::Pid{2, 2.2, 0.5, 100};
  REQUIRE(n + pid.states() == 40);
  const auto L = tfc::law_loop(pid, A, B, C);
  const double w = 1e-4;
  CHECK(std::abs(L(w)) == Approx(std::abs((2.0 + 2.2 / std::complex<double>(0, w)) *
                                            std::pow(1.0 / std::complex<double>(1, w), n)))
                              .epsilon(1e-5));
  struct WideLaw {  // a law of 9 states, past euler_sample's stack buffer
    int states() const { return 9; }
    void derivatives(const tfc::LoopSignals&, const double*, double* dx) const { std::fill(dx, dx + 9, 1.0); }
  };
  std::vector<double> z(9, 0.0);
  tfc::detail::euler_sample(WideLaw{}, tfc::LoopSignals{}, z.data(), 0.1);
  CHECK(z[8] == Approx(0.1));
}

namespace {
/// Two independent blocks: a damped rotation (2 states) and a stiff diagonal (3 states).
class TwoBlocks final : public tfc::sim::HybridSystem {
 public:
  std::size_t state_size() const override { return 5; }
  void initial_state(double* x) override { std::fill(x, x + 5, 1.0); }
  void derivatives(double, const double* x, double* dx) const override {
    dx[0] = -x[0] + 2 * x[1];
    dx[1] = -2 * x[0] - x[1];
    dx[2] = -1000 * x[2];
    dx[3] = -x[3];
    dx[4] = -0.1 * x[4];
  }
  std::vector<int> jacobian_blocks() const override { return {2, 3}; }
  std::vector<std::string> output_names() const override { return {"a", "b", "c", "d", "e"}; }
  void outputs(double, const double* x, double* out) const override { std::copy(x, x + 5, out); }
};
}  // namespace

TEST_CASE("block-diagonal Jacobian: each block factored on its own, the closed form to tolerance") {
  TwoBlocks system;
  tfc::sim::SimulationOptions options(0, 5, 0.5);
  options.solver.jacobian = tfc::sim::Jacobian::block;
  options.solver.relative_tolerance = 1e-10;
  options.solver.absolute_tolerance = 1e-12;
  const auto r = tfc::sim::simulate(system, options);
  for (std::size_t k = 0; k < r.table.rows(); ++k) {
    const double t = r.table.at(k, 0), decay = std::exp(-t);
    CHECK(r.table.at(k, 1) == Approx(decay * (std::cos(2 * t) + std::sin(2 * t))).margin(1e-8));
    CHECK(r.table.at(k, 2) == Approx(decay * (std::cos(2 * t) - std::sin(2 * t))).margin(1e-8));
    CHECK(r.table.at(k, 3) == Approx(std::exp(-1000 * t)).margin(1e-8));
    CHECK(r.table.at(k, 4) == Approx(decay).margin(1e-8));
    CHECK(r.table.at(k, 5) == Approx(std::exp(-0.1 * t)).margin(1e-8));
  }
  CHECK(r.stats.solver.jacobian_setups > 0);
  options.solver.blocks = {2, 2};
  REQUIRE_TFC_ERROR(tfc::sim::simulate(system, options), tfc::ErrorCode::dimension_mismatch,
                    "Jacobian blocks of 4 states for a system of 5");
  options.solver.blocks.clear();
  RelayIntegrator unnamed;
  REQUIRE_TFC_ERROR(tfc::sim::simulate(unnamed, options), tfc::ErrorCode::invalid_argument, "names no blocks");
}

}  // namespace tfc_test_sim
