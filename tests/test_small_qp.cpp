// The small QP of the safety filters (tfc/linalg/small_qp.hpp): the projection onto
// A x >= b against every active set tried by brute force, its KKT conditions, and the
// infeasible sets it must report.
#include <tfc/linalg/small_qp.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_small_qp {

namespace {
/// The projection of x0 onto {A x >= b} by trying every set of at most n constraints as
/// equalities: the feasible candidate nearest x0 (infinite if none is feasible).
double brute_force(const Eigen::VectorXd& x0, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, Eigen::VectorXd& best) {
  const int m = int(A.rows()), n = int(x0.size());
  double best_d = std::numeric_limits<double>::infinity();
  for (int mask = 0; mask < (1 << m); ++mask) {
    std::vector<int> set;
    for (int j = 0; j < m; ++j)
      if (mask & (1 << j)) set.push_back(j);
    if (int(set.size()) > n) continue;
    Eigen::MatrixXd N(n, set.size());
    Eigen::VectorXd c(set.size());
    for (std::size_t k = 0; k < set.size(); ++k) {
      N.col(Eigen::Index(k)) = A.row(set[k]).transpose();
      c(Eigen::Index(k)) = b(set[k]);
    }
    Eigen::VectorXd x = x0;
    if (!set.empty()) {
      const Eigen::MatrixXd G = N.transpose() * N;
      if (std::abs(G.determinant()) < 1e-12) continue;
      x = x0 + N * G.ldlt().solve(c - N.transpose() * x0);
    }
    if (((A * x - b).array() < -1e-9).any()) continue;
    if ((x - x0).norm() < best_d) {
      best_d = (x - x0).norm();
      best = x;
    }
  }
  return best_d;
}
}  // namespace

TEST_CASE("small QP: the projection onto random polytopes is the brute force's, with its KKT conditions") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  int solved = 0, infeasible = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 2 + trial % 2, m = 1 + trial % 9;
    Eigen::MatrixXd A = random_matrix(rng, m, n);
    Eigen::VectorXd b(m), x0(n);
    for (int j = 0; j < m; ++j) b(j) = unit(rng);
    for (int i = 0; i < n; ++i) x0(i) = 3 * unit(rng);
    Eigen::VectorXd expected;
    const double d = brute_force(x0, A, b, expected);
    const auto r = tfc::solve_small_qp(x0, A, b);
    INFO("trial " << trial << ", n " << n << ", m " << m);
    if (!std::isfinite(d)) {
      CHECK(r.status == tfc::SmallQpResult::Status::infeasible);
      ++infeasible;
      continue;
    }
    REQUIRE(r.status == tfc::SmallQpResult::Status::solved);
    ++solved;
    CHECK((r.x - expected).norm() < 1e-7 * (1 + expected.norm()));
    CHECK(((A * r.x - b).array() >= -1e-9).all());  // primal feasible
    REQUIRE(r.multipliers.size() == Eigen::Index(r.active.size()));
    Eigen::VectorXd gradient = r.x - x0;  // x - x0 = sum of u_j a_j over the active set, u >= 0
    for (std::size_t k = 0; k < r.active.size(); ++k) {
      CHECK(r.multipliers(Eigen::Index(k)) >= -1e-12);
      CHECK(std::abs(A.row(r.active[k]).dot(r.x) - b(r.active[k])) < 1e-9);  // complementary
      gradient -= r.multipliers(Eigen::Index(k)) * A.row(r.active[k]).transpose();
    }
    CHECK(gradient.norm() < 1e-8 * (1 + (r.x - x0).norm()));
  }
  CHECK(solved > 200);  // 255 of the 400 random sets are feasible
  CHECK(infeasible > 0);
}

TEST_CASE("small QP: feasible x0 is its own answer, contradictions and dependent sets are handled") {
  const Eigen::Vector2d x0(0.5, 0.5);
  Eigen::MatrixXd A(2, 2);
  A << 1, 0, 0, 1;
  const auto inside = tfc::solve_small_qp(x0, A, Eigen::Vector2d(0, 0));
  CHECK(inside.x == x0);
  CHECK(inside.active.empty());
  CHECK(inside.iterations == 0);
  // x >= 1 and -x >= 0 (x <= 0): no point.
  Eigen::MatrixXd C(2, 1);
  C << 1, -1;
  const auto none = tfc::solve_small_qp(Eigen::VectorXd::Zero(1), C, Eigen::Vector2d(1, 0));
  CHECK(none.status == tfc::SmallQpResult::Status::infeasible);
  // The same constraint twice, and one implied by two others: the answer is unique.
  Eigen::MatrixXd D(4, 2);
  D << 1, 1, 1, 1, 1, 0, 0, 1;
  const auto twice = tfc::solve_small_qp(Eigen::Vector2d(-1, -1), D, Eigen::Vector4d(2, 2, 1, 1));
  REQUIRE(twice.status == tfc::SmallQpResult::Status::solved);
  CHECK(twice.x(0) == Approx(1));
  CHECK(twice.x(1) == Approx(1));
  REQUIRE_TFC_ERROR(tfc::solve_small_qp(x0, Eigen::MatrixXd::Ones(2, 3), Eigen::Vector2d::Zero()),
                    tfc::ErrorCode::dimension_mismatch, "A is 2 x 3");
}

}  // namespace tfc_test_small_qp
