// State-space type: construction checks, controllability and the PBH test.
#include <tfc/tfc.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_state_space {

using tfc::ErrorCode;

TEST_CASE("first-order Nomoto: controllability matrix of eq. 3.21") {
  const double K = 0.185, T = 118 + 7.8 - 18.5;
  Eigen::Matrix2d A;
  A << 0, 1, 0, -1 / T;
  const Eigen::Vector2d B(0, K / T);
  const auto sys = tfc::make_state_space(A, B, Eigen::RowVector2d(1, 0), Eigen::Matrix<double, 1, 1>::Zero());
  const Eigen::Matrix2d W = sys.controllability_matrix();
  CHECK(W(0, 0) == 0);
  CHECK(W(1, 0) == Approx(K / T));
  CHECK(W(0, 1) == Approx(K / T));
  CHECK(W(1, 1) == Approx(-K / (T * T)));
  CHECK(sys.controllability_rank() == 2);
  CHECK(sys.is_controllable());
  CHECK(sys.is_stabilisable());
  CHECK(sys.uncontrollable_modes().empty());
}

TEST_CASE("PBH test names the uncontrollable modes") {
  // Modes -2 (uncontrollable, stable) and +0.5 (uncontrollable, unstable), 1 controllable.
  Eigen::Matrix3d A = Eigen::Vector3d(-2, 0.5, 1).asDiagonal();
  const Eigen::Vector3d B(0, 0, 1);
  tfc::StateSpace<double, 3, 1, 1> sys(A, B, Eigen::RowVector3d(1, 1, 1), Eigen::Matrix<double, 1, 1>::Zero());
  CHECK(sys.controllability_rank() == 1);
  CHECK_FALSE(sys.is_controllable());
  const auto modes = sys.uncontrollable_modes();
  REQUIRE(modes.size() == 2);
  const auto unstable = sys.unstabilisable_mode();
  REQUIRE(unstable.has_value());
  CHECK(unstable->eigenvalue.real() == Approx(0.5));
  CHECK(unstable->relative_singular_value < 1e-14);
  CHECK_FALSE(sys.is_stabilisable());

  // Only the stable mode uncontrollable: stabilisable but not controllable.
  A(1, 1) = -0.5;
  tfc::StateSpace<double, 3, 1, 1> stable(A, B, Eigen::RowVector3d(1, 1, 1), Eigen::Matrix<double, 1, 1>::Zero());
  CHECK_FALSE(stable.is_controllable());
  CHECK(stable.is_stabilisable());
}

TEST_CASE("PBH test: a hidden uncontrollable mode of a rotated 120-state pair is named, and only it") {
  // 119 random controllable states under 2 inputs and one mode at 0.7 that they cannot
  // move (it drives them), rotated by a random orthogonal Q: nothing in the entries shows it.
  const Eigen::Index n = 120;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, 2);
  std::srand(7);
  A.topLeftCorner(n - 1, n - 1) = Eigen::MatrixXd::Random(n - 1, n - 1) / std::sqrt(double(n));
  A.col(n - 1).head(n - 1) = Eigen::VectorXd::Random(n - 1);
  A(n - 1, n - 1) = 0.7;
  B.topRows(n - 1) = Eigen::MatrixXd::Random(n - 1, 2);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(Eigen::MatrixXd::Random(n, n)).householderQ();
  const auto sys = tfc::make_state_space(Eigen::MatrixXd(Q * A * Q.transpose()), Eigen::MatrixXd(Q * B),
                                         Eigen::MatrixXd::Zero(1, n), Eigen::MatrixXd::Zero(1, 2));
  const auto modes = sys.uncontrollable_modes();
  REQUIRE(modes.size() == 1);
  CHECK(modes[0].eigenvalue.real() == Approx(0.7).epsilon(1e-10));
  CHECK(std::abs(modes[0].eigenvalue.imag()) < 1e-10);
  CHECK(modes[0].relative_singular_value < 1e-13);
  CHECK_FALSE(sys.is_stabilisable());
}

TEST_CASE("PBH test: the per-eigenvalue bound is never below sigma_min, and close to it") {
  using Complex = std::complex<double>;
  using ComplexMatrix = Eigen::MatrixXcd;
  double worst = 1;
  for (int trial = 0; trial < 60; ++trial) {  // controllable, partly uncontrollable, barely moved
    const int n = 5 + trial % 25, m = 1 + trial % 3;
    std::srand(unsigned(trial));
    Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n), B = Eigen::MatrixXd::Random(n, m);
    if (trial % 3 == 0) B.bottomRows(n / 2).setZero(), A.bottomLeftCorner(n - n / 2, n / 2).setZero();
    if (trial % 3 == 1) B *= 1e-6;
    const Eigen::ComplexSchur<Eigen::MatrixXd> schur(A, true);
    const ComplexMatrix T = schur.matrixT(), Bt = schur.matrixU().adjoint() * B.cast<Complex>();
    for (int i = 0; i < n; ++i) {
      ComplexMatrix pencil(n, n + m);
      pencil << A.cast<Complex>(), B.cast<Complex>();
      pencil.leftCols(n).diagonal().array() -= T(i, i);
      const double sigma = Eigen::BDCSVD<ComplexMatrix>(pencil).singularValues()(n - 1);
      const double bound = tfc::detail::pbh_upper_bound<double>(T, Bt, T(i, i));
      REQUIRE(bound >= sigma * (1 - 1e-8) - 1e-14);
      if (sigma > 1e-12) worst = std::max(worst, bound / sigma);
    }
  }
  CHECK(worst < 10);
}

TEST_CASE("dynamic-size state space works like the fixed one") {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D(1, 1);
  A << 0, 1, -1, -1;
  B << 0, 1;
  C << 1, 0;
  D << 0;
  const auto sys = tfc::make_state_space(A, B, C, D);
  CHECK(sys.states() == 2);
  CHECK(sys.inputs() == 1);
  CHECK(sys.outputs() == 1);
  CHECK(sys.is_controllable());
}

TEST_CASE("state-space construction refuses bad matrices") {
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2), B = Eigen::MatrixXd::Ones(3, 1),
                  C = Eigen::MatrixXd::Ones(1, 2), D = Eigen::MatrixXd::Zero(1, 1);
  REQUIRE_TFC_ERROR(tfc::make_state_space(A, B, C, D), ErrorCode::dimension_mismatch,
                    "B is 3x1 but must be 2x1");
  B = Eigen::MatrixXd::Ones(2, 1);
  C(0, 1) = INFINITY;
  REQUIRE_TFC_ERROR(tfc::make_state_space(A, B, C, D), ErrorCode::non_finite, "C(0,1)");
}

}  // namespace tfc_test_state_space
