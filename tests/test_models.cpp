// Plant models against the dissertation's equations; the nonlinear models' blocks and
// their exact linearisations against differences.
#include <tfc/control/state_feedback.hpp>
#include <tfc/guidance/point_tracking.hpp>
#include <tfc/models/model_blocks.hpp>
#include <tfc/sim/diagram.hpp>
#include <tfc/sim/linearise.hpp>
#include <tfc/models/fixed_wing.hpp>
#include <tfc/models/linear_models.hpp>
#include <tfc/models/nomoto.hpp>
#include <tfc/models/point_mass.hpp>
#include <tfc/models/point_mass_aircraft.hpp>
#include <tfc/models/environment.hpp>
#include <tfc/control/seed_designs.hpp>
#include <tfc/models/spring_mass_damper.hpp>
#include <tfc/models/surge.hpp>
#include <random>
#include <type_traits>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_models {

TEST_CASE("second-order Nomoto: eq. 3.8 has the transfer function of eq. 3.1") {
  const auto ship = tfc::NomotoSecondOrder::mariner();
  // r/delta at s: C2 (sI - A)^-1 B with C2 = [0 1 0]; compare with K(1+T3 s)/((1+T1 s)(1+T2 s)).
  for (double w : {1e-3, 1e-2, 0.1, 1.0}) {
    const std::complex<double> s(0, w);
    const Eigen::Matrix3cd M = s * Eigen::Matrix3cd::Identity() - ship.A().cast<std::complex<double>>();
    const std::complex<double> r = M.partialPivLu().solve(ship.B().cast<std::complex<double>>())(1);
    const std::complex<double> expected =
        ship.K * (1.0 + ship.T3 * s) / ((1.0 + ship.T1 * s) * (1.0 + ship.T2 * s));
    CHECK(std::abs(r - expected) <= 1e-12 * std::abs(expected));
  }
}

TEST_CASE("first-order Nomoto: T = T1 + T2 - T3 and the steady turn rate K delta") {
  const auto ship = tfc::NomotoFirstOrder::mariner();
  CHECK(ship.T == Approx(107.3));
  double dx[2];
  const double x[2] = {0, ship.K * 0.1};
  ship.derivatives(x, 0.1, dx);
  CHECK(dx[0] == Approx(ship.K * 0.1));
  CHECK(dx[1] == Approx(0).margin(1e-15));
}

TEST_CASE("spring-mass-damper: equilibrium at the rest length plus (F + w) / k") {
  const tfc::SpringMassDamper link{};
  double dx[2];
  const double x[2] = {26 + 0.5, 0};
  link.derivatives(x, 0.3, 0.2, 26, dx);
  CHECK(dx[0] == 0);
  CHECK(dx[1] == Approx(0).margin(1e-15));
}

namespace {
/// One classical RK4 step of x' = f(x), six states.
template <typename F>
void rk4(double* x, const F& f, double h) {
  double k[4][6], y[6];
  f(x, k[0]);
  for (int s = 1; s < 4; ++s) {
    const double c = s == 3 ? h : h / 2;
    for (int i = 0; i < 6; ++i) y[i] = x[i] + c * k[s - 1][i];
    f(y, k[s]);
  }
  for (int i = 0; i < 6; ++i) x[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
}
/// A fixed-wing under constant commands.
void fly(const tfc::FixedWingKinematics& plane, double* x, double bank, double gamma, double h) {
  rk4(x, [&](const double* s, double* d) { plane.derivatives(s, bank, gamma, d); }, h);
}
}  // namespace

TEST_CASE("fixed wing: a coordinated turn of radius V^2 / (g tan bank), a climb at V sin gamma") {
  using P = tfc::FixedWingKinematics;
  const tfc::FixedWingKinematics plane{};  // 25 m/s, bank within 30 deg, gamma within 10 deg
  REQUIRE_NOTHROW(plane.check());
  const double bank = tfc::deg2rad(20), radius = 25.0 * 25.0 / (9.81 * std::tan(bank));
  double x[6] = {};
  x[P::h] = 100;
  double x_min = 1e9, x_max = -1e9;
  for (int k = 0; k < 10000; ++k) {  // 100 s; the bank settles in a few seconds
    fly(plane, x, bank, 0, 0.01);
    if (k * 0.01 > 40) {
      x_min = std::min(x_min, x[P::px]);
      x_max = std::max(x_max, x[P::px]);
    }
  }
  CHECK(x_max - x_min == Approx(2 * radius).epsilon(1e-4));
  CHECK(x[P::h] == Approx(100).margin(1e-9));  // level
  CHECK(x[P::bank] == Approx(bank).epsilon(1e-9));
  // A climb command beyond the limit climbs at V sin(10 deg).
  double dx[6];
  double climbing[6] = {};
  climbing[P::gamma] = plane.flight_path_limit;
  plane.derivatives(climbing, 0, tfc::deg2rad(45), dx);
  CHECK(dx[P::h] == Approx(25 * std::sin(tfc::deg2rad(10))));
  CHECK(dx[P::gamma] == Approx(0).margin(1e-15));  // clipped to the limit it is at
  CHECK(plane.flight_path_for_climb(25 * std::sin(tfc::deg2rad(4))) == Approx(tfc::deg2rad(4)));
  CHECK(plane.flight_path_for_climb(1e3) == Approx(plane.flight_path_limit));
  // A bank command beyond the limit is clipped.
  const double level[6] = {};
  plane.derivatives(level, tfc::deg2rad(60), 0, dx);
  CHECK(dx[P::bank] == Approx(tfc::deg2rad(30) / plane.bank_time_constant));
}

TEST_CASE("point-mass aircraft: the Aerosonde's thrust and drag, a coordinated turn, Lanchester's phugoid, the glide") {
  using P = tfc::PointMassAircraft;
  const P plane{};
  REQUIRE_NOTHROW(plane.check());
  // The source's propulsion and drag, evaluated apart from tfc (Beard & McLain's equations
  // with mavsim's Aerosonde numbers, in double precision): full throttle gives 84.47 N at
  // rest and 37.69 N at 25 m/s; level flight at 25 m/s needs 10.765 N (C_L = 0.495).
  CHECK(plane.thrust_available(0) == Approx(84.4707).epsilon(1e-5));
  CHECK(plane.thrust_available(25) == Approx(37.6948).epsilon(1e-5));
  CHECK(plane.drag(25, 1) == Approx(10.7648).epsilon(1e-5));
  CHECK(plane.level_lift(25) == Approx(0.49506).epsilon(1e-4));
  // Its envelope: stalls at 14.87 m/s in level flight, tops out at 32.35 m/s on its thrust.
  CHECK(plane.stall_speed() == Approx(std::sqrt(2 * 11 * 9.81 / (1.2682 * 0.55 * 1.4))).epsilon(1e-12));
  const double top = plane.level_top_speed();
  CHECK(top == Approx(32.35).margin(0.01));
  CHECK(plane.thrust_available(top) == Approx(plane.drag(top, 1)).epsilon(1e-9));
  CHECK(plane.load_factor_available(plane.stall_speed()) == Approx(1).epsilon(1e-12));
  CHECK(plane.load_factor_available(100) == plane.load_factor_max);

  // A coordinated level turn (Beard & McLain ch. 9: psi' = g tan(phi) / V): bank 30 deg, n = 1 / cos,
  // thrust = drag. Speed and height hold; it goes round at that rate, on a circle of
  // radius V^2 / (g tan(phi)).
  const double V = 25, bank = tfc::deg2rad(30), n = 1 / std::cos(bank);
  double x[6] = {0, 0, 100, V, 0, 0};
  const auto turn = [&](const double* s, double* d) {
    plane.derivatives(s, {plane.drag(s[P::airspeed], n), n, bank}, {}, d);
  };
  double xmin = 1e9, xmax = -1e9;
  for (int k = 0; k < 6000; ++k) {  // 60 s
    rk4(x, turn, 0.01);
    xmin = std::min(xmin, x[P::px]);
    xmax = std::max(xmax, x[P::px]);
  }
  CHECK(x[P::airspeed] == Approx(V).epsilon(1e-9));
  CHECK(x[P::gamma] == Approx(0).margin(1e-9));
  CHECK(x[P::pz] == Approx(100).margin(1e-6));
  CHECK(x[P::psi] == Approx(60 * 9.81 * std::tan(bank) / V).epsilon(1e-9));
  CHECK(xmax - xmin == Approx(2 * V * V / (9.81 * std::tan(bank))).epsilon(1e-4));

  // Lost, at 25 m/s level: no thrust, wings level, the lift coefficient of that trim. The
  // phugoid's period is Lanchester's pi sqrt(2) V / g (11.3 s), within the drag's few per
  // cent; it damps onto the glide angle atan(C_D / C_L) = -5.70 deg at V sqrt(cos gamma).
  double y[6] = {0, 0, 3000, V, 0, 0};
  const auto glide = [&](const double* s, double* d) { plane.glide(s, {}, d); };
  std::vector<double> peaks;
  double before = y[P::gamma], rising = 0;
  for (int k = 0; k < 60000; ++k) {  // 600 s, 0.01 s steps
    rk4(y, glide, 0.01);
    const double slope = y[P::gamma] - before;
    if (rising > 0 && slope <= 0 && k * 0.01 < 60) peaks.push_back(k * 0.01);
    rising = slope;
    before = y[P::gamma];
  }
  REQUIRE(peaks.size() >= 3);
  const double period = (peaks.back() - peaks.front()) / double(peaks.size() - 1);
  INFO("phugoid period " << period << " s");
  CHECK(period == Approx(tfc::pi * std::sqrt(2.0) * V / 9.81).epsilon(0.05));
  const double CL = plane.level_lift(25), CD = plane.parasitic_drag + plane.induced_drag_factor() * CL * CL;
  CHECK(y[P::gamma] == Approx(-std::atan(CD / CL)).epsilon(1e-4));
  CHECK(tfc::rad2deg(y[P::gamma]) == Approx(-5.696).margin(0.005));
  CHECK(y[P::airspeed] == Approx(V * std::sqrt(std::cos(y[P::gamma]))).epsilon(1e-4));
  // On the ground it stays.
  double ground[6] = {10, 20, -0.1, 24, -0.1, 1}, d[6];
  plane.glide(ground, {}, d);
  for (double v : d) CHECK(v == 0);
}

TEST_CASE("environment: Dryden turbulence has MIL-F-8785C's intensities, scales and correlations, the current its Gauss-Markov's") {
  // MIL-F-8785C at low altitude, 200 m (656 ft), moderate (W20 = 30 kt): sigma_w = 1.543 m/s,
  // sigma_u = sigma_v = sigma_w / 0.717^0.4 = 1.762 m/s, L_u = L_v = 656 ft / 0.717^1.2 = 298 m, L_w = 200 m.
  const auto d = tfc::DrydenParameters::at(tfc::Turbulence::moderate, 200);
  CHECK(d.sigma_w == Approx(0.1 * 30 * 0.514444).epsilon(1e-12));
  const double a = 0.177 + 0.000823 * 200 / 0.3048;
  CHECK(d.sigma_u == Approx(d.sigma_w / std::pow(a, 0.4)).epsilon(1e-12));
  CHECK(d.sigma_u == Approx(1.762).margin(0.001));
  CHECK(d.L_u == Approx(298.0).margin(0.5));
  CHECK(d.L_w == Approx(200).epsilon(1e-12));
  CHECK(tfc::DrydenParameters::at(tfc::Turbulence::light, 200).sigma_w == Approx(d.sigma_w / 2));
  tfc::EnvironmentConfig c;
  c.wind = {0, 10, 0};
  c.turbulence = tfc::Turbulence::moderate;
  c.current = {0.3, 0, 0};
  c.current_variation = 0.1;
  c.current_time_constant = 600;
  const tfc::Environment e(c, 5);
  // Each realisation's variance is the spectrum's to its grid's tails (1.3 % for the
  // first-order spectrum, less for the second-order ones), and its autocorrelation one scale
  // length on is Dryden's: exp(-1) for u, (1 - 1/2) exp(-1) for v and w.
  const double V = c.turbulence_airspeed;
  for (int i = 1; i <= 5; ++i) {
    INFO("vehicle " << i);
    const auto& u = e.gust(i, 0);
    const auto& v = e.gust(i, 1);
    const auto& w = e.gust(i, 2);
    CHECK(u.autocorrelation(0) == Approx(d.sigma_u * d.sigma_u).epsilon(0.04));
    CHECK(v.autocorrelation(0) == Approx(d.sigma_v * d.sigma_v).epsilon(0.04));
    CHECK(w.autocorrelation(0) == Approx(d.sigma_w * d.sigma_w).epsilon(0.04));
    CHECK(u.autocorrelation(d.L_u / V) / u.autocorrelation(0) == Approx(std::exp(-1.0)).margin(0.03));
    CHECK(v.autocorrelation(d.L_v / V) / v.autocorrelation(0) == Approx(0.5 * std::exp(-1.0)).margin(0.03));
    CHECK(w.autocorrelation(d.L_w / V) / w.autocorrelation(0) == Approx(0.5 * std::exp(-1.0)).margin(0.03));
  }
  // The time series is the realisation: its mean square over a long record is that variance.
  double sum = 0, sum2 = 0;
  const int n = 400000;  // 40 000 s at 0.1 s: a hundred times the longest correlation time
  for (int k = 0; k < n; ++k) {
    const double g = e.wind(0.1 * k, 3).x;  // the wind is north: u is along y, v along -x
    sum += g;
    sum2 += g * g;
  }
  const double mean = sum / n;
  CHECK(mean == Approx(0).margin(0.1));
  CHECK(sum2 / n - mean * mean == Approx(e.gust(3, 1).autocorrelation(0)).epsilon(0.05));
  // The mean wind holds on average; the realisations differ between vehicles; a seed repeats.
  CHECK(e.wind(123.4, 2).x != e.wind(123.4, 4).x);
  const tfc::Environment again(c, 5);
  CHECK(again.wind(77.7, 5).z == e.wind(77.7, 5).z);
  // The current: its mean, a slow variation of sigma 0.1 m/s, correlated over its 600 s.
  double cm = 0, cv = 0;
  for (int k = 0; k < 200000; ++k) {
    const double x = e.current(1.0 * k).x;
    cm += x;
    cv += x * x;
  }
  cm /= 200000;
  CHECK(cm == Approx(0.3).margin(0.02));
  CHECK(std::sqrt(cv / 200000 - cm * cm) == Approx(0.1).epsilon(0.15));
  CHECK(e.current(0).z == 0);
  tfc::EnvironmentConfig bad;
  bad.current_time_constant = 0;
  CHECK_THROWS_WITH(tfc::Environment(bad, 2), Catch::Matchers::Contains("current_time_constant must be > 0"));
}

TEST_CASE("point-mass aircraft: parameters out of range are named", "[errors]") {
  const auto refused = [](tfc::PointMassAircraft p, const std::string& text) {
    INFO(text);
    CHECK_THROWS_WITH(p.check(), Catch::Matchers::Contains(text));
  };
  tfc::PointMassAircraft p{};
  p.load_factor_max = 0.9;
  refused(p, "load_factor_max must be > 1");
  p = {};
  p.bank_limit = 2;
  refused(p, "bank_limit must be in (0, pi/2)");
  p = {};
  p.lift_max = 0.1;  // stalls at 54 m/s
  refused(p, "is not below speed_max 35");
  p = {};
  p.mass = 60;  // too heavy for its motor
  refused(p, "full thrust cannot hold level flight");
}

TEST_CASE("fixed wing: parameters out of range are named", "[errors]") {
  using Catch::Matchers::Contains;
  tfc::FixedWingKinematics plane{};
  plane.speed = 0;
  CHECK_THROWS_WITH(plane.check(), Contains("speed must be > 0, got 0"));
  plane = {};
  plane.bank_limit = tfc::deg2rad(95);
  CHECK_THROWS_WITH(plane.check(), Contains("bank_limit must be in (0, pi/2)"));
}

TEST_CASE("fixed wing autopilot: heading and altitude as first-order lags, within the limits") {
  using P = tfc::FixedWingKinematics;
  const tfc::FixedWingKinematics plane{};
  const tfc::FixedWingAutopilot autopilot{};
  double x[6] = {};
  x[P::h] = 100;
  const double heading = tfc::deg2rad(5);  // small: the bank stays within its limit
  auto c = autopilot.commands(plane, x, heading, 103);
  x[P::bank] = c.bank;  // the inner loop settled
  double dx[6];
  plane.derivatives(x, c.bank, c.flight_path, dx);
  CHECK(dx[P::psi] == Approx(heading / autopilot.heading_time_constant));
  CHECK(c.flight_path == Approx(std::asin(0.3 / 25)));  // climbs at 3 m / 10 s
  // Far off: both commands at their limits, the heading error wrapped (a left turn).
  c = autopilot.commands(plane, x, tfc::deg2rad(-170), 2000);
  CHECK(c.bank == Approx(-plane.bank_limit));
  CHECK(c.flight_path == Approx(plane.flight_path_limit));
  // Flown for 60 s towards a heading of 30 deg and 150 m: both reached.
  double y[6] = {};
  y[P::h] = 100;
  for (int k = 0; k < 6000; ++k) {
    const auto cmd = autopilot.commands(plane, y, tfc::deg2rad(30), 150);
    fly(plane, y, cmd.bank, cmd.flight_path, 0.01);
  }
  CHECK(y[P::psi] == Approx(tfc::deg2rad(30)).margin(1e-3));
  CHECK(y[P::h] == Approx(150).margin(0.5));
}

TEST_CASE("Mariner form: Froude similarity keeps K' and T', and gives the Mariner back at its own scale") {
  const auto same = tfc::NomotoSecondOrder::mariner_form(160.93, 7.7175);
  const auto m = tfc::NomotoSecondOrder::mariner();
  CHECK(same.K == Approx(m.K));
  CHECK(same.T1 == Approx(m.T1));
  CHECK(same.T3 == Approx(m.T3));
  const auto small = tfc::NomotoSecondOrder::mariner_form(2, 1.5);  // the ch6 ship followers'
  CHECK(small.K * 2 / 1.5 == Approx(m.K * 160.93 / 7.7175));
  CHECK(small.T1 == Approx(7.545).margin(1e-3));
  CHECK(tfc::FirstOrderSurge::mariner_form(2, 1.5, 3).time_constant == Approx(6.087).margin(1e-3));
}

TEST_CASE("point tracking: pursuit heads for the moving point, PD is a second-order error loop") {
  const tfc::PointPursuit pursuit{5};
  const tfc::TrackingTarget target{{10, 10, 0}, {1, 0, 0}, {}};
  // v_ref + e / T = (1 + 2, 2): the heading of that velocity, its speed clipped.
  auto c = pursuit.command(target, {0, 0, 0}, std::atan2(2, 3), 100);
  CHECK(c.heading == Approx(std::atan2(2, 3)));
  CHECK(c.speed == Approx(std::hypot(3, 2)));
  c = pursuit.command(target, {0, 0, 0}, std::atan2(2, 3), 1.5);
  CHECK(c.speed == Approx(1.5));
  // Pointing away: turn first, no speed.
  c = pursuit.command(target, {0, 0, 0}, std::atan2(2, 3) + tfc::pi, 100);
  CHECK(c.speed == Approx(0).margin(1e-12));
  const tfc::PdTracking pd{2, 0.5};
  const auto a = pd.acceleration(target, {9, 10, 1}, {1, 0, 0.5});
  CHECK(a.x == Approx(4 * 1));
  CHECK(a.z == Approx(4 * -1 + 2 * -0.5));
  REQUIRE_TFC_ERROR(tfc::PointPursuit{0}.check(), tfc::ErrorCode::invalid_argument, "approach_time must be > 0");
}

TEST_CASE("point mass: the thrust is clipped to its limit, keeping its direction") {
  const tfc::PointMass body{2, 10};
  const double x[6] = {0, 0, 0, 1, 2, 3}, force[3] = {30, 40, 0};
  double dx[6];
  body.derivatives(x, force, dx);
  CHECK(dx[0] == 1);
  CHECK(dx[3] == Approx(6.0 / 2));  // 10 N along (0.6, 0.8) on 2 kg
  CHECK(dx[4] == Approx(8.0 / 2));
  CHECK(dx[5] == 0);
}

}  // namespace tfc_test_models

namespace tfc_test_models_linear {
// The linear models write A and B once: their derivatives are A x + B u, and their
// StateSpace blocks give the same derivatives.
template <typename Model, typename Input>
void holds_to_its_matrices(const Model& model, const Input& u) {
  const auto block = tfc::state_space(model);
  const int n = int(block.states());
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd x = random_matrix(rng, n, 1);
    Eigen::VectorXd dx(n), from_block(n);
    if constexpr (std::is_arithmetic_v<Input>) model.derivatives(x.data(), u, dx.data());
    else model.derivatives(x.data(), u.data(), dx.data());
    Eigen::VectorXd input(block.inputs());
    if constexpr (std::is_arithmetic_v<Input>) input(0) = u;
    else input = Eigen::Map<const Eigen::VectorXd>(u.data(), block.inputs());
    const double* ports[] = {input.data()};
    block.derivatives(tfc::sim::BlockContext{0, x.data(), nullptr, ports}, from_block.data());
    CHECK((dx - from_block).cwiseAbs().maxCoeff() <= 1e-12 * (1 + dx.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("linear models: derivatives, A, B and the StateSpace block agree") {
  holds_to_its_matrices(tfc::NomotoFirstOrder::mariner(), 0.3);
  holds_to_its_matrices(tfc::NomotoSecondOrder::mariner(), -0.2);
  holds_to_its_matrices(tfc::SpringMassDamper{2, 3, 0.5}, 1.5);
  holds_to_its_matrices(tfc::PointMass{2, 10}, Eigen::Vector3d(1, -2, 0.5));  // within the 10 N limit
  // Beyond the limit the point mass clips its thrust; the block (the linear part) does not.
  const tfc::PointMass body{2, 1};
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero(), dx;
  const Eigen::Vector3d F(3, 4, 0);
  body.derivatives(x.data(), F.data(), dx.data());
  CHECK(dx.tail<3>().norm() == Approx(1.0 / 2));
}
}  // namespace tfc_test_models_linear

namespace tfc_test_model_blocks {

namespace {
// The block's own linearisation (dual numbers) against central differences of its
// derivatives and outputs at p: agreement to the differences' own error, 1e-6 of the
// largest entry's scale.
void check_linearisation(const tfc::sim::Block& block, const tfc::sim::OperatingPoint& p) {
  const auto own = tfc::sim::at_point(block, p, [&](const tfc::sim::BlockContext& c) { return block.linearisation(c); });
  REQUIRE(own);
  const auto reference = tfc::sim::difference_linearisation(block, p);
  const auto close = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const char* name) {
    REQUIRE(a.rows() == b.rows());
    REQUIRE(a.cols() == b.cols());
    if (b.size() == 0) return;
    const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
    INFO(name << ": own\n" << a << "\ndifferences\n" << b);
    CHECK((a - b).cwiseAbs().maxCoeff() <= 1e-6 * scale);
  };
  close(own->A, reference.A, "A");
  close(own->B, reference.B, "B");
  close(own->C, reference.C, "C");
  close(own->D, reference.D, "D");
}
tfc::sim::OperatingPoint point(std::initializer_list<double> x, std::initializer_list<double> u) {
  tfc::sim::OperatingPoint p;
  p.x = Eigen::Map<const Eigen::VectorXd>(x.begin(), Eigen::Index(x.size()));
  p.u = Eigen::Map<const Eigen::VectorXd>(u.begin(), Eigen::Index(u.size()));
  return p;
}
}  // namespace

TEST_CASE("model blocks: each nonlinear model's exact linearisation agrees with differences of its derivatives") {
  SECTION("Mariner, turning with sway and a surge loss, the rudder inside its rate limit") {
    check_linearisation(tfc::MarinerBlock{}, point({0.3, 0.004, -0.4, 0.2, 0.05, 100, -50}, {0.06}));
  }
  SECTION("differential drive, turning") {
    check_linearisation(tfc::DifferentialDriveBlock{}, point({0.5, -0.2, 0.7, 0.2, 0.3}, {40, 60}));
  }
  SECTION("fixed wing, banked and climbing") {
    check_linearisation(tfc::FixedWingBlock{}, point({0.4, 0.2, 0.05, 10, 20, 100}, {0.3, 0.1}));
  }
  SECTION("rudder-limited ship, inside the limit") {
    check_linearisation(tfc::RudderLimitedShipBlock{}, point({0.2, 0.01, 0.001, 5, 5, 1.2}, {0.3, 0.5}));
  }
  SECTION("rudder-limited ship, the rudder and the throttle beyond their limits: their columns are zero") {
    const tfc::RudderLimitedShipBlock ship;
    const auto p = point({0.2, 0.01, 0.001, 5, 5, 1.2}, {1.0, 1.5});
    check_linearisation(ship, p);
    CHECK(tfc::sim::linearise(ship, p).B.cwiseAbs().maxCoeff() == 0);
  }
}

TEST_CASE("model blocks: the Mariner's linearisation at service speed has the Nomoto constants of SPEC section 1") {
  const tfc::MarinerBlock mariner;
  const auto L = tfc::sim::linearise(mariner, point({0, 0, 0, 0, 0, 0, 0}, {0}));
  // Sway v (state 3) and yaw rate r (state 1) under the rudder angle delta (state 4).
  Eigen::Matrix2d A;
  A << L.A(3, 3), L.A(3, 1), L.A(1, 3), L.A(1, 1);
  const Eigen::Vector2d B(L.A(3, 4), L.A(1, 4));
  const double det = A.determinant(), sum = -A.trace() / det, product = 1 / det;
  const double K = (A(1, 0) * B(0) - A(0, 0) * B(1)) / det, root = std::sqrt(sum * sum - 4 * product);
  const double T1 = (sum + root) / 2, T2 = (sum - root) / 2, T3 = B(1) / (K * det);
  // The model's own reading by central differences, and SPEC's rounded constants.
  const auto nomoto = mariner.ship.linearised_nomoto();
  CHECK(K == Approx(nomoto.K).epsilon(1e-6));
  CHECK(T1 == Approx(nomoto.T1).epsilon(1e-6));
  CHECK(T2 == Approx(nomoto.T2).epsilon(1e-6));
  CHECK(T3 == Approx(nomoto.T3).epsilon(1e-6));
  const auto spec = tfc::NomotoSecondOrder::mariner();
  INFO("K " << K << " T1 " << T1 << " T2 " << T2 << " T3 " << T3);
  CHECK(K == Approx(spec.K).epsilon(0.03));
  CHECK(T1 == Approx(spec.T1).epsilon(0.03));
  CHECK(T2 == Approx(spec.T2).epsilon(0.03));
  CHECK(T3 == Approx(spec.T3).epsilon(0.03));
  // The rudder servo inside its rate limit: delta' = (command - delta) / its time constant.
  CHECK(L.B(4, 0) == Approx(1 / mariner.ship.rudder_time_constant));
  CHECK(L.A(4, 4) == Approx(-1 / mariner.ship.rudder_time_constant));
}

TEST_CASE("model blocks: a diagram's linearisation composes its blocks' and agrees with differences of the whole") {
  // The Mariner under a heading PD on its states, u = -K x (psi and r), at a turning point.
  Eigen::Matrix<double, 1, 7> K = Eigen::Matrix<double, 1, 7>::Zero();
  K(0) = 2;
  K(1) = 60;
  tfc::sim::DiagramBuilder b;
  b.add("ship", tfc::MarinerBlock{});
  b.add("pd", tfc::state_feedback(K));
  b.connect("ship.x", "pd.x");
  b.connect("pd.u", "ship.u");
  b.export_output("ship.y", "heading");
  const auto loop = b.build();
  const auto p = point({0.3, 0.004, -0.4, 0.2, 0.05, 100, -50}, {});
  const auto own = tfc::sim::at_point(loop, p, [&](const tfc::sim::BlockContext& c) { return loop.linearisation(c); });
  REQUIRE(own);
  // The loop's A: the ship's A - B K, the ship linearised where the PD holds its rudder, -K x.
  const auto ship = tfc::sim::linearise(tfc::MarinerBlock{}, point({0.3, 0.004, -0.4, 0.2, 0.05, 100, -50}, {-K.dot(p.x)}));
  CHECK((own->A - (ship.A - ship.B * K)).cwiseAbs().maxCoeff() <= 1e-12);
  check_linearisation(loop, p);
}

}  // namespace tfc_test_model_blocks
