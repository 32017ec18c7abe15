// The CARE solver: closed forms, random systems, hard cases and every error path.
#include <tfc/tfc.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_care {

using tfc::ErrorCode;

namespace {
// ||A^T P + P A - P G P + Q||_F over the sum of the terms' norms, independent of the solver.
template <typename MA, typename MG, typename MQ, typename MP>
double residual(const MA& A, const MG& G, const MQ& Q, const MP& P) {
  const Eigen::MatrixXd AtP = A.transpose() * P, PGP = P * G * P;
  return (AtP + AtP.transpose() - PGP + Q).norm() / (2 * AtP.norm() + PGP.norm() + Q.norm());
}
Eigen::Matrix<double, 1, 1> scalar(double v) { return Eigen::Matrix<double, 1, 1>::Constant(v); }

// The chapter 4 link servo's augmented problem (states [xi, d, d']).
struct LinkServoProblem {
  Eigen::Matrix3d A = (Eigen::Matrix3d() << 0, -1, 0, 0, 0, 1, 0, -1, -1).finished();
  Eigen::Vector3d B{0, 0, 1};
  Eigen::Matrix3d Q = Eigen::Vector3d(40, 1000, 10000).asDiagonal();
};
}  // namespace

TEST_CASE("scalar CARE matches its closed form") {
  // 2aP - P^2 b^2 / r + q = 0  =>  P = r (a + sqrt(a^2 + b^2 q / r)) / b^2
  for (double a : {-3.0, -0.1, 0.0, 0.5, 4.0}) {
    const double b = 2.0, q = 3.0, r = 0.7;
    const auto s = tfc::care(scalar(a), scalar(b), scalar(q), scalar(r));
    const double expected = r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
    CHECK(s.P(0, 0) == Approx(expected).epsilon(1e-14));
    CHECK(s.closed_loop_poles(0).real() == Approx(-std::sqrt(a * a + b * b * q / r)).epsilon(1e-12));
  }
}

TEST_CASE("double integrator: P = [[sqrt3, 1], [1, sqrt3]], K = [1, sqrt3]") {
  Eigen::Matrix2d A;
  A << 0, 1, 0, 0;
  const Eigen::Vector2d B(0, 1);
  const auto s = tfc::lqr(A, B, Eigen::Matrix2d::Identity(), scalar(1));
  CHECK(s.P(0, 0) == Approx(std::sqrt(3.0)).epsilon(1e-14));
  CHECK(s.P(0, 1) == Approx(1.0).epsilon(1e-14));
  CHECK(s.P(1, 0) == s.P(0, 1));
  CHECK(s.P(1, 1) == Approx(std::sqrt(3.0)).epsilon(1e-14));
  CHECK(s.K(0, 0) == Approx(1.0).epsilon(1e-14));
  CHECK(s.K(0, 1) == Approx(std::sqrt(3.0)).epsilon(1e-14));
  // Closed loop s^2 + sqrt3 s + 1: poles -sqrt3/2 +- i/2.
  for (int i = 0; i < 2; ++i) {
    CHECK(s.poles(i).real() == Approx(-std::sqrt(3.0) / 2).epsilon(1e-12));
    CHECK(std::abs(s.poles(i).imag()) == Approx(0.5).epsilon(1e-12));
  }
}

TEST_CASE("random stabilisable systems of sizes 2 to 100 reach residual <= 1e-12") {
  // Well conditioned: n/2 inputs. A single input steering 20 random states already
  // gives ||P|| ~ 1e8, where no solver (LAPACK's included) reaches 1e-12.
  std::mt19937 rng(20261212);
  for (int n : {2, 3, 4, 5, 8, 10, 20, 35, 50, 75, 100}) {
    for (int m : {std::max(1, n / 2), std::min(n, 3)}) {
      if (m == 3 && n > 10) continue;
      const Eigen::MatrixXd A = random_matrix(rng, n, n) / std::sqrt(double(n));
      const Eigen::MatrixXd B = random_matrix(rng, n, m);
      const Eigen::MatrixXd Cq = random_matrix(rng, n, n);
      const Eigen::MatrixXd Q = Cq.transpose() * Cq / n + Eigen::MatrixXd::Identity(n, n);
      const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(m, m) * 0.5;
      INFO("n = " << n << ", m = " << m);
      const auto s = tfc::care(A, B, Q, R);
      CHECK(s.relative_residual <= 1e-12);
      const Eigen::MatrixXd G = B * R.inverse() * B.transpose();
      CHECK(residual(A, G, Q, s.P) <= 1e-12);  // recomputed independently of the solver
      CHECK((s.P - s.P.transpose()).norm() == 0.0);
      CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.P).eigenvalues().minCoeff() > 0);
      // The reported poles are those of A - G P, and all are stable.
      const Eigen::VectorXcd poles = Eigen::EigenSolver<Eigen::MatrixXd>(A - G * s.P).eigenvalues();
      CHECK(poles.real().maxCoeff() < 0);
      CHECK(s.closed_loop_poles.real().maxCoeff() < 0);
      const auto sum = [](const Eigen::VectorXcd& v) { return v.sum(); };
      CHECK(std::abs(sum(poles) - sum(s.closed_loop_poles)) <= 1e-8 * n * (A - G * s.P).norm());
    }
  }
}

TEST_CASE("fixed-size and dynamic inputs give the same answer") {
  const auto [A, B, Q] = LinkServoProblem{};
  const auto fixed = tfc::care(A, B, Q, scalar(5));
  const auto dynamic = tfc::care(Eigen::MatrixXd(A), Eigen::MatrixXd(B), Eigen::MatrixXd(Q),
                                 Eigen::MatrixXd(scalar(5)));
  static_assert(decltype(fixed.P)::RowsAtCompileTime == 3, "fixed sizes are kept");
  static_assert(decltype(dynamic.P)::RowsAtCompileTime == Eigen::Dynamic, "dynamic stays dynamic");
  CHECK((fixed.P - dynamic.P).norm() <= 1e-12 * fixed.P.norm());
}

TEST_CASE("balancing and refinement are optional and agree with the default") {
  const auto [A, B, Q] = LinkServoProblem{};
  const auto reference = tfc::care(A, B, Q, scalar(5));
  for (bool balance : {false, true})
    for (bool refine : {false, true}) {
      tfc::CareOptions options;
      options.balance = balance;
      options.refine = refine;
      const auto s = tfc::care(A, B, Q, scalar(5), options);
      CHECK((s.P - reference.P).norm() <= 1e-10 * reference.P.norm());
      INFO("balance " << balance << ", refine " << refine << ", residual " << s.relative_residual);
      // Q spans 40 ... 10000: the raw Hamiltonian loses two digits that balancing or
      // one Kleinman step recover.
      CHECK(s.relative_residual <= (balance || refine ? 1e-13 : 1e-11));
      if (!refine) CHECK_FALSE(s.refined);
    }
}

TEST_CASE("hard cases: accurate answer or a clear error, never a silent wrong answer") {
  // Accepts a result only if its own residual is small and the loop is stable.
  const auto accurate_or_error = [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                    const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
    try {
      const auto s = tfc::care(A, B, Q, R);
      const Eigen::MatrixXd G = B * R.inverse() * B.transpose();
      const double res = residual(A, G, Q, s.P);
      CHECK(res <= 1e-8);
      CHECK(res <= 10 * s.relative_residual + 1e-15);
      CHECK(Eigen::EigenSolver<Eigen::MatrixXd>(A - G * s.P).eigenvalues().real().maxCoeff() < 0);
      return true;
    } catch (const tfc::RiccatiError& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).size() > 20);
      return false;
    }
  };
  SECTION("nearly uncontrollable unstable mode") {
    for (double eps : {1e-2, 1e-4, 1e-6, 1e-9}) {
      Eigen::MatrixXd A(2, 2), B(2, 1);
      A << -1, 0, 0, 2;
      B << 1, eps;
      INFO("coupling " << eps);
      const bool solved = accurate_or_error(A, B, Eigen::MatrixXd::Identity(2, 2),
                                            Eigen::MatrixXd::Identity(1, 1));
      if (eps >= 1e-4) CHECK(solved);  // well enough posed: must be solved
    }
  }
  SECTION("widely scaled Q and R") {
    Eigen::MatrixXd A(3, 3), B(3, 1);
    A << 0, 1, 0, 0, 0, 1, -1, -2, -3;
    B << 0, 0, 1;
    for (double scale : {1e-8, 1e-4, 1e4, 1e8}) {
      INFO("scale " << scale);
      Eigen::MatrixXd Q = Eigen::Vector3d(scale, 1, 1 / scale).asDiagonal();
      CHECK(accurate_or_error(A, B, Q, Eigen::MatrixXd::Constant(1, 1, 1 / scale)));
    }
  }
  SECTION("stiff A") {
    Eigen::MatrixXd A = Eigen::Vector4d(-1e6, -1e3, -1, 1e-3).asDiagonal();
    A(0, 1) = 1e3;
    A(2, 3) = 1;
    CHECK(accurate_or_error(A, Eigen::MatrixXd::Ones(4, 1), Eigen::MatrixXd::Identity(4, 4),
                            Eigen::MatrixXd::Identity(1, 1)));
  }
  SECTION("badly scaled states") {
    Eigen::MatrixXd A(3, 3), B(3, 1);
    A << 0, 1e6, 0, 0, 0, 1e-6, 0, -1e-3, -1;
    B << 0, 0, 1;
    CHECK(accurate_or_error(A, B, Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(1, 1)));
  }
}

TEST_CASE("every input error is reported with what is wrong") {
  const Eigen::Matrix2d A = (Eigen::Matrix2d() << 0, 1, -1, -1).finished();
  const Eigen::Vector2d B(0, 1);
  const Eigen::Matrix2d Q = Eigen::Matrix2d::Identity();
  SECTION("dimension mismatch names the matrix and both sizes") {
    REQUIRE_TFC_ERROR(tfc::care(A, Eigen::MatrixXd::Ones(3, 1), Q, scalar(1)),
                      ErrorCode::dimension_mismatch, "B is 3x1 but must be 2x1");
    REQUIRE_TFC_ERROR(tfc::care(Eigen::MatrixXd::Ones(2, 3), B, Q, scalar(1)),
                      ErrorCode::dimension_mismatch, "A is 2x3");
    REQUIRE_TFC_ERROR(tfc::care(A, B, Eigen::MatrixXd::Identity(3, 3), scalar(1)),
                      ErrorCode::dimension_mismatch, "Q is 3x3 but must be 2x2");
    REQUIRE_TFC_ERROR(tfc::care(A, B, Q, Eigen::MatrixXd::Identity(2, 2)),
                      ErrorCode::dimension_mismatch, "R is 2x2 but must be 1x1");
  }
  SECTION("non-finite entries name the matrix and the entry") {
    Eigen::Matrix2d bad = A;
    bad(1, 0) = std::nan("");
    REQUIRE_TFC_ERROR(tfc::care(bad, B, Q, scalar(1)), ErrorCode::non_finite, "A(1,0)");
    REQUIRE_TFC_ERROR(tfc::care(A, B, Q, scalar(INFINITY)), ErrorCode::non_finite, "R(0,0)");
  }
  SECTION("R must be symmetric positive definite") {
    REQUIRE_TFC_ERROR(tfc::care(A, B, Q, scalar(0)), ErrorCode::not_positive_definite,
                      "R is not positive definite");
    REQUIRE_TFC_ERROR(tfc::care(A, B, Q, scalar(-2)), ErrorCode::not_positive_definite,
                      "R is not positive definite");
    Eigen::Matrix2d R2;
    R2 << 1, 0.5, 0, 1;
    REQUIRE_TFC_ERROR(tfc::care(A, Eigen::Matrix2d::Identity(), Q, R2),
                      ErrorCode::not_positive_definite, "R is not symmetric");
  }
  SECTION("Q must be symmetric (it may be indefinite)") {
    Eigen::Matrix2d Qn;
    Qn << 1, 1, 0, 1;
    REQUIRE_TFC_ERROR(tfc::care(A, B, Qn, scalar(1)), ErrorCode::invalid_argument, "Q is not symmetric");
  }
  SECTION("(A, B) not stabilisable names the eigenvalue") {
    const Eigen::Matrix2d Au = Eigen::Vector2d(1.5, -1).asDiagonal();
    REQUIRE_TFC_ERROR(tfc::care(Au, Eigen::Vector2d(0, 1), Q, scalar(1)),
                      ErrorCode::not_stabilisable, "eigenvalue 1.5 + 0i of A");
    // An uncontrollable oscillation: on the imaginary axis, still not stabilisable.
    Eigen::Matrix3d Ao = Eigen::Matrix3d::Zero();
    Ao(0, 1) = 2;
    Ao(1, 0) = -2;
    Ao(2, 2) = -1;
    REQUIRE_TFC_ERROR(tfc::care(Ao, Eigen::Vector3d(0, 0, 1), Eigen::Matrix3d::Identity(), scalar(1)),
                      ErrorCode::not_stabilisable, "2i of A");
  }
  SECTION("Hamiltonian eigenvalues on the imaginary axis") {
    // Undamped oscillator, stabilisable, but Q = 0 cannot see it: no stabilising P.
    Eigen::Matrix2d Ao;
    Ao << 0, 1, -1, 0;
    REQUIRE_TFC_ERROR(tfc::care(Ao, B, Eigen::Matrix2d::Zero(), scalar(1)),
                      ErrorCode::no_stabilising_solution, "imaginary axis");
    REQUIRE_TFC_ERROR(tfc::care(scalar(0), scalar(1), scalar(0), scalar(1)),
                      ErrorCode::no_stabilising_solution, "imaginary axis");
  }
  SECTION("every error derives from tfc::Error") {
    CHECK_THROWS_AS(tfc::care(A, B, Q, scalar(0)), tfc::Error);
    CHECK_THROWS_AS(tfc::care(A, B, Q, scalar(0)), tfc::InputError);
    CHECK_THROWS_AS(tfc::care(scalar(1), scalar(0), scalar(1), scalar(1)), tfc::RiccatiError);
  }
}

TEST_CASE("CARE: a symmetric indefinite Q is solved when a stabilising solution exists, refused when none does") {
  // Scalar: 2 a P - P^2 b^2 / r + q = 0 with a = b = r = 1: P = 1 + sqrt(1 + q).
  const auto scalar = [](double v) { return Eigen::Matrix<double, 1, 1>::Constant(v); };
  const auto solved = tfc::care(scalar(1), scalar(1), scalar(-0.5), scalar(1));
  CHECK(solved.P(0, 0) == Approx(1 + std::sqrt(0.5)).epsilon(1e-12));
  CHECK(solved.closed_loop_poles(0).real() == Approx(-std::sqrt(0.5)).epsilon(1e-12));
  // q < -1: no real solution; the Hamiltonian's eigenvalues +-i sqrt(-1 - q) are on the axis.
  REQUIRE_TFC_ERROR(tfc::care(scalar(1), scalar(1), scalar(-2), scalar(1)), tfc::ErrorCode::no_stabilising_solution,
                    "imaginary axis");
  // 2 x 2, Q with a negative eigenvalue (-0.13): solved to the residual tolerance, stabilising.
  Eigen::Matrix2d A, Q;
  A << 0, 1, -2, -3;
  Q << 1, 0.3, 0.3, -0.05;
  CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(Q).eigenvalues()(0) < -0.1);
  const auto r = tfc::care(A, Eigen::Matrix2d::Identity(), Q, Eigen::Matrix2d::Identity());
  CHECK(r.relative_residual < 1e-12);
  for (int i = 0; i < 2; ++i) CHECK(r.closed_loop_poles(i).real() < 0);
  const Eigen::Matrix2d residual = A.transpose() * r.P + r.P * A - r.P * r.P + Q;
  CHECK(residual.norm() < 1e-10);
}

TEST_CASE("LQR with a cross weight N: K = R^-1 (B^T P + N^T), the CARE with (P B + N) holds") {
  Eigen::Matrix2d A, Q;
  A << 0, 1, 1, -1;  // unstable
  Q << 4, 1, 1, 2;
  const Eigen::Vector2d B(0, 1), N(0.5, 0.2);
  const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Constant(1);
  const auto d = tfc::lqr(A, B, Q, R, N);
  const Eigen::Matrix2d P = d.P;
  const Eigen::Matrix2d residual = A.transpose() * P + P * A - (P * B + N) * R.inverse() * (B.transpose() * P + N.transpose()) + Q;
  CHECK(residual.norm() < 1e-10 * P.norm());
  const Eigen::RowVector2d K = R.inverse() * (B.transpose() * P + N.transpose());
  CHECK((d.K - K).norm() < 1e-12 * K.norm());
  const Eigen::EigenSolver<Eigen::Matrix2d> closed(A - B * d.K);
  for (int i = 0; i < 2; ++i) {
    CHECK(closed.eigenvalues()(i).real() < 0);
    CHECK(std::abs(closed.eigenvalues()(i).real() - d.poles(i).real()) + std::abs(std::abs(closed.eigenvalues()(i).imag()) - std::abs(d.poles(i).imag())) < 1e-9);
  }
  // N = 0 is the plain LQR.
  const auto plain = tfc::lqr(A, B, Q, R);
  CHECK((tfc::lqr(A, B, Q, R, Eigen::Vector2d::Zero()).K - plain.K).norm() < 1e-13 * plain.K.norm());
  REQUIRE_TFC_ERROR(tfc::lqr(A, B, Q, R, Eigen::VectorXd::Ones(3)), tfc::ErrorCode::dimension_mismatch, "N");  // (a fixed 3-vector: a compile error)
}

}  // namespace tfc_test_care
