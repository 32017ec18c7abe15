// The ordered Schur and QZ forms, the DARE and the discrete LQR: closed forms, an
// independent fixed-point iteration, the continuous limit, the methods of the CARE, and
// every error path. CAREX and DAREX against SLICOT are in test_riccati_slicot.cpp.
#include <tfc/models/spring_mass_damper.hpp>
#include <tfc/tfc.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_dare {

using tfc::ErrorCode;

namespace {
Eigen::Matrix<double, 1, 1> scalar(double v) { return Eigen::Matrix<double, 1, 1>::Constant(v); }

// The Riccati difference equation iterated to its fixed point: an independent DARE solver
// for stabilisable and detectable data (slow, but it cannot share a bug with the pencil).
Eigen::MatrixXd dare_by_iteration(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                  const Eigen::MatrixXd& R) {
  Eigen::MatrixXd P = Q;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::MatrixXd K = (R + B.transpose() * P * B).ldlt().solve(B.transpose() * P * A);
    Eigen::MatrixXd next = A.transpose() * P * A - A.transpose() * P * B * K + Q;
    next = (next + next.transpose()) / 2;  // rounding's skew part would grow with an unstable A
    if ((next - P).norm() <= 1e-16 * P.norm()) return next;
    P = next;
  }
  return P;
}
// e^M by scaling and squaring of a Taylor series: enough for the 3 x 3 zero-order hold
// below (Eigen's MatrixFunctions would cost this unit a minute of compile time).
Eigen::Matrix3d exponential(const Eigen::Matrix3d& M) {
  int squarings = 0;
  for (double norm = M.cwiseAbs().rowwise().sum().maxCoeff(); norm > 0.5; norm /= 2) ++squarings;
  const Eigen::Matrix3d X = M / std::ldexp(1.0, squarings);
  Eigen::Matrix3d E = Eigen::Matrix3d::Identity(), term = Eigen::Matrix3d::Identity();
  for (int k = 1; k <= 20; ++k) {
    term = term * X / k;
    E += term;
  }
  for (int i = 0; i < squarings; ++i) E = E * E;
  return E;
}
}  // namespace

TEST_CASE("ordered real Schur form: backward stable, orthogonal, the selected eigenvalues first") {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Index n = 2 + trial % 12;
    const Eigen::MatrixXd M = random_matrix(rng, n, n);
    const auto s = tfc::ordered_schur(M, [](std::complex<double> z) { return z.real() < 0; });
    CHECK((s.U * s.T * s.U.transpose() - M).norm() <= 1e-13 * M.norm());
    CHECK((s.U.transpose() * s.U - Eigen::MatrixXd::Identity(n, n)).norm() <= 1e-13);
    const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
    CHECK(s.selected == (eig.real().array() < 0).count());
    for (Eigen::Index i = 0; i < n; ++i) {
      CHECK((s.eigenvalue(i).real() < 0) == (i < s.selected));
      for (Eigen::Index j = 0; j + 1 < i; ++j) CHECK(s.T(i, j) == 0);  // quasi-triangular
    }
  }
}

TEST_CASE("ordered QZ form: backward stable, a deflating subspace, infinite eigenvalues never selected") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Index n = 2 + trial % 12;
    const Eigen::MatrixXd A = random_matrix(rng, n, n);
    Eigen::MatrixXd B = random_matrix(rng, n, n);
    if (trial % 5 == 0) B.col(0).setZero();  // an infinite eigenvalue
    const auto qz = tfc::ordered_qz(A, B, [](std::complex<double> z) { return std::abs(z) < 1; });
    CHECK((qz.Q * qz.S * qz.Z.transpose() - A).norm() <= 1e-13 * A.norm());
    CHECK((qz.Q * qz.T * qz.Z.transpose() - B).norm() <= 1e-13 * B.norm());
    CHECK((qz.Z.transpose() * qz.Z - Eigen::MatrixXd::Identity(n, n)).norm() <= 1e-13);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < i; ++j) CHECK(qz.T(i, j) == 0);
    // Independently: lambda = 1 / mu with mu an eigenvalue of A^-1 B (A is regular), so
    // |lambda| < 1 where |mu| > 1, and mu = 0 is an infinite lambda.
    const Eigen::VectorXcd mu = Eigen::EigenSolver<Eigen::MatrixXd>(A.lu().solve(B), false).eigenvalues();
    const int inside = int((mu.cwiseAbs().array() > 1).count());
    CHECK(qz.selected == inside);
    const Eigen::Index k = qz.selected;
    if (k > 0 && k < n)  // A Z1 and B Z1 lie in the span of Q1
      CHECK((qz.Q.rightCols(n - k).transpose() * A * qz.Z.leftCols(k)).norm() <= 1e-13 * A.norm());
  }
}

TEST_CASE("scalar DARE matches its closed form, dlqr's gain and pole follow") {
  // p = a^2 p - a^2 b^2 p^2 / (r + b^2 p) + q  =>  b^2 p^2 + (r - a^2 r - q b^2) p - q r = 0.
  for (double a : {-1.7, -0.3, 0.0, 0.9, 1.0, 2.5}) {
    const double b = 0.8, q = 2.0, r = 0.5;
    const double c1 = r - a * a * r - q * b * b;
    const double expected = (-c1 + std::sqrt(c1 * c1 + 4 * b * b * q * r)) / (2 * b * b);
    const auto d = tfc::dlqr(scalar(a), scalar(b), scalar(q), scalar(r));
    CHECK(d.P(0, 0) == Approx(expected).epsilon(1e-12));
    const double k = a * b * expected / (r + b * b * expected);
    CHECK(d.K(0, 0) == Approx(k).epsilon(1e-12).margin(1e-14));
    CHECK(d.poles(0).real() == Approx(a - b * k).epsilon(1e-10).margin(1e-14));
    CHECK(std::abs(d.poles(0)) < 1);
  }
}

TEST_CASE("DARE on random systems: agrees with the Riccati iteration, residual at rounding level, stable") {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 12; ++trial) {
    const Eigen::Index n = 2 + trial % 6, m = 1 + trial % 3;
    const Eigen::MatrixXd A = random_matrix(rng, n, n) * (trial % 2 ? 1.2 : 0.5) / std::sqrt(double(n));
    const Eigen::MatrixXd B = random_matrix(rng, n, m);
    const Eigen::MatrixXd C = random_matrix(rng, n, n);
    const Eigen::MatrixXd Q = C.transpose() * C, R = Eigen::MatrixXd::Identity(m, m) * 0.3;
    tfc::DareOptions pencil;
    pencil.method = tfc::RiccatiMethod::extended_pencil;
    const Eigen::MatrixXd iterated = dare_by_iteration(A, B, Q, R);
    for (const auto& s : {tfc::dare(A, B, Q, R), tfc::dare(A, B, Q, R, pencil)}) {
      INFO("trial " << trial << ", " << tfc::to_string(s.method) << ", closed-loop spectral radius "
                    << s.closed_loop_poles.cwiseAbs().maxCoeff());
      CHECK(s.relative_residual <= 1e-13);
      CHECK((s.closed_loop_poles.cwiseAbs().array() < 1).all());
      CHECK((s.P - iterated).norm() <= 1e-9 * s.P.norm());
    }
    CHECK(tfc::dare(A, B, Q, R).method == tfc::RiccatiMethod::doubling);  // R = 0.3 I: the fastest method
  }
}

TEST_CASE("DARE with a cross weight equals the DARE of the folded problem, a singular R is solved") {
  Eigen::Matrix2d A, Q;
  A << 1.1, 0.3, 0, 0.8;
  Q << 2, 0.2, 0.2, 1;
  const Eigen::Vector2d B(0, 1), N(0.3, -0.1);
  const Eigen::Matrix<double, 1, 1> R = scalar(0.7);
  // x^T N u: A - B R^-1 N^T, Q - N R^-1 N^T (R^-1 N^T x shifts u) give the same P.
  const auto cross = tfc::dlqr(A, B, Q, R, N);
  const Eigen::Matrix2d Af = A - B * N.transpose() / 0.7, Qf = Q - N * N.transpose() / 0.7;
  const auto folded = tfc::dlqr(Af, B, Qf, R);
  CHECK((cross.P - folded.P).norm() <= 1e-12 * folded.P.norm());
  CHECK((cross.K - (folded.K + N.transpose() / 0.7)).norm() <= 1e-12 * cross.K.norm());
  // R = 0 with B of full column rank: P = Q + A^T P A - ... still well defined (DAREX 1.1).
  Eigen::Matrix2d A1;
  A1 << 2, -1, 1, 0;
  const Eigen::Matrix2d Q1 = Eigen::Vector2d(0, 1).asDiagonal();
  const auto singular = tfc::dare(A1, Eigen::Vector2d(1, 0), Q1, scalar(0));
  CHECK((singular.P - Eigen::Matrix2d::Identity()).norm() <= 1e-12);
  CHECK(singular.method == tfc::RiccatiMethod::extended_pencil);  // the doubling needs R^-1
}

TEST_CASE("dlqr_servo: integral action tracks a step, the gain tends to lqr_servo's as Ts -> 0") {
  const tfc::SpringMassDamper link{};
  const Eigen::Matrix3d Qc = Eigen::Vector3d(40, 1000, 10000).asDiagonal();
  const Eigen::Matrix<double, 1, 1> Rc = scalar(5);
  const Eigen::RowVector2d C(1, 0);
  const auto continuous = tfc::lqr_servo(link.A(), link.B(), C, Qc, Rc);
  std::vector<double> gain_error;
  for (const double Ts : {0.05, 1e-3, 1e-4}) {
    // Zero-order hold: exp([[A, B], [0, 0]] Ts) = [[Ad, Bd], [0, I]].
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    M.topLeftCorner<2, 2>() = link.A();
    M.topRightCorner<2, 1>() = link.B();
    const Eigen::Matrix3d E = exponential(M * Ts);
    const Eigen::Matrix2d Ad = E.topLeftCorner<2, 2>();
    const Eigen::Vector2d Bd = E.topRightCorner<2, 1>();
    // The sum over samples approximates the integral over time / Ts.
    const auto d = tfc::dlqr_servo(Ad, Bd, C, Eigen::Matrix3d(Qc * Ts), Eigen::Matrix<double, 1, 1>(Rc * Ts), Ts);
    CHECK((d.poles.cwiseAbs().array() < 1).all());
    gain_error.push_back((d.K - continuous.K).norm() / continuous.K.norm());
    double xi = 0;
    Eigen::Vector2d x = Eigen::Vector2d::Zero();
    for (int k = 0; k < int(60 / Ts); ++k) {
      const double u = -(d.Ki(0, 0) * xi + (d.Kx * x)(0));
      xi += Ts * (1.0 - C.dot(x));
      x = Ad * x + Bd * u;
    }
    CHECK(C.dot(x) == Approx(1).margin(1e-6));
  }
  // First order in Ts: ten times smaller a sample time, about ten times closer.
  CHECK(gain_error[1] <= 0.05);
  CHECK(gain_error[2] <= 0.15 * gain_error[1]);
}

TEST_CASE("DARE errors: the PBH mode, the unit circle, an indefinite R, the wrong method, a bad sample time") {
  const Eigen::Matrix2d Au = Eigen::Vector2d(1.5, 0.5).asDiagonal();
  REQUIRE_TFC_ERROR(tfc::dare(Au, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(), scalar(1)),
                    ErrorCode::not_stabilisable, "eigenvalue 1.5 + 0i of A has |z| >= 1");
  // A rotation Q cannot see: its eigenvalues stay on the unit circle.
  Eigen::Matrix2d rotation;
  rotation << std::cos(0.3), -std::sin(0.3), std::sin(0.3), std::cos(0.3);
  REQUIRE_TFC_ERROR(tfc::dare(rotation, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Zero(), scalar(1)),
                    ErrorCode::no_stabilising_solution, "unit circle");
  REQUIRE_TFC_ERROR(tfc::dare(Au, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(), scalar(-1)),
                    ErrorCode::not_positive_semidefinite, "R is not positive semidefinite");
  tfc::DareOptions hamiltonian;
  hamiltonian.method = tfc::RiccatiMethod::hamiltonian;
  REQUIRE_TFC_ERROR(tfc::dare(Eigen::Matrix2d(Au / 2), Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(), scalar(1),
                              hamiltonian),
                    ErrorCode::invalid_argument, "for the CARE");
  REQUIRE_TFC_ERROR(tfc::dlqr_servo(Eigen::Matrix2d(Au / 2), Eigen::Vector2d(0, 1), Eigen::RowVector2d(1, 0),
                                    Eigen::Matrix3d::Identity(), scalar(1), 0.0),
                    ErrorCode::invalid_argument, "sample time must be positive");
}

TEST_CASE("CARE methods: the pencil and the doubling agree with the Hamiltonian, the result names its method, automatic follows R") {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::Index n = 2 + trial, m = 1 + trial % 2;
    const Eigen::MatrixXd A = random_matrix(rng, n, n), B = random_matrix(rng, n, m);
    const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n), R = Eigen::MatrixXd::Identity(m, m);
    tfc::CareOptions hamiltonian, pencil;
    hamiltonian.method = tfc::RiccatiMethod::hamiltonian;
    pencil.method = tfc::RiccatiMethod::extended_pencil;
    const auto h = tfc::care(A, B, Q, R, hamiltonian), p = tfc::care(A, B, Q, R, pencil);
    CHECK(h.method == tfc::RiccatiMethod::hamiltonian);
    CHECK(p.method == tfc::RiccatiMethod::extended_pencil);
    CHECK((h.P - p.P).norm() <= 1e-10 * h.P.norm());
    const auto automatic = tfc::care(A, B, Q, R);
    INFO("trial " << trial << ", automatic: " << tfc::to_string(automatic.method));
    CHECK(automatic.method == tfc::RiccatiMethod::doubling);  // R = I: the fastest method
    CHECK((automatic.P - h.P).norm() <= 1e-10 * h.P.norm());
  }
  // R with rcond 1e-9: the automatic choice is the pencil, which never forms R^-1.
  const Eigen::Matrix2d A = (Eigen::Matrix2d() << 0, 1, -2, -3).finished();
  const Eigen::Matrix2d R = Eigen::Vector2d(1, 1e-9).asDiagonal();
  const auto s = tfc::care(A, Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity(), R);
  CHECK(s.method == tfc::RiccatiMethod::extended_pencil);
  CHECK(s.relative_residual <= 1e-12);
}

}  // namespace tfc_test_dare
