// Stability margins (tfc/control/margins.hpp) against closed forms: first- and second-order
// loops, a third-order loop's gain margin, a delay's phase, the delay margin itself; and
// an LQR loop's guaranteed 60 degrees.
#include <tfc/control/lqr.hpp>
#include <tfc/control/margins.hpp>
#include <tfc/models/spring_mass_damper.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_margins {

namespace {
using cd = std::complex<double>;
double deg(double rad) { return rad * 180 / tfc::pi; }
}  // namespace

TEST_CASE("margins: K / (s + a) crosses once, never reaches -180 degrees") {
  const double K = 10, a = 1;
  const auto m = tfc::margins([&](double w) { return K / cd(a, w); });
  const double wc = std::sqrt(K * K - a * a);
  CHECK(m.gain_crossover == Approx(wc).epsilon(1e-9));
  CHECK(deg(m.phase_margin) == Approx(180 - deg(std::atan(wc / a))).epsilon(1e-9));
  CHECK(m.delay_margin == Approx(m.phase_margin / wc).epsilon(1e-12));
  CHECK(std::isinf(m.gain_margin));
  CHECK(m.frequency.size() == 4000);
}

TEST_CASE("margins: K / (s (s + a)) and its delay margin, which a delay uses up exactly") {
  const double K = 4, a = 1;
  const auto L = [&](double w) { return K / (cd(0, w) * cd(a, w)); };
  const auto m = tfc::margins(L);
  const double wc = std::sqrt((-a * a + std::sqrt(a * a * a * a + 4 * K * K)) / 2);
  CHECK(m.gain_crossover == Approx(wc).epsilon(1e-9));
  CHECK(deg(m.phase_margin) == Approx(90 - deg(std::atan(wc / a))).epsilon(1e-9));
  // A delay leaves |L| and w_c alone and takes w_c tau from the phase margin.
  const double tau = 0.1;
  const auto delayed = tfc::margins(L, tau);
  CHECK(delayed.gain_crossover == Approx(wc).epsilon(1e-9));
  CHECK(delayed.phase_margin == Approx(m.phase_margin - wc * tau).epsilon(1e-9));
  CHECK(delayed.delay_margin == Approx(m.delay_margin - tau).epsilon(1e-9));
  // At the delay margin the phase margin is gone, and the loop now crosses -180 degrees at
  // w_c with a gain margin of 1.
  const auto critical = tfc::margins(L, m.delay_margin);
  CHECK(critical.phase_margin == Approx(0).margin(1e-9));
  CHECK(critical.gain_margin == Approx(1).epsilon(1e-6));
}

TEST_CASE("margins: K / (s + 1)^3 reaches -180 degrees at sqrt 3, with a gain margin of 8 / K") {
  const double K = 4;
  const auto m = tfc::margins([&](double w) { return K / std::pow(cd(1, w), 3); });
  CHECK(m.phase_crossover == Approx(std::sqrt(3.0)).epsilon(1e-9));
  CHECK(m.gain_margin == Approx(8 / K).epsilon(1e-9));
  const double wc = std::sqrt(std::pow(K, 2.0 / 3) - 1);
  CHECK(m.gain_crossover == Approx(wc).epsilon(1e-9));
  CHECK(deg(m.phase_margin) == Approx(180 - 3 * deg(std::atan(wc))).epsilon(1e-9));
  // From state space: the same loop as a chain of three first-order lags.
  Eigen::Matrix3d A;
  A << -1, 0, 0, 1, -1, 0, 0, 1, -1;
  const auto s = tfc::margins(tfc::loop_response(A, Eigen::Vector3d(K, 0, 0), Eigen::RowVector3d(0, 0, 1)));
  CHECK(s.gain_margin == Approx(m.gain_margin).epsilon(1e-9));
  CHECK(s.phase_margin == Approx(m.phase_margin).epsilon(1e-9));
}

TEST_CASE("margins: the chapter 4 link's LQR servo keeps Kalman's 60 degrees at the plant input") {
  const tfc::SpringMassDamper link{};
  const auto design = tfc::lqr_servo(link.A(), link.B(), Eigen::RowVector2d(1, 0),
                                     Eigen::Matrix3d(Eigen::Vector3d(40, 1000, 10000).asDiagonal()),
                                     Eigen::Matrix<double, 1, 1>::Constant(5));
  const auto m = tfc::margins(tfc::state_feedback_loop(design.A_aug, design.B_aug, design.K));
  INFO("PM " << deg(m.phase_margin) << " deg at " << m.gain_crossover << " rad/s, delay margin " << m.delay_margin << " s");
  CHECK(deg(m.phase_margin) >= 60);  // |1 + L| >= 1 for any LQR loop
  CHECK(m.delay_margin > 0);
}

TEST_CASE("margins: the chapter 4 PID link crosses twice, and the delay margin is the nearer crossing's") {
  // C(s) = P + D N s / (s + N) (I = 0), P(s) = 1 / (s^2 + s + 1): |L| rises through 1 at
  // 0.168 rad/s with the derivative's lead (+48.7 deg: 228.7 deg of lag to reach -1) and
  // falls through it at 4.68 rad/s (PM 76.3 deg).
  const double P = 0.5, D = 5, N = 10;
  const auto L = [&](double w) {
    const cd s(0, w);
    return (P + D * N * s / (s + N)) / (s * s + s + 1.0);
  };
  const auto m = tfc::margins(L);
  CHECK(m.gain_crossover == Approx(4.6786).epsilon(1e-4));
  CHECK(deg(m.phase_margin) == Approx(76.34).epsilon(1e-3));
  CHECK(m.delay_margin == Approx(m.phase_margin / m.gain_crossover).epsilon(1e-9));  // 0.285 s
  CHECK(m.delay_margin == Approx(0.2848).epsilon(1e-3));
}

TEST_CASE("margins: bad input is named", "[errors]") {
  const auto L = [](double w) { return 1.0 / cd(1, w); };
  REQUIRE_TFC_ERROR(tfc::margins(L, -0.1), tfc::ErrorCode::invalid_argument, "a delay >= 0");
  REQUIRE_TFC_ERROR(tfc::margins(L, 0, 10, 1), tfc::ErrorCode::invalid_argument, "0 < w_min < w_max");
  REQUIRE_TFC_ERROR(tfc::margins([](double w) { return 1.0 / cd(0, w * 0); }), tfc::ErrorCode::invalid_argument,
                    "not finite");
  REQUIRE_TFC_ERROR(tfc::loop_response(Eigen::Matrix2d::Identity(), Eigen::Vector3d::Ones(), Eigen::RowVector2d::Ones()),
                    tfc::ErrorCode::dimension_mismatch, "B has 3 rows");
}

}  // namespace tfc_test_margins
