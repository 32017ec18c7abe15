// The doubling method of tfc::care and tfc::dare: agreement with the Schur and QZ
// methods, the fixed-size path without the heap (this program counts every operator new),
// the fall-back to the Schur methods, and its own errors.
#include <atomic>
#include <cstdlib>
#include <random>
#include <tfc/models/nomoto.hpp>
#include <tfc/models/spring_mass_damper.hpp>
#include <tfc/tfc.hpp>

#include "test_helpers.hpp"

namespace {
std::atomic<long> allocations{0};

/// f's result; count is set to the number of heap allocations f made.
template <typename F>
auto counted(long& count, F&& f) {
  const long before = allocations.load();
  auto result = f();
  count = allocations.load() - before;
  return result;
}

Eigen::Matrix<double, 1, 1> scalar(double v) { return Eigen::Matrix<double, 1, 1>::Constant(v); }

template <int N, int M>
struct FixedProblem {
  Eigen::Matrix<double, N, N> A, Q;
  Eigen::Matrix<double, N, M> B, Ncross;
  Eigen::Matrix<double, M, M> R;
};

/// A random problem with a cross weight small enough to keep Q - N R^-1 N^T definite, and
/// an A whose scale sets how unstable it is.
template <int N, int M>
FixedProblem<N, M> random_problem(std::mt19937& rng, double a_scale) {
  FixedProblem<N, M> p;
  p.A = random_matrix(rng, N, N) * a_scale;
  p.B = random_matrix(rng, N, M);
  const Eigen::MatrixXd C = random_matrix(rng, N, N);
  p.Q = C.transpose() * C + Eigen::Matrix<double, N, N>::Identity();
  p.R = Eigen::Matrix<double, M, M>::Identity() * 0.5;
  p.Ncross = random_matrix(rng, N, M) * 0.1;
  return p;
}
}  // namespace

// Every malloc of the program is counted: this definition interposes glibc's, to which it
// forwards. Not under AddressSanitizer, which interposes malloc itself.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool counting_allocations = false;
#else
constexpr bool counting_allocations = true;
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* malloc(std::size_t size) noexcept {
  ++allocations;
  return __libc_malloc(size);
}
#endif

TEST_CASE("doubling: the allocation count sees Eigen's heap") {
  long n = 0;
  const Eigen::MatrixXd m = counted(n, [] { return Eigen::MatrixXd(Eigen::MatrixXd::Random(20, 20)); });
  CHECK(m.allFinite());
  if (counting_allocations) CHECK(n >= 1);
}

TEST_CASE("doubling: fixed-size designs run without the heap and agree with the Schur method") {
  tfc::CareOptions hamiltonian;
  hamiltonian.method = tfc::RiccatiMethod::hamiltonian;
  // The chapter 4 link servo (3 states) and the 2nd-order Nomoto heading servo (4 states).
  const tfc::SpringMassDamper link{};
  const Eigen::Matrix3d q_link = Eigen::Vector3d(40, 1000, 10000).asDiagonal();
  const auto servo = tfc::lqr_servo(link.A(), link.B(), Eigen::RowVector2d(1, 0), q_link, scalar(5));
  const Eigen::Matrix3d A3 = servo.A_aug;
  const Eigen::Vector3d B3 = servo.B_aug;
  const auto heap_free = [](long n) { return !counting_allocations || n == 0; };
  long n = -1;
  const auto care3 = counted(n, [&] { return tfc::care(A3, B3, q_link, scalar(5)); });
  CHECK(heap_free(n));
  CHECK(care3.method == tfc::RiccatiMethod::doubling);
  CHECK(care3.relative_residual <= 1e-15);
  const auto schur3 = tfc::care(A3, B3, q_link, scalar(5), hamiltonian);
  CHECK((care3.P - schur3.P).norm() <= 1e-13 * schur3.P.norm());

  const auto ship = tfc::NomotoSecondOrder::mariner();
  const Eigen::Matrix4d q_heading = Eigen::Vector4d(3, 1000, 1, 1).asDiagonal();
  const auto heading = tfc::lqr_servo(ship.A(), ship.B(), Eigen::RowVector3d(1, 0, 0), q_heading, scalar(100));
  const Eigen::Matrix4d A4 = heading.A_aug;
  const Eigen::Vector4d B4 = heading.B_aug;
  const auto lqr4 = counted(n, [&] { return tfc::lqr(A4, B4, q_heading, scalar(100)); });
  CHECK(heap_free(n));
  const auto schur4 = tfc::care(A4, B4, q_heading, scalar(100), hamiltonian);
  CHECK((lqr4.P - schur4.P).norm() <= 1e-12 * schur4.P.norm());
  CHECK((lqr4.K - heading.K).norm() <= 1e-10 * heading.K.norm());

  // The DARE of 5 states and 2 inputs, and a discrete LQR.
  std::mt19937 rng(3);
  const auto p = random_problem<5, 2>(rng, 0.45);
  const auto dare5 = counted(n, [&] { return tfc::dare(p.A, p.B, p.Q, p.R, p.Ncross); });
  CHECK(heap_free(n));
  CHECK(dare5.method == tfc::RiccatiMethod::doubling);
  tfc::DareOptions pencil;
  pencil.method = tfc::RiccatiMethod::extended_pencil;
  const auto qz5 = tfc::dare(p.A, p.B, p.Q, p.R, p.Ncross, pencil);
  CHECK((dare5.P - qz5.P).norm() <= 1e-12 * qz5.P.norm());
  const auto dlqr5 = counted(n, [&] { return tfc::dlqr(p.A, p.B, p.Q, p.R); });
  CHECK(heap_free(n));
  CHECK((dlqr5.poles.cwiseAbs().array() < 1).all());
}

TEST_CASE("doubling: random CARE and DARE with cross weights agree with the Schur and QZ methods") {
  std::mt19937 rng(29);
  tfc::CareOptions hamiltonian, pencil;
  hamiltonian.method = tfc::RiccatiMethod::hamiltonian;
  pencil.method = tfc::RiccatiMethod::extended_pencil;
  for (int trial = 0; trial < 20; ++trial) {
    // Unstable and stable A alike (scale 1.5 or 0.3), fixed 6 x 2 and dynamic 9 x 3.
    const double a_scale = trial % 2 ? 1.5 : 0.3;
    const auto f = random_problem<6, 2>(rng, a_scale);
    const auto c = tfc::care(f.A, f.B, f.Q, f.R, f.Ncross);
    INFO("trial " << trial << ", CARE residual " << c.relative_residual << ", refined " << c.refined);
    CHECK(c.method == tfc::RiccatiMethod::doubling);
    CHECK(c.relative_residual <= 1e-13);
    CHECK((c.closed_loop_poles.real().array() < 0).all());
    const auto ch = tfc::care(f.A, f.B, f.Q, f.R, f.Ncross, hamiltonian);
    CHECK((c.P - ch.P).norm() <= 1e-11 * ch.P.norm());

    const auto g = random_problem<9, 3>(rng, a_scale / 3);
    const Eigen::MatrixXd A = g.A, B = g.B, Q = g.Q, R = g.R, N = g.Ncross;
    const auto d = tfc::dare(A, B, Q, R, N);
    CHECK(d.method == tfc::RiccatiMethod::doubling);
    CHECK(d.relative_residual <= 1e-13);
    CHECK((d.closed_loop_poles.cwiseAbs().array() < 1).all());
    const auto dq = tfc::dare(A, B, Q, R, N, pencil);
    CHECK((d.P - dq.P).norm() <= 1e-10 * dq.P.norm());
  }
}

TEST_CASE("doubling: where it cannot answer, the Schur methods do, and its own errors are typed") {
  // a = 1, q = 0: (A, Q) is not detectable, and the doubling (gamma = a makes A - gamma I
  // singular; twice gamma is taken) converges to X = 0, a solution that does not
  // stabilise (a - 0 = 1). It is rejected, and the Schur method gives the stabilising P = 2.
  const auto s = tfc::care(scalar(1), scalar(1), scalar(0), scalar(1));
  CHECK(s.method == tfc::RiccatiMethod::hamiltonian);
  CHECK(s.P(0, 0) == Approx(2).epsilon(1e-14));
  CHECK(s.closed_loop_poles(0).real() == Approx(-1).epsilon(1e-14));
  // q < -1: the Hamiltonian's eigenvalues +-i sqrt(-1 - q) are on the axis. The doubling
  // does not converge; automatic gives the Schur method's verdict, doubling alone a failure.
  REQUIRE_TFC_ERROR(tfc::care(scalar(1), scalar(1), scalar(-2), scalar(1)), tfc::ErrorCode::no_stabilising_solution,
                    "imaginary axis");
  tfc::CareOptions doubling;
  doubling.method = tfc::RiccatiMethod::doubling;
  REQUIRE_TFC_ERROR(tfc::care(scalar(1), scalar(1), scalar(-2), scalar(1), doubling), tfc::ErrorCode::solver_failure,
                    "did not reach a stabilising solution");
  REQUIRE_TFC_ERROR(tfc::care(Eigen::MatrixXd(scalar(1)), Eigen::MatrixXd(scalar(1)), Eigen::MatrixXd(scalar(-2)),
                              Eigen::MatrixXd(scalar(1)), doubling),
                    tfc::ErrorCode::solver_failure, "did not reach a stabilising solution");
  // An unstabilisable mode: the verdict names it, whichever size path is taken.
  REQUIRE_TFC_ERROR(tfc::care(Eigen::Matrix2d(Eigen::Vector2d(1, -1).asDiagonal()), Eigen::Vector2d(0, 1),
                              Eigen::Matrix2d::Identity(), scalar(1)),
                    tfc::ErrorCode::not_stabilisable, "1");
  // The DARE's doubling forms R^-1: a singular R is refused by it, solved on the pencil.
  Eigen::Matrix2d A1;
  A1 << 2, -1, 1, 0;
  const Eigen::Matrix2d Q1 = Eigen::Vector2d(0, 1).asDiagonal();
  REQUIRE_TFC_ERROR(tfc::dare(A1, Eigen::Vector2d(1, 0), Q1, scalar(0), doubling),
                    tfc::ErrorCode::not_positive_definite, "use 'extended_pencil'");
  CHECK(tfc::dare(A1, Eigen::Vector2d(1, 0), Q1, scalar(0)).method == tfc::RiccatiMethod::extended_pencil);
  // An inaccurate doubling answer is refined by Newton steps, never returned silently: a
  // residual tolerance no method meets.
  tfc::CareOptions strict;
  strict.residual_tolerance = 1e-30;
  const Eigen::Matrix2d A2 = (Eigen::Matrix2d() << 0, 1, -2, -3).finished();
  REQUIRE_TFC_ERROR(tfc::care(A2, Eigen::Vector2d(0, 1), Eigen::Matrix2d::Identity(), scalar(0.3), strict),
                    tfc::ErrorCode::inaccurate_solution,
                    "exceeds the tolerance 1e-30");
}
