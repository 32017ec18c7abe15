// The control-law concept: every law re-bases to a given output, the relay laws switch
// through their events, the LQR servo's anti-windup, and what a law refuses.
#include <limits>
#include <tfc/control/law_design.hpp>
#include <tfc/control/user_law.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_laws {

namespace {
std::vector<tfc::Law> every_law() {
  tfc::LqrServoLaw lqr;
  lqr.Ki = -2.8;
  lqr.Kx = Eigen::RowVector2d(20.4, 44.2);
  return {lqr,
          tfc::Pid{2, 1, 3, 10},
          tfc::Pid{0.5, 0, 5, 10},  // no integral: re-based through the derivative filter
          tfc::RelaySmc({1, 1}, 100, 0.1, tfc::SecondOrderFilter{300, 0.9}),
          tfc::SuperTwistingSmc({1, 2}, 45, 1000, 10000, 0.1)};
}
}  // namespace

TEST_CASE("laws: re-basing sets the output to any value, so that a start or a re-join is bumpless") {
  const double plant[2] = {3.0, -0.5};
  const tfc::LoopSignals s{0.7, -0.2, plant};
  for (auto law : every_law()) {
    for (double u : {0.0, 12.5, -40.0}) {
      double x[2] = {5, 5};
      law.rebase(u, s, x);
      CHECK(law.output(s, x) == Approx(u).margin(1e-12));
    }
  }
  // A PID with an integral re-bases there (it lasts) and takes no derivative kick.
  const tfc::Pid pid{2, 1, 3, 10};
  double x[2];
  pid.rebase(4, s, x);
  CHECK(x[1] == s.error);
  CHECK(x[0] == Approx((4 - 2 * 0.7) / 1));
}

TEST_CASE("laws: the relay switches only at its located events and settles after a jump") {
  tfc::Law relay = tfc::RelaySmc({1, 0}, 5, 0.1);
  CHECK(relay.switching());
  CHECK(relay.states() == 0);
  CHECK(relay.output({}, nullptr) == 5);
  CHECK(relay.settle({0.05, 0, nullptr}) == 0);  // inside the band: holds
  CHECK(relay.switching_function({-0.1, 0, nullptr}) == Approx(0));  // S + h while high
  CHECK(relay.on_switch() == 1);
  CHECK(relay.output({}, nullptr) == -5);
  CHECK(relay.settle({1.0, 0, nullptr}) == 1);
  CHECK(relay.output({}, nullptr) == 5);
  CHECK_FALSE(tfc::Law(tfc::Pid{}).switching());
  CHECK(tfc::Law(tfc::BoundaryLayerSmc({1, 1}, 2, 0.5)).output({0.1, 0, nullptr}, nullptr) == Approx(0.4));
  // set_limit bounds every law's output.
  tfc::Law pid = tfc::Pid{100, 0, 0, 10};
  pid.set_limit(3);
  const double z[2] = {0, 0};
  CHECK(pid.output({1, 0, nullptr}, z) == 3);
}

TEST_CASE("laws: a relay without hysteresis is refused (it would switch endlessly at one instant)") {
  REQUIRE_TFC_ERROR(tfc::RelaySmc({1, 1}, 1, 0.0), tfc::ErrorCode::invalid_argument, "hysteresis must be > 0");
  REQUIRE_TFC_ERROR(tfc::SuperTwistingSmc({1, 1}, 1, 1, 1, 0.0), tfc::ErrorCode::invalid_argument,
                    "hysteresis must be > 0");
  REQUIRE_TFC_ERROR(tfc::BoundaryLayerSmc({1, 1}, 1, 0.0), tfc::ErrorCode::invalid_argument, "layer must be > 0");
}

TEST_CASE("laws: the LQR servo's anti-windup holds the integrator only while saturated and winding") {
  tfc::LqrServoLaw law;
  law.Ki = -1;
  law.Kx = Eigen::RowVector2d(0, 0);
  law.limit = 1;
  const double plant[2] = {0, 0};
  const double xi[1] = {5};  // u = -Ki xi = 5: saturated high
  double dxi[1];
  law.derivatives({1, 0, plant}, xi, dxi);
  CHECK(dxi[0] == 1);  // off by default: integrates
  law.anti_windup = true;
  law.derivatives({1, 0, plant}, xi, dxi);
  CHECK(dxi[0] == 0);  // a positive error drives u = 5 further up: hold
  law.derivatives({-1, 0, plant}, xi, dxi);
  CHECK(dxi[0] == -1);  // unwinding: integrate
  CHECK(law.output({1, 0, plant}, xi) == 1);
}

TEST_CASE("laws: design_law designs an LQR servo on the host's model and checks its weights") {
  Eigen::Matrix2d A;
  A << 0, 1, -1, -1;
  const auto designed = tfc::design_law(tfc::LqrServoWeights{Eigen::Vector3d(40, 1000, 10000), 5, true}, A,
                                        Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0), 50, "test");
  REQUIRE(designed.lqr);
  const auto* lqr = designed.law.get<tfc::LqrServoLaw>();
  REQUIRE(lqr);
  CHECK(lqr->Ki == Approx(-2.828427).epsilon(1e-6));
  CHECK(lqr->Kx(0) == Approx(20.368394).epsilon(1e-6));
  CHECK(lqr->anti_windup);
  CHECK(lqr->limit == 50);
  REQUIRE_TFC_ERROR(tfc::design_law(tfc::LqrServoWeights{Eigen::Vector2d(1, 1), 5}, A, Eigen::Vector2d(0, 1),
                                    Eigen::RowVector2d(1, 0), 0, "my host"),
                    tfc::ErrorCode::dimension_mismatch, "my host: lqr Q needs 3 diagonal entries");
  CHECK_FALSE(tfc::design_law(tfc::Pid{}, A, Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0), 0, "test").lqr);
}

TEST_CASE("laws: a bare relay bounds its output by its level, a filtered one and the linear laws do not") {
  CHECK(tfc::Law(tfc::RelaySmc({1, 0}, 5, 0.1)).output_bound() == 5);
  CHECK(tfc::Law(tfc::RelaySmc({1, 0}, 5, 0.1, tfc::SecondOrderFilter{300, 0.9})).output_bound() == std::numeric_limits<double>::infinity());
  CHECK(tfc::Law(tfc::Pid{}).output_bound() == std::numeric_limits<double>::infinity());
  struct Bounded : tfc::ContinuousLaw {  // a user's law that declares its bound
    int states() const { return 0; }
    double output(const tfc::LoopSignals& s, const double*) const { return s.error > 0 ? 2 : -2; }
    void derivatives(const tfc::LoopSignals&, const double*, double*) const {}
    void sample(const tfc::LoopSignals&, double*, double) const {}
    void rebase(double, const tfc::LoopSignals&, double*) const {}
    void set_limit(double) {}
    bool affine() const { return false; }
    double output_bound() const { return 2; }
  };
  CHECK(tfc::Law(tfc::UserLaw("bounded", Bounded{})).output_bound() == 2);
}

}  // namespace tfc_test_laws
