// Estimation on the block layer: the noise source, the sensors, the Kalman filter and the
// extended one, run in diagrams on the exact engine; their consistency by Monte Carlo.
#include <cmath>
#include <numeric>
#include <tfc/core/state_space.hpp>
#include <tfc/estimation/consistency.hpp>
#include <tfc/estimation/extended_kalman_filter.hpp>
#include <tfc/estimation/kalman_filter.hpp>
#include <tfc/estimation/sensor.hpp>
#include <tfc/estimation/sensor_models.hpp>
#include <tfc/estimation/unscented_kalman_filter.hpp>
#include <tfc/sim/block_system.hpp>
#include <tfc/sim/engine.hpp>
#include <tfc/sim/white_noise.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_estimation {

using tfc::ErrorCode;
using tfc::sim::DiagramBuilder;
using Eigen::MatrixXd;
using Eigen::VectorXd;

/// A cart on a line, x = (position, velocity), pushed by white acceleration noise of
/// intensity q: x' = A x + G w; its position read every T with the noise sigma.
struct Cart {
  double q = 1, sigma = 0.5, T = 0.1;
  MatrixXd A = (MatrixXd(2, 2) << 0, 1, 0, 0).finished();
  MatrixXd G = (MatrixXd(2, 1) << 0, 1).finished();
  MatrixXd C = (MatrixXd(1, 2) << 1, 0).finished();
  VectorXd x0 = VectorXd::Zero(2);
  MatrixXd P0 = (MatrixXd(2, 2) << 1, 0, 0, 0.25).finished();

  tfc::FilterSpec filter(double q_filter) const {
    tfc::FilterSpec s;
    s.period = T;
    s.G = G;
    s.QN = MatrixXd::Constant(1, 1, q_filter);
    s.RN = MatrixXd::Constant(1, 1, sigma * sigma);
    s.x0 = x0;
    s.P0 = P0;
    return s;
  }
  tfc::KalmanModel model() const { return {A, MatrixXd(2, 0), C, MatrixXd(1, 0), false}; }
  tfc::SensorSpec sensor(std::uint64_t seed) const {
    tfc::SensorSpec s;
    s.name = "position";
    s.channels = {{"p", sigma}};
    s.period = T;
    s.seed = seed;
    return s;
  }
  /// The plant starting at a draw of N(x0, P0), the noise, the sensor and `filter`; the
  /// exported truth "x", estimate "x_hat", "P", "nis" and "nis_dof".
  template <typename Filter>
  tfc::sim::BlockSystem loop(const Filter& filter, std::uint64_t seed) const {
    tfc::StateSpace<double, 2, 1, 2> plant(A, G, Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero());
    const Eigen::LLT<MatrixXd> root(P0);
    plant.x0 = x0 + root.matrixL() * Eigen::Vector2d(tfc::sim::counter_normal(seed, 100, 0), tfc::sim::counter_normal(seed, 101, 0));
    tfc::StateSpace<double, 0, 2, 1> pick(Eigen::Matrix<double, 0, 0>(), Eigen::Matrix<double, 0, 2>(), Eigen::Matrix<double, 1, 0>(),
                                          C);
    DiagramBuilder b;
    b.add("noise", tfc::sim::WhiteNoise(MatrixXd::Constant(1, 1, q), T / 10, seed));
    b.add("plant", plant);
    b.add("pick", pick);
    b.add("sensor", tfc::Sensor(sensor(seed)));
    b.add("filter", filter);
    b.connect("noise.w", "plant.u");
    b.connect("plant.y", "pick.u");
    b.connect("pick.y", "sensor.u");
    b.connect("sensor.y", "filter.y");
    b.connect("sensor.taken", "filter.y_taken");
    b.export_output("plant.y", "x");
    b.export_output("sensor.y", "z");
    b.export_output("filter.x_hat", "x_hat");
    b.export_output("filter.P", "P");
    b.export_output("filter.nis", "nis");
    b.export_output("filter.nis_dof", "nis_dof");
    return tfc::sim::BlockSystem(b.build());
  }
};

/// The scenarios' default engine: the exact one where the loop is linear between its events.
tfc::sim::SimulationOptions options(double start, double end, double interval) {
  tfc::sim::SimulationOptions o(start, end, interval);
  o.engine = tfc::sim::Engine::automatic;
  return o;
}

std::vector<double> column(const tfc::sim::SimulationResult& r, const std::string& name) { return r.table.column(name); }

TEST_CASE("white noise: held samples of covariance W / h, the same from the same seed") {
  const MatrixXd W = (MatrixXd(2, 2) << 2, 0.6, 0.6, 0.5).finished();
  const double h = 0.01;
  const auto noise = [&] {
    DiagramBuilder b;
    b.add("w", tfc::sim::WhiteNoise(W, h, 7));
    // Integrated: a system to simulate has states.
    b.add("sum", tfc::StateSpace<double, 2, 2, 2>(Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Identity(),
                                                  Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Zero()));
    b.connect("w.w", "sum.u");
    b.export_output("w.w", "w");
    return tfc::sim::BlockSystem(b.build());
  };
  auto system = noise();
  const auto r = tfc::sim::simulate_on_engine(system, options(0, 400, h));
  const auto w1 = column(r, "w_1"), w2 = column(r, "w_2");
  REQUIRE(w1.size() == 40001);
  MatrixXd S = MatrixXd::Zero(2, 2);
  for (std::size_t k = 0; k < w1.size(); ++k) {
    const Eigen::Vector2d v(w1[k], w2[k]);
    S += v * v.transpose();
  }
  S /= double(w1.size());
  // 40 001 samples: the sample covariance's relative error is some sqrt(2 / 40 001) = 0.7 %.
  CHECK(S(0, 0) == Approx(W(0, 0) / h).epsilon(0.03));
  CHECK(S(1, 1) == Approx(W(1, 1) / h).epsilon(0.03));
  CHECK(S(0, 1) == Approx(W(0, 1) / h).epsilon(0.05));
  auto again = noise();
  CHECK(column(tfc::sim::simulate_on_engine(again, options(0, 1, h)), "w_1")[57] == w1[57]);
  REQUIRE_TFC_ERROR(tfc::sim::WhiteNoise(-W, h, 1), ErrorCode::not_positive_semidefinite, "W is not positive semidefinite");
  REQUIRE_TFC_ERROR(tfc::sim::WhiteNoise(W, 0, 1), ErrorCode::invalid_argument, "the period must be > 0");
}

/// A sensor reading the ramp u = t (x1' = x2, x2' = 0, x2(0) = 1), run for `end` s and
/// recorded every `interval`: its readings and their times.
std::pair<std::vector<double>, std::vector<double>> read_ramp(const tfc::SensorSpec& spec, double end, double interval) {
  tfc::StateSpace<double, 2, 0, 1> ramp((Eigen::Matrix2d() << 0, 1, 0, 0).finished(), Eigen::Matrix<double, 2, 0>(),
                                        Eigen::RowVector2d(1, 0), Eigen::Matrix<double, 1, 0>());
  ramp.x0 << 0, 1;
  DiagramBuilder b;
  b.add("ramp", ramp);
  b.add("sensor", tfc::Sensor(spec));
  b.connect("ramp.y", "sensor.u");
  b.export_output("sensor.y", "y");
  b.export_output("sensor.taken", "taken");
  tfc::sim::BlockSystem system(b.build());
  const auto r = tfc::sim::simulate_on_engine(system, options(0, end, interval));
  return {column(r, "y"), column(r, "taken")};
}

TEST_CASE("sensor: held between its ticks, quantised, late by whole periods, -inf before its first delivery") {
  tfc::SensorSpec spec;
  spec.name = "ramp";
  spec.channels = {{"u"}};
  spec.channels[0].quantum = 0.05;
  spec.period = 0.1;
  const auto [y, taken] = read_ramp(spec, 2, 0.05);
  REQUIRE(y.size() == 41);
  for (std::size_t k = 0; k < y.size(); ++k) {  // recorded at 0.05 k: the reading of the tick at or before
    const double tick = 0.1 * double(k / 2);
    CHECK(y[k] == Approx(tick).margin(1e-12));
    CHECK(taken[k] == Approx(tick).margin(1e-12));
  }
  spec.latency = 3;
  const auto [late, late_taken] = read_ramp(spec, 2, 0.1);
  for (std::size_t k = 0; k < late.size(); ++k) {
    if (k < 3) {
      CHECK(std::isinf(late_taken[k]));
      CHECK(late[k] == 0);
    } else {
      CHECK(late[k] == Approx(0.1 * double(k - 3)).margin(1e-12));
      CHECK(late_taken[k] == Approx(0.1 * double(k - 3)).margin(1e-12));
    }
  }
}

TEST_CASE("sensor: its white noise, bias, random walk and dropouts have the statistics asked for") {
  tfc::SensorSpec spec;
  spec.name = "noisy";
  spec.channels = {{"u"}};
  spec.channels[0].sigma = 0.2;
  spec.channels[0].bias = 1;
  spec.period = 0.1;
  spec.seed = 11;
  const std::size_t n = 10001;
  {
    const auto [y, taken] = read_ramp(spec, 1000, 0.1);
    REQUIRE(y.size() == n);
    double mean = 0, square = 0;
    for (std::size_t k = 0; k < n; ++k) mean += y[k] - 0.1 * double(k);
    mean /= double(n);
    for (std::size_t k = 0; k < n; ++k) square += std::pow(y[k] - 0.1 * double(k) - mean, 2);
    CHECK(mean == Approx(1).margin(3 * 0.2 / std::sqrt(double(n))));
    CHECK(std::sqrt(square / double(n - 1)) == Approx(0.2).epsilon(0.03));  // 10 000 samples: 0.7 % standard error
  }
  spec.channels[0].sigma = 0;
  spec.channels[0].bias = 0;
  spec.channels[0].bias_walk = 0.1;  // increments of 0.1 sqrt(0.1) = 0.0316 per sample
  {
    const auto [y, taken] = read_ramp(spec, 1000, 0.1);
    double square = 0;
    for (std::size_t k = 1; k < n; ++k) square += std::pow(y[k] - y[k - 1] - 0.1, 2);
    CHECK(std::sqrt(square / double(n - 1)) == Approx(0.1 * std::sqrt(0.1)).epsilon(0.03));
  }
  spec.channels[0].bias_walk = 0;
  spec.dropout = 0.3;
  {
    const auto [y, taken] = read_ramp(spec, 1000, 0.1);
    std::size_t delivered = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const bool fresh = std::abs(taken[k] - 0.1 * double(k)) < 1e-9;
      delivered += fresh ? 1 : 0;
      if (fresh) CHECK(y[k] == Approx(0.1 * double(k)).margin(1e-9));
      else if (k > 0) CHECK(y[k] == y[k - 1]);  // a lost sample leaves the last reading
    }
    // Binomial: 0.7 of 10 001, standard deviation 0.0046.
    CHECK(double(delivered) / double(n) == Approx(0.7).margin(0.015));
  }
}

TEST_CASE("sensor: an angle wraps to within pi, and bad keys are refused naming the sensor") {
  tfc::SensorSpec spec;
  spec.name = "compass";
  spec.channels = {{"heading"}};
  spec.channels[0].angle = true;
  spec.period = 0.5;
  const auto [y, taken] = read_ramp(spec, 10, 0.5);
  for (std::size_t k = 0; k < y.size(); ++k) CHECK(y[k] == Approx(tfc::wrap_angle(0.5 * double(k))).margin(1e-12));
  spec.period = 0;
  REQUIRE_TFC_ERROR(tfc::Sensor{spec}, ErrorCode::invalid_argument, "sensor 'compass': the period must be > 0 s, got 0");
  spec.period = 1;
  spec.channels[0].sigma = -1;
  REQUIRE_TFC_ERROR(tfc::Sensor{spec}, ErrorCode::invalid_argument, "channel 'heading': sigma must be finite and >= 0");
  spec.channels[0].sigma = 0;
  spec.dropout = 1;
  REQUIRE_TFC_ERROR(tfc::Sensor{spec}, ErrorCode::invalid_argument, "the dropout probability must be in [0, 1)");
}

/// A sensor reading the constant input `values` for `end` s: its readings, one row per
/// output interval.
std::vector<std::vector<double>> read_constant(const tfc::SensorSpec& spec, const VectorXd& values, double end, double interval) {
  const Eigen::Index n = values.size();
  tfc::StateSpace<double, Eigen::Dynamic, 0, Eigen::Dynamic> source(MatrixXd::Zero(n, n), MatrixXd(n, 0), MatrixXd::Identity(n, n),
                                                                    MatrixXd(n, 0));
  source.x0 = values;
  DiagramBuilder b;
  b.add("source", source);
  b.add("sensor", tfc::Sensor(spec));
  b.connect("source.y", "sensor.u");
  b.export_output("sensor.y", "y");
  tfc::sim::BlockSystem system(b.build());
  const auto r = tfc::sim::simulate_on_engine(system, options(0, end, interval));
  std::vector<std::vector<double>> rows;
  for (std::size_t k = 0; k < r.table.column("t").size(); ++k) {
    rows.emplace_back();
    for (std::size_t i = 0; i < spec.channels.size(); ++i)
      rows.back().push_back(r.table.column(spec.channels.size() == 1 ? "y" : "y_" + std::to_string(i + 1))[k]);
  }
  return rows;
}

TEST_CASE("sensor models: the NXT ultrasonic in whole centimetres, GPS, compass, range and bearing, the light pair") {
  // The ultrasonic sensor at 0.4237 m: whole centimetres about 42.37 cm, sigma 0.5 cm.
  const auto us = read_constant(tfc::nxt_ultrasonic(3), VectorXd::Constant(1, 0.4237), 30, 0.03);
  REQUIRE(us.size() == 1001);
  double mean = 0;
  for (const auto& row : us) {
    CHECK(std::abs(100 * row[0] - std::round(100 * row[0])) < 1e-9);
    mean += row[0] / double(us.size());
  }
  CHECK(mean == Approx(0.4237).margin(0.0005));  // rounding after a noise of 0.5 cm leaves no bias to speak of
  CHECK(tfc::measurement_covariance(tfc::nxt_ultrasonic(3))(0, 0) == Approx(0.005 * 0.005 + 0.01 * 0.01 / 12));
  // Range and bearing from (1, 1) to (4, 5), noise-free: 5 m at atan2(4, 3).
  const auto rb = read_constant(tfc::range_bearing(0, 0, 0.5, 1), (VectorXd(4) << 1, 1, 4, 5).finished(), 1, 0.5);
  CHECK(rb.back()[0] == Approx(5).epsilon(1e-14));
  CHECK(rb.back()[1] == Approx(std::atan2(4, 3)).epsilon(1e-14));
  // A GPS of sigma 2 m at 1 Hz, a compass of 1 degree in steps of 0.1 degree.
  const auto fix = read_constant(tfc::gps(2, 1, 9), (VectorXd(2) << 100, -50).finished(), 2000, 1);
  double sx = 0, sy = 0;
  for (const auto& row : fix) sx += std::pow(row[0] - 100, 2), sy += std::pow(row[1] + 50, 2);
  CHECK(std::sqrt(sx / double(fix.size())) == Approx(2).epsilon(0.06));  // 2001 samples: 1.6 % standard error
  CHECK(std::sqrt(sy / double(fix.size())) == Approx(2).epsilon(0.06));
  const double step = tfc::deg2rad(0.1);
  const auto heading = read_constant(tfc::compass(tfc::deg2rad(1), 0.1, 4, step), VectorXd::Constant(1, 3.1), 10, 0.1);
  for (const auto& row : heading) {
    CHECK(std::abs(row[0] / step - std::round(row[0] / step)) < 1e-6);
    CHECK(std::abs(tfc::wrap_angle(row[0] - 3.1)) < tfc::deg2rad(5));  // 3.1 rad is near pi: some readings wrap to -pi
  }
  // The light pair: a source straight ahead at the reference distance lights both sensors alike.
  const auto light = read_constant(tfc::nxt_light_pair(1, 0.05), (VectorXd(5) << 0, 0, 0, 0.4, 0).finished(), 0.1, 0.05);
  CHECK(light.back()[0] == light.back()[1]);
  CHECK(light.back()[0] == std::round(10 + 40 * std::pow(std::cos(tfc::deg2rad(20)), 2)));
}

/// The textbook filter on the recorded readings: x_k|k from x_k-1|k-1 and z_k.
std::vector<VectorXd> textbook_filter(const tfc::KalmanFilter& kf, const Cart& cart, const std::vector<double>& z) {
  VectorXd x = cart.x0;
  MatrixXd P = cart.P0;
  std::vector<VectorXd> out;
  for (std::size_t k = 0; k < z.size(); ++k) {
    if (k > 0) {
      x = kf.Phi() * x;
      P = kf.Phi() * P * kf.Phi().transpose() + kf.Qd();
    }
    const double S = (cart.C * P * cart.C.transpose())(0, 0) + cart.sigma * cart.sigma;
    const VectorXd K = P * cart.C.transpose() / S;
    x += K * (z[k] - (cart.C * x)(0));
    P = (MatrixXd::Identity(2, 2) - K * cart.C) * P;
    out.push_back(x);
  }
  return out;
}

TEST_CASE("Kalman filter: in a diagram it is the textbook filter on the readings of its ticks, and converges to dlqe's") {
  const Cart cart;
  const tfc::KalmanFilter kf(cart.model(), cart.filter(cart.q));
  // The process noise over a period, by Van Loan: q [T^3/3 T^2/2; T^2/2 T] for the cart.
  const double T = cart.T;
  CHECK(kf.Qd()(0, 0) == Approx(T * T * T / 3).epsilon(1e-12));
  CHECK(kf.Qd()(0, 1) == Approx(T * T / 2).epsilon(1e-12));
  CHECK(kf.Qd()(1, 1) == Approx(T).epsilon(1e-12));
  CHECK(kf.Phi()(0, 1) == Approx(T).epsilon(1e-14));
  auto system = cart.loop(kf, 3);
  const auto r = tfc::sim::simulate_on_engine(system, options(0, 30, T));
  CHECK(r.stats.engine == "exact");
  const auto z = column(r, "z"), x1 = column(r, "x_hat_1"), x2 = column(r, "x_hat_2");
  REQUIRE(z.size() == 301);
  const auto reference = textbook_filter(kf, cart, z);
  // A row at a tick holds the signals before the tick's update: the reading z_k (the
  // sensor shows its delivery from the tick on) beside x_k-1|k-1; x_k|k is in the next row.
  double worst = 0;
  for (std::size_t k = 0; k + 1 < z.size(); ++k)
    worst = std::max({worst, std::abs(x1[k + 1] - reference[k](0)), std::abs(x2[k + 1] - reference[k](1))});
  CHECK(worst < 1e-12);
  // After 30 s the covariance is the steady state's (the DARE of dlqe, filter form).
  const tfc::KalmanFilter steady(cart.model(), cart.filter(cart.q), true);
  const auto& ss = *steady.steady_gain();
  const MatrixXd P_end = Eigen::Map<const Eigen::Matrix2d>(
      std::vector<double>{column(r, "P_1").back(), column(r, "P_2").back(), column(r, "P_3").back(), column(r, "P_4").back()}.data());
  CHECK((P_end - ss.P_posterior).norm() < 1e-9 * ss.P_posterior.norm());
  // The DARE's fixed point: P- = Phi P+ Phi^T + Qd.
  CHECK((kf.Phi() * ss.P_posterior * kf.Phi().transpose() + kf.Qd() - ss.P_prior).norm() < 1e-12 * ss.P_prior.norm());
  // The steady-state filter's estimate joins the time-varying one's.
  auto steady_system = cart.loop(steady, 3);
  const auto s = tfc::sim::simulate_on_engine(steady_system, options(0, 30, T));
  CHECK(std::abs(column(s, "x_hat_1").back() - x1.back()) < 1e-6);
  CHECK(std::abs(column(s, "x_hat_2").back() - x2.back()) < 1e-6);
}

TEST_CASE("extended Kalman filter: on a linear plant it is the Kalman filter, to 1e-12 with its own Jacobians") {
  const Cart cart;
  const tfc::KalmanFilter kf(cart.model(), cart.filter(cart.q));
  const tfc::StateSpace<double, 2, 0, 1> model(cart.A, Eigen::Matrix<double, 2, 0>(), cart.C, Eigen::Matrix<double, 1, 0>());
  const auto run = [&](const auto& filter) {
    auto system = cart.loop(filter, 5);
    return tfc::sim::simulate_on_engine(system, options(0, 20, cart.T));
  };
  const auto a = run(kf), b = run(tfc::ExtendedKalmanFilter(model, cart.filter(cart.q))),
             c = run(tfc::ExtendedKalmanFilter(model, cart.filter(cart.q), tfc::Jacobians::differences));
  double own = 0, differences = 0;
  for (const char* name : {"x_hat_1", "x_hat_2", "P_1", "P_2", "P_4"}) {
    const auto ka = column(a, name), kb = column(b, name), kc = column(c, name);
    for (std::size_t k = 0; k < ka.size(); ++k)
      own = std::max(own, std::abs(ka[k] - kb[k])), differences = std::max(differences, std::abs(ka[k] - kc[k]));
  }
  CHECK(own < 1e-12);
  CHECK(differences < 1e-7);
}

TEST_CASE("unscented Kalman filter: on a linear plant it is the Kalman filter, and it holds a bearing across pi") {
  const Cart cart;
  const tfc::KalmanFilter continuous(cart.model(), cart.filter(cart.q));
  const MatrixXd Phi = continuous.Phi(), Qd = continuous.Qd();
  // The same filter on the discrete model: x[k+1] = Phi x[k] + w[k], E[w w^T] = Qd.
  tfc::FilterSpec spec = cart.filter(cart.q);
  spec.G = MatrixXd::Identity(2, 2);
  spec.QN = Qd;
  const tfc::KalmanFilter kf({Phi, MatrixXd(2, 0), cart.C, MatrixXd(1, 0), true}, spec);
  tfc::UnscentedModel model{2, 0, 1, [&](const VectorXd& x, const VectorXd&) { return VectorXd(Phi * x); },
                            [&](const VectorXd& x, const VectorXd&) { return VectorXd(cart.C * x); }};
  const auto run = [&](const auto& filter) {
    auto system = cart.loop(filter, 8);
    return tfc::sim::simulate_on_engine(system, options(0, 20, cart.T));
  };
  const auto a = run(kf), b = run(tfc::UnscentedKalmanFilter(model, spec));
  double worst = 0;
  for (const char* name : {"x_hat_1", "x_hat_2", "P_1", "P_2", "P_4", "nis"}) {
    const auto ka = column(a, name), kb = column(b, name);
    for (std::size_t k = 0; k < ka.size(); ++k) worst = std::max(worst, std::abs(ka[k] - kb[k]));
  }
  CHECK(worst < 1e-12);
  // A still target at (-10, 0.05), seen from the origin: its bearing, pi - 0.005, wraps
  // under noise of 0.01 rad; the range has 0.1 m.
  tfc::UnscentedModel seen{2, 0, 2, [](const VectorXd& x, const VectorXd&) { return x; },
                           [](const VectorXd& x, const VectorXd&) {
                             return VectorXd((VectorXd(2) << x.norm(), std::atan2(x(1), x(0))).finished());
                           }};
  tfc::FilterSpec still;
  still.period = 0.1;
  still.G = MatrixXd::Identity(2, 2);
  still.QN = MatrixXd::Identity(2, 2) * 1e-12;
  const auto sensor = tfc::range_bearing(0.1, 0.01, 0.1, 3);
  still.RN = tfc::measurement_covariance(sensor);
  still.x0 = Eigen::Vector2d(-9, 1);
  still.P0 = MatrixXd::Identity(2, 2);
  still.angle_rows = {1};
  tfc::StateSpace<double, 4, 0, 4> scene(Eigen::Matrix4d::Zero(), Eigen::Matrix<double, 4, 0>(), Eigen::Matrix4d::Identity(),
                                         Eigen::Matrix<double, 4, 0>());
  scene.x0 << 0, 0, -10, 0.05;
  DiagramBuilder d;
  d.add("scene", scene);
  d.add("sensor", tfc::Sensor(sensor));
  d.add("ukf", tfc::UnscentedKalmanFilter(seen, still));
  d.connect("scene.y", "sensor.u");
  d.connect("sensor.y", "ukf.y");
  d.connect("sensor.taken", "ukf.y_taken");
  d.export_output("ukf.x_hat", "x_hat");
  d.export_output("sensor.y", "z");
  tfc::sim::BlockSystem system(d.build());
  const auto r = tfc::sim::simulate_on_engine(system, options(0, 10, 0.1));
  const auto bearing = column(r, "z_2");
  CHECK(*std::max_element(bearing.begin(), bearing.end()) > 3.1);  // readings on both sides of pi
  CHECK(*std::min_element(bearing.begin(), bearing.end()) < -3.1);
  // 100 readings: the estimate's sigma is some 0.01 m in range, 0.01 m across.
  CHECK(std::abs(column(r, "x_hat_1").back() + 10) < 0.05);
  CHECK(std::abs(column(r, "x_hat_2").back() - 0.05) < 0.05);
}

TEST_CASE("Kalman filter: a covariance that is not positive, a period of 0 and an unobservable pair are refused") {
  const Cart cart;
  auto spec = cart.filter(-1);
  REQUIRE_TFC_ERROR(tfc::KalmanFilter(cart.model(), spec), ErrorCode::not_positive_semidefinite,
                    "tfc::KalmanFilter: QN is not positive semidefinite: its smallest eigenvalue is -1");
  spec = cart.filter(1);
  spec.RN(0, 0) = 0;
  REQUIRE_TFC_ERROR(tfc::KalmanFilter(cart.model(), spec), ErrorCode::not_positive_definite, "tfc::KalmanFilter: RN is not positive definite");
  spec = cart.filter(1);
  spec.P0(0, 0) = -1;
  REQUIRE_TFC_ERROR(tfc::KalmanFilter(cart.model(), spec), ErrorCode::not_positive_semidefinite, "P0 is not positive semidefinite");
  spec = cart.filter(1);
  spec.period = 0;
  REQUIRE_TFC_ERROR(tfc::KalmanFilter(cart.model(), spec), ErrorCode::invalid_argument, "the period must be > 0 s, got 0");
  auto velocity_only = cart.model();
  velocity_only.C = (MatrixXd(1, 2) << 0, 1).finished();  // the position is seen by no one
  REQUIRE_TFC_ERROR(tfc::KalmanFilter(velocity_only, cart.filter(1)), ErrorCode::not_stabilisable,
                    "tfc::KalmanFilter: (A, C) is not detectable: the eigenvalue 1 + 0i of A has |z| >= 1 and is unobservable");
  const tfc::StateSpace<double, 2, 0, 1> blind(cart.A, Eigen::Matrix<double, 2, 0>(), velocity_only.C, Eigen::Matrix<double, 1, 0>());
  REQUIRE_TFC_ERROR(tfc::ExtendedKalmanFilter(blind, cart.filter(1)), ErrorCode::not_stabilisable,
                    "tfc::ExtendedKalmanFilter (linearised at x0): (A, C) is not detectable");
}

/// The averages over `runs` Monte Carlo runs of the NEES and the NIS at each tick.
tfc::Consistency monte_carlo(const Cart& cart, double q_filter, int runs) {
  const tfc::KalmanFilter kf(cart.model(), cart.filter(q_filter));
  std::vector<tfc::sim::Recorder> tables;
  for (int run = 0; run < runs; ++run) {
    auto system = cart.loop(kf, std::uint64_t(1000 + run));
    tables.push_back(tfc::sim::simulate_on_engine(system, options(0, 20, cart.T)).table);
  }
  return tfc::consistency_of_runs(tables, 2);
}

TEST_CASE("Kalman filter: over 100 runs the tuned filter's NEES and NIS lie in their 95 percent bands, one with Q / 100 does not") {
  const Cart cart;
  const int runs = 100;
  const auto band = tfc::average_chi_square_band(2, runs);
  CHECK(band.lower == Approx(1.62728).epsilon(1e-4));  // scipy.stats.chi2.ppf(0.025, 200) / 100
  CHECK(band.upper == Approx(2.4106).epsilon(1e-4));
  const auto [nees, nis] = monte_carlo(cart, cart.q, runs);
  const auto [bad_nees, bad_nis] = monte_carlo(cart, cart.q / 100, runs);
  CHECK(nis.band.lower == Approx(0.74222).epsilon(1e-4));  // scipy.stats.chi2.ppf(0.025, 100) / 100
  INFO("tuned: NEES inside " << nees.share_inside() << ", NIS inside " << nis.share_inside()
                             << "; Q / 100: NEES inside " << bad_nees.share_inside() << ", NIS inside " << bad_nis.share_inside());
  // 201 correlated ticks: 95 % expected inside; 85 % leaves room for the correlation.
  CHECK(nees.share_inside() >= 0.85);
  CHECK(nis.share_inside() >= 0.85);
  CHECK(bad_nees.share_inside() <= 0.15);
  CHECK(bad_nis.share_inside() <= 0.2);
  const double mean_nees = std::accumulate(nees.average.begin(), nees.average.end(), 0.0) / double(nees.average.size());
  CHECK(mean_nees == Approx(2).epsilon(0.1));
  CHECK(std::accumulate(bad_nees.average.begin() + 100, bad_nees.average.end(), 0.0) / 100 > 2 * band.upper);
}

}  // namespace tfc_test_estimation
