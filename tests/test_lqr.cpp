// LQR and LQR servo: the dissertation's seed designs to 6 significant digits
// against an independent solver's values (SPEC sections 2-5).
#include <tfc/tfc.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_lqr {

namespace {
Eigen::Matrix<double, 1, 1> scalar(double v) { return Eigen::Matrix<double, 1, 1>::Constant(v); }
void check_gains(const Eigen::RowVector3d& K, const Eigen::RowVector3d& expected) {
  for (int i = 0; i < 3; ++i) CHECK(K(i) == Approx(expected(i)).epsilon(5e-7));
}
// The virtual spring-mass-damper link m d'' = -k d - b d' + F, m = k = b = 1 (eq. 4.2).
Eigen::Matrix2d smd_A() { return (Eigen::Matrix2d() << 0, 1, -1, -1).finished(); }
}  // namespace

TEST_CASE("chapter 4 link LQR servo: K = [-2.828427, 20.368394, 44.185582]") {
  const auto d = tfc::lqr_servo(smd_A(), Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0),
                                Eigen::Vector3d(40, 1000, 10000).asDiagonal().toDenseMatrix(), scalar(5));
  check_gains(d.K, {-2.828427, 20.368394, 44.185582});
  CHECK(d.Ki(0, 0) == d.K(0, 0));
  CHECK(d.Kx(0, 1) == d.K(0, 2));
  CHECK(d.poles.real().maxCoeff() < 0);
  CHECK(d.relative_residual <= 1e-13);
  // Integrator gain = -sqrt(Q_xi / R) for any plant (the xi-row of the CARE).
  CHECK(d.K(0, 0) == Approx(-std::sqrt(40.0 / 5.0)).epsilon(1e-12));
}

TEST_CASE("chapter 3 heading LQR servo on first-order Nomoto: K = [-0.1732051, 6.298308, 80.24071]") {
  const double K = 0.185, T = 118 + 7.8 - 18.5;
  Eigen::Matrix2d A;
  A << 0, 1, 0, -1 / T;
  const auto d = tfc::lqr_servo(A, Eigen::Vector2d(0, K / T), Eigen::RowVector2d(1, 0),
                                Eigen::Vector3d(3, 1000, 0.1).asDiagonal().toDenseMatrix(), scalar(100));
  check_gains(d.K, {-0.1732051, 6.298308, 80.24071});
}

TEST_CASE("chapter 5 NXT link: K = [-0.8164966, 5.282330, 12.35033], within 0.03 % of the dissertation") {
  const auto d = tfc::lqr_servo(smd_A(), Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0),
                                Eigen::Vector3d(4, 100, 1000).asDiagonal().toDenseMatrix(), scalar(6));
  check_gains(d.K, {-0.8164966, 5.282330, 12.35033});
  const Eigen::RowVector3d printed(-0.8165, 5.2837, 12.3504);
  CHECK(((d.K - printed).array() / printed.array()).abs().maxCoeff() < 3e-4);
}

TEST_CASE("lqr returns K = R^-1 B^T P and the closed-loop poles") {
  Eigen::Matrix3d A;
  A << 0, 1, 0, 0, 0, 1, 0, -1 / (118 * 7.8), -(118 + 7.8) / (118 * 7.8);
  const Eigen::Vector3d B(0, 0.185 * 18.5 / (118 * 7.8), 0.185 / (118 * 7.8));
  const auto d = tfc::lqr(A, B, Eigen::Matrix3d::Identity(), scalar(2));
  const Eigen::RowVector3d K = B.transpose() * d.P / 2.0;
  CHECK((d.K - K).norm() <= 1e-12 * K.norm());
  const Eigen::Vector3cd poles = Eigen::EigenSolver<Eigen::Matrix3d>(A - B * d.K).eigenvalues();
  CHECK(std::abs(poles.prod() - d.poles.prod()) <= 1e-8 * std::abs(poles.prod()));
}

TEST_CASE("lqr_servo refuses a plant that cannot track (zero at s = 0)") {
  // y = x' of an integrator chain has a zero at the origin: the augmented system is
  // not stabilisable, and the message names the eigenvalue 0.
  Eigen::Matrix2d A;
  A << 0, 1, 0, -1;
  REQUIRE_TFC_ERROR(tfc::lqr_servo(A, Eigen::Vector2d(0, 1), Eigen::RowVector2d(0, 1),
                                   Eigen::Matrix3d::Identity(), scalar(1)),
                    tfc::ErrorCode::not_stabilisable, "eigenvalue");
  REQUIRE_TFC_ERROR(tfc::lqr_servo(A, Eigen::Vector2d(0, 1), Eigen::RowVector2d(0, 1),
                                   Eigen::MatrixXd::Identity(2, 2), scalar(1)),
                    tfc::ErrorCode::dimension_mismatch, "Q is 2x2 but must be 3x3");
}

TEST_CASE("lqr_servo: a non-finite C is reported as C, not as an entry of the augmented A") {
  Eigen::Matrix2d A;
  A << 0, 1, -1, -1;
  Eigen::RowVector2d C(1, std::nan(""));
  REQUIRE_TFC_ERROR(tfc::lqr_servo(A, Eigen::Vector2d(0, 1), C, Eigen::Matrix3d::Identity(),
                                   Eigen::Matrix<double, 1, 1>::Constant(1)),
                    tfc::ErrorCode::non_finite, "non-finite entry in C(0,1)");
}

TEST_CASE("state space: the rank tolerance of a dynamic-size model comes from its actual size") {
  // 12 states: 1000 * 12 * eps against the default of a dynamic size (Nx = -1, taken as 1).
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(12, 12);
  const tfc::StateSpace<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> sys(
      A, Eigen::MatrixXd::Ones(12, 1), Eigen::MatrixXd::Ones(1, 12), Eigen::MatrixXd::Zero(1, 1));
  CHECK(sys.rank_tolerance() == Approx(tfc::default_rank_tolerance<double>(12)));
  CHECK(sys.rank_tolerance() > 11 * tfc::default_rank_tolerance<double>(1));
}

}  // namespace tfc_test_lqr
