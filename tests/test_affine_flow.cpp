// The exact flow of x' = A x + b (tfc/sim/affine_flow.hpp): spans against closed forms,
// roots against their exact times, the grazing double crossing, the errors.
#include <tfc/sim/affine_flow.hpp>

#include <cmath>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_affine_flow {

using Catch::Matchers::Contains;
using Flow1 = tfc::sim::AffineFlow<1>;
using Flow2 = tfc::sim::AffineFlow<2>;

namespace {
Flow1::Matrix scalar(double a) { return Flow1::Matrix::Constant(a); }
Flow1::Vector vector(double a) { return Flow1::Vector::Constant(a); }
Flow2::Matrix matrix(double a, double b, double c, double d) { return (Flow2::Matrix() << a, b, c, d).finished(); }
Flow2::Vector vector(double a, double b) { return {a, b}; }
Flow2::RowVector row(double a, double b) { return {a, b}; }
constexpr double pi = 3.14159265358979323846;

/// x'' + 2 zeta w x' + w^2 x = F: the state [x, x'] at t from [x0, v0] (underdamped).
std::pair<double, double> oscillator(double w, double zeta, double F, double x0, double v0, double t) {
  const double xs = F / (w * w), wd = w * std::sqrt(1 - zeta * zeta), a = x0 - xs, s = zeta * w;
  const double c = std::cos(wd * t), sn = std::sin(wd * t), e = std::exp(-s * t);
  const double bcoef = (v0 + s * a) / wd;
  return {xs + e * (a * c + bcoef * sn), e * (-s * (a * c + bcoef * sn) + (-a * wd * sn + bcoef * wd * c))};
}
}  // namespace

TEST_CASE("affine flow: a scalar decay with a constant input, at any span, to rounding", "[affine]") {
  const double a = -2, b = 3, x0 = 1;
  const Flow1 flow(scalar(a), 0.5);
  for (double s : {0.5, 0.37, 0.125, 1e-6, 0.0}) {
    Flow1::Vector x = vector(x0);
    flow.advance(x, vector(b), s);
    const double exact = std::exp(a * s) * x0 + std::expm1(a * s) / a * b;
    CHECK(x(0) == Approx(exact).epsilon(1e-14));
  }
}

TEST_CASE("affine flow: a stiff damped oscillator under a force, over 700 s of steps", "[affine]") {
  // The links' relay filter: w = 300 rad/s, zeta = 0.9, so ||A|| h = 9000 h is far past
  // the series: the ladder squares down to it.
  const double w = 300, zeta = 0.9, F = 1e4, h = 0.1;
  const Flow2 flow(matrix(0, 1, -w * w, -2 * zeta * w), h);
  const Flow2::Vector b = vector(0, F);
  Flow2::Vector x = vector(0.2, -5);
  flow.advance(x, b, 0.0123);
  const auto [x1, v1] = oscillator(w, zeta, F, 0.2, -5, 0.0123);
  CHECK(x(0) == Approx(x1).epsilon(1e-13));
  CHECK(x(1) == Approx(v1).epsilon(1e-12));
  // An undamped oscillator for 7000 steps: the phase error stays at rounding.
  const double w2 = 2 * pi / 10;  // a 10 s period
  const Flow2 undamped(matrix(0, 1, -w2 * w2, 0), h);
  Flow2::Vector y = vector(1, 0);
  for (int k = 0; k < 7000; ++k) undamped.advance(y, vector(0, 0), h);
  CHECK(y(0) == Approx(std::cos(w2 * 700)).margin(1e-11));
  CHECK(y(1) == Approx(-w2 * std::sin(w2 * 700)).margin(1e-11));
}

TEST_CASE("affine flow: the first root of c x + g0, to the resolution of the time axis", "[affine]") {
  // x = cos(w t): x = 0.5 at w t = pi / 3.
  const double w = 3;
  const Flow2 flow(matrix(0, 1, -w * w, 0), 1.0);
  Flow2::Vector x = vector(1, 0);
  const auto stop = flow.advance_to_root(x, vector(0, 0), row(1, 0), -0.5, 1.0);
  REQUIRE(stop.root);
  CHECK(stop.elapsed == Approx(pi / 3 / w).epsilon(1e-14));
  CHECK(x(0) == Approx(0.5).epsilon(1e-13));  // at the root, to rounding
  // No root within the span: the state is advanced to its end.
  Flow2::Vector y = vector(1, 0);
  const auto none = flow.advance_to_root(y, vector(0, 0), row(1, 0), 2.0, 1.0);
  CHECK_FALSE(none.root);
  CHECK(none.elapsed == Approx(1.0));
  CHECK(y(0) == Approx(std::cos(w)).epsilon(1e-13));
}

TEST_CASE("affine flow: a grazing double crossing inside one scan step is found", "[affine]") {
  // x = cos(theta), theta = w t - 0.1: g = x - cos(0.05) is negative at both ends of the
  // first scan step (theta from -0.1 to about 0.4) and positive for |theta| < 0.05.
  const double w = 1;
  const Flow2 flow(matrix(0, 1, -w * w, 0), 4.0);
  REQUIRE(flow.scan_step() * w > 0.2);  // both crossings lie inside the first step
  Flow2::Vector x = vector(std::cos(-0.1), -w * std::sin(-0.1));
  const auto stop = flow.advance_to_root(x, vector(0, 0), row(1, 0), -std::cos(0.05), 4.0);
  REQUIRE(stop.root);
  CHECK(stop.elapsed == Approx(0.05 / w).epsilon(1e-12));
}

TEST_CASE("affine flow: bad input is refused with the reason", "[affine][errors]") {
  CHECK_THROWS_WITH(Flow1(scalar(std::nan("")), 1.0), Contains("non-finite"));
  CHECK_THROWS_WITH(Flow1(scalar(1), 0.0), Contains("span must be > 0"));
  const Flow1 flow(scalar(-1), 1.0);
  Flow1::Vector x = vector(1);
  CHECK_THROWS_WITH(flow.advance(x, vector(0), 2.0), Contains("outside [0, 1]"));
}

TEST_CASE("affine flow: a batch of oscillators, each its own force, as each on its own", "[affine]") {
  // The exact engine advances identical LQR links as the columns of one matrix.
  const double w = 300, zeta = 0.9, h = 0.1;
  const Flow2 flow(matrix(0, 1, -w * w, -2 * zeta * w), h);
  Flow2::Batch batch(flow);
  const int k = 7;
  auto& B = batch.inputs();
  B.resize(2, k);
  Flow2::Batch::Columns X(2, k);
  for (int j = 0; j < k; ++j) {
    B.col(j) = vector(0, 1e3 * (j - 3));
    X.col(j) = vector(0.1 * j, -j);
  }
  const Flow2::Batch::Columns X0 = X;
  for (double s : {0.1, 0.0371, 0.05})
    batch.advance(X, s);
  for (int j = 0; j < k; ++j) {
    Flow2::Vector x = X0.col(j);
    for (double s : {0.1, 0.0371, 0.05}) flow.advance(x, B.col(j), s);
    const auto [x1, v1] = oscillator(w, zeta, B(1, j), X0(0, j), X0(1, j), 0.1871);
    CHECK(X(0, j) == Approx(x(0)).epsilon(1e-14).margin(1e-15));
    CHECK(X(1, j) == Approx(x(1)).epsilon(1e-14).margin(1e-13));
    CHECK(X(0, j) == Approx(x1).epsilon(1e-12).margin(1e-14));
  }
  Flow2::Batch::Columns wrong(2, k + 1);
  CHECK_THROWS_WITH(batch.advance(wrong, 0.1), Contains("8 states for 7 inputs"));
  CHECK_THROWS_WITH(batch.advance(X, 0.2), Contains("outside [0, 0.1]"));
}

}  // namespace tfc_test_affine_flow
