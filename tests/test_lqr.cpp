// LQR and LQR servo: the dissertation's seed designs to 6 significant digits
// against an independent solver's values (SPEC sections 2-5).
#include <tfc/linalg/discretise.hpp>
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

TEST_CASE("lqe and dlqe: python-control's gains, covariances and poles to 1e-10") {
  using Eigen::Matrix2d, Eigen::Matrix3d;
  // The scalar case: A = 0, G = 0.1, C = 1, QN = 10, RN = 2 gives P = 0.44721
  // (= sqrt(0.2)), L = P / RN = 0.22361, the pole -L.
  const Eigen::Matrix<double, 1, 1> a(0.0), g(0.1), c(1.0), q(10.0), r(2.0);
  const auto s = tfc::lqe(a, g, c, q, r);
  CHECK(s.P(0, 0) == Approx(std::sqrt(0.2)).epsilon(1e-12));
  CHECK(s.L(0, 0) == Approx(std::sqrt(0.2) / 2).epsilon(1e-12));
  CHECK(s.poles(0).real() == Approx(-std::sqrt(0.2) / 2).epsilon(1e-12));
  // Three states, two noises, two outputs: control.lqe and control.dlqe (python-control
  // 0.10.2) on the same matrices.
  Matrix3d A, Ad;
  A << 0, 1, 0, 0, 0, 1, -0.5, -1.2, -0.8;
  Ad << 1, 0.1, 0, 0, 1, 0.1, -0.05, -0.12, 0.92;
  Eigen::Matrix<double, 3, 2> G;
  G << 0.2, 0, 1, 0.1, 0, 1;
  Eigen::Matrix<double, 2, 3> C;
  C << 1, 0, 0, 0, 0, 1;
  Matrix2d QN, RN;
  QN << 2, 0.3, 0.3, 1;
  RN << 0.5, 0.1, 0.1, 0.2;
  Eigen::Matrix<double, 3, 2> L_pc, Ld_pc;
  L_pc << 1.670392318093901, -1.9893115435936113, 1.8190967902351936, -1.8855280135476715, -0.9308958115149423,
      2.3462482884813896;
  Matrix3d P_pc, Pd_pc;
  P_pc << 0.6362650046875894, 0.7209955937628296, -0.23082307690933218, 0.7209955937628296, 1.4174740823613186,
      -0.19519592368601496, -0.23082307690933218, -0.19519592368601496, 0.3761600765447837;
  Ld_pc << 0.650094390320151, -0.04568394608695454, 1.4354335018201525, 0.10962802871586391, -0.28097144729213086,
      0.7880900935553626;
  Pd_pc << 0.5045901321136848, 1.4527005806045121, -0.02955470007288045, 1.4527005806045121, 5.266757163821,
      0.1341722295746719, -0.02955470007288045, 0.1341722295746719, 1.1556966227166596;
  const auto e = tfc::lqe(A, G, C, QN, RN);
  CHECK((e.L - L_pc).cwiseAbs().maxCoeff() < 1e-10);
  CHECK((e.P - P_pc).cwiseAbs().maxCoeff() < 1e-10);
  const Eigen::Vector3cd poles = (A - e.L * C).eigenvalues();
  for (int i = 0; i < 3; ++i) CHECK((poles.array() - e.poles(i)).abs().minCoeff() < 1e-10);
  CHECK(std::abs(e.poles.real().maxCoeff() - (-1.019272909058023)) < 1e-10);  // python-control's real pole, the slowest
  const auto d = tfc::dlqe(Ad, G, C, QN, RN);
  CHECK((d.L - Ld_pc).cwiseAbs().maxCoeff() < 1e-10);
  CHECK((d.P - Pd_pc).cwiseAbs().maxCoeff() < 1e-10);
  CHECK(d.poles.cwiseAbs().maxCoeff() == Approx(std::abs(std::complex<double>(0.6776517054653126, 0.17068599924686165))).epsilon(1e-10));
  // The discrete filter's P is the one-step predicted covariance: P = A P A^T + G QN G^T - L (C P C^T + RN) L^T.
  const Matrix3d residual = Ad * d.P * Ad.transpose() + G * QN * G.transpose() - d.L * (C * d.P * C.transpose() + RN) * d.L.transpose() - d.P;
  CHECK(residual.cwiseAbs().maxCoeff() < 1e-12);
  // With a cross-covariance NN the gain is (P C^T + G NN) RN^-1, and P solves the CARE with
  // the cross term: checked by its residual.
  Eigen::Matrix<double, 2, 2> NN;
  NN << 0.1, 0, 0, 0.05;
  const auto x = tfc::lqe(A, G, C, QN, RN, NN);
  const Eigen::Matrix<double, 3, 2> S = x.P * C.transpose() + G * NN;
  CHECK((x.L - S * RN.inverse()).cwiseAbs().maxCoeff() < 1e-12);
  const Matrix3d care = A * x.P + x.P * A.transpose() - S * RN.inverse() * S.transpose() + G * QN * G.transpose();
  CHECK(care.cwiseAbs().maxCoeff() < 1e-10);
}

TEST_CASE("lqe and dlqe: bad covariances and an undetectable pair are refused, naming them", "[errors]") {
  using Catch::Matchers::Contains;
  Eigen::Matrix2d A, QN, RN;
  A << 0, 1, 0, 0;
  const Eigen::Matrix2d G = Eigen::Matrix2d::Identity();
  Eigen::Matrix<double, 1, 2> C(1, 0);
  QN << 1, 0, 0, 1;
  const Eigen::Matrix<double, 1, 1> R(1.0), Rbad(-1.0), R0(0.0);
  CHECK_NOTHROW(tfc::lqe(A, G, C, QN, R));
  Eigen::Matrix2d Qbad;
  Qbad << 1, 2, 2, 1;  // eigenvalues 3, -1
  CHECK_THROWS_WITH(tfc::lqe(A, G, C, Qbad, R), Contains("tfc::lqe: QN is not positive semidefinite") && Contains("-1"));
  Qbad << 1, 0.5, 0, 1;
  CHECK_THROWS_WITH(tfc::lqe(A, G, C, Qbad, R), Contains("QN is not symmetric"));
  CHECK_THROWS_WITH(tfc::dlqe(A, G, C, QN, Rbad), Contains("tfc::dlqe: RN is not positive definite"));
  CHECK_THROWS_WITH(tfc::lqe(A, G, C, QN, R0), Contains("RN is not positive definite"));
  CHECK_THROWS_WITH(tfc::lqe(A, G, C, QN, Eigen::MatrixXd::Identity(2, 2)), Contains("RN must be 1 x 1 (C's rows)"));
  // Measuring the rate alone leaves the double integrator's position unseen: the eigenvalue
  // 0 is unobservable, on the boundary.
  const Eigen::Matrix<double, 1, 2> rate(0, 1);
  CHECK_THROWS_WITH(tfc::lqe(A, G, rate, QN, R), Contains("(A, C) is not detectable: the eigenvalue 0") &&
                                                       Contains("unobservable"));
  // A discrete unstable mode that no output sees.
  Eigen::Matrix2d Ad;
  Ad << 1.2, 0, 0, 0.5;
  const Eigen::Matrix<double, 1, 2> second(0, 1);
  CHECK_THROWS_WITH(tfc::dlqe(Ad, G, second, QN, R), Contains("the eigenvalue 1.2") && Contains("|z| >= 1"));
  // An unobservable stable mode is detectable: the filter exists.
  CHECK_NOTHROW(tfc::dlqe(Ad, G, Eigen::Matrix<double, 1, 2>(1, 0), QN, R));
}

TEST_CASE("lqg_controller: the separation principle, the closed loop's poles are the regulator's and the estimator's") {
  Eigen::Matrix3d A;
  A << 0, 1, 0, 0, 0, 1, -0.5, -1.2, -0.8;
  Eigen::Matrix<double, 3, 1> B(0, 0, 1);
  Eigen::Matrix<double, 2, 3> C;
  C << 1, 0, 0, 0, 0, 1;
  Eigen::Matrix<double, 3, 2> G;
  G << 0.2, 0, 1, 0.1, 0, 1;
  Eigen::Matrix2d QN, RN;
  QN << 2, 0.3, 0.3, 1;
  RN << 0.5, 0.1, 0.1, 0.2;
  const auto reg = tfc::lqr(A, B, Eigen::Matrix3d::Identity(), Eigen::Matrix<double, 1, 1>(0.1));
  const auto est = tfc::lqe(A, G, C, QN, RN);
  Eigen::Matrix<double, 2, 1> D(0.0, 0.3);  // a feedthrough, which the estimator takes out
  for (const bool feedthrough : {false, true}) {
    INFO("feedthrough " << feedthrough);
    const Eigen::Matrix<double, 2, 1> Dp = feedthrough ? D : Eigen::Matrix<double, 2, 1>::Zero();
    const auto k = tfc::lqg_controller(A, B, C, Dp, reg.K, est.L);
    REQUIRE(k.states() == 3);
    REQUIRE(k.inputs() == 2);
    REQUIRE(k.outputs() == 1);
    // Plant and controller: x' = A x + B u, y = C x + D u, u = Ck xk; xk' = Ak xk + Bk y.
    Eigen::Matrix<double, 6, 6> loop;
    loop << A, B * k.C, k.B * C, k.A + k.B * Dp * k.C;
    const Eigen::VectorXcd poles = loop.eigenvalues();
    Eigen::VectorXcd expected(6);
    expected << reg.poles, est.poles;
    for (Eigen::Index i = 0; i < 6; ++i) CHECK((poles.array() - expected(i)).abs().minCoeff() < 1e-9);
  }
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(tfc::lqg_controller(A, B, C, reg.K, Eigen::MatrixXd(est.L.transpose())), Contains("L is states x outputs"));
}

TEST_CASE("lqg_servo_controller: the servo's poles and the estimator's, and no steady error, continuous and discrete") {
  // Dynamic sizes: the Riccati solvers' precompiled instantiations.
  const Eigen::MatrixXd A = (Eigen::MatrixXd(2, 2) << 0, 1, -2, -0.5).finished();
  const Eigen::MatrixXd B = (Eigen::MatrixXd(2, 1) << 0, 1).finished();
  const Eigen::MatrixXd C = (Eigen::MatrixXd(1, 2) << 1, 0).finished();  // the measured and the tracked output
  const Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd QN = Eigen::Vector2d(0.1, 0.5).asDiagonal();
  const Eigen::MatrixXd RN = Eigen::MatrixXd::Constant(1, 1, 0.04), R = Eigen::MatrixXd::Constant(1, 1, 0.1);
  const Eigen::MatrixXd Q = Eigen::Vector3d(10, 1, 1).asDiagonal();
  const Eigen::MatrixXd D = Eigen::MatrixXd::Zero(1, 1);
  for (const bool discrete : {false, true}) {
    INFO((discrete ? "discrete" : "continuous"));
    const double T = 0.1;
    const auto sampled = tfc::sample_hold(A, B, T);
    const Eigen::MatrixXd Ad = discrete ? sampled.Phi : A, Bd = discrete ? sampled.Gamma : B;
    const auto servo = discrete ? tfc::dlqr_servo(Ad, Bd, C, Q, R, T) : tfc::lqr_servo(A, B, C, Q, R);
    const Eigen::MatrixXd L = discrete ? Eigen::MatrixXd(tfc::dlqe(Ad, G, C, QN, RN).L) : Eigen::MatrixXd(tfc::lqe(A, G, C, QN, RN).L);
    const auto k = discrete ? tfc::lqg_servo_controller(Ad, Bd, C, D, C, servo, L, T) : tfc::lqg_servo_controller(A, B, C, D, C, servo, L);
    REQUIRE(k.states() == 3);
    REQUIRE(k.inputs() == 2);  // (r, y)
    // The loop: plant x, controller xk = (xi, x_hat); u = Ck xk, xk' = Ak xk + Bk (r, C x).
    Eigen::MatrixXd loop(5, 5);
    loop << Ad, Bd * k.C, k.B.rightCols(1) * C, k.A;
    Eigen::VectorXd Br(5);
    Br << Eigen::Vector2d::Zero(), k.B.leftCols(1);
    const Eigen::VectorXcd poles = loop.eigenvalues();
    Eigen::VectorXcd expected(5);
    const Eigen::MatrixXd estimator = Ad - L * C;
    expected << servo.poles, estimator.eigenvalues();
    for (Eigen::Index i = 0; i < 5; ++i) CHECK((poles.array() - expected(i)).abs().minCoeff() < 1e-9);
    // A step of r: the tracked output settles on it (the integrator).
    const Eigen::MatrixXd I5 = Eigen::MatrixXd::Identity(5, 5);
    const Eigen::VectorXd settled = discrete ? Eigen::VectorXd((I5 - loop).lu().solve(Br)) : Eigen::VectorXd(-loop.lu().solve(Br));
    CHECK(settled(0) == Approx(1).epsilon(1e-10));
  }
}

}  // namespace tfc_test_lqr
