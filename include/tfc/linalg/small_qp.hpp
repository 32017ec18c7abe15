#pragma once
/// \file
/// A small dense quadratic program, the projection
///   minimise ½ ||x - x0||²  subject to  A x >= b,
/// by the dual active-set method of Goldfarb and Idnani (1983) for the identity Hessian:
/// it starts from the unconstrained minimum x0, adds the most violated constraint at a
/// time and keeps the multipliers of the active set non-negative, dropping a constraint
/// whose multiplier would turn negative. Every iterate is the optimum of the constraints
/// active so far, so the method ends in at most a few passes over the m constraints, and
/// it detects an infeasible set when a violated constraint depends on active ones with
/// none of them to drop. Made for the safety filters' programs of 2-3 variables and tens of
/// constraints (tfc/guidance/safety_filter.hpp); a diagonal Hessian is a change of scale.

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "tfc/core/error.hpp"

namespace tfc {

struct SmallQpResult {
  enum class Status { solved, infeasible } status = Status::solved;
  Eigen::VectorXd x;                ///< the optimum (infeasible: the last iterate)
  std::vector<int> active;          ///< the constraints active at x
  Eigen::VectorXd multipliers;      ///< theirs, >= 0
  int iterations = 0;
};

/// `tolerance`: a constraint counts as violated below -tolerance (1 + |b|).
SmallQpResult solve_small_qp(const Eigen::VectorXd& x0, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                             double tolerance = 1e-10);

}  // namespace tfc

// Compiled once with the safe area's geometry (TFC_PRECOMPILED_GEOMETRY, src/geometry.cpp).
#if !defined(TFC_PRECOMPILED_GEOMETRY) || defined(TFC_INSTANTIATE_GEOMETRY)
#ifdef TFC_INSTANTIATE_GEOMETRY
#define TFC_QP_INLINE
#else
#define TFC_QP_INLINE inline
#endif
namespace tfc {

TFC_QP_INLINE SmallQpResult solve_small_qp(const Eigen::VectorXd& x0, const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                           double tolerance) {
  const Eigen::Index n = x0.size(), m = A.rows();
  if (A.cols() != n || b.size() != m)
    throw InputError(ErrorCode::dimension_mismatch,
                     detail::concat("small QP: A is ", A.rows(), " x ", A.cols(), ", x0 has ", n, " entries, b ", b.size()));
  SmallQpResult r;
  r.x = x0;
  std::vector<int>& W = r.active;
  std::vector<double> u;  // the active constraints' multipliers
  const auto violation = [&](Eigen::Index j) { return A.row(j).dot(r.x) - b(j); };
  const int limit = int(10 * (m + n) + 10);
  for (int p = -1; r.iterations < limit;) {
    if (p < 0) {  // the most violated constraint (relative to its scale), if any
      double worst = 0;
      for (Eigen::Index j = 0; j < m; ++j) {
        const double s = violation(j) / (1 + std::abs(b(j)));
        if (s < -tolerance && s < worst && std::find(W.begin(), W.end(), int(j)) == W.end()) {
          worst = s;
          p = int(j);
        }
      }
      if (p < 0) break;  // optimal
      u.push_back(0.0);  // p's multiplier grows from 0, held at the end of u
    }
    ++r.iterations;
    const Eigen::VectorXd np = A.row(p).transpose();
    // N: the active normals. z: np projected off them (the primal step); q: the multipliers'
    // rate, N q = np - z.
    const auto k = Eigen::Index(W.size());
    Eigen::MatrixXd N(n, k);
    for (Eigen::Index i = 0; i < k; ++i) N.col(i) = A.row(W[std::size_t(i)]).transpose();
    Eigen::VectorXd q = Eigen::VectorXd::Zero(k), z = np;
    if (k > 0) {
      q = (N.transpose() * N).ldlt().solve(N.transpose() * np);
      z = np - N * q;
    }
    // The partial step: the largest before an active multiplier reaches 0.
    double t1 = std::numeric_limits<double>::infinity();
    Eigen::Index drop = -1;
    for (Eigen::Index i = 0; i < k; ++i)
      if (q(i) > 1e-14 && u[std::size_t(i)] / q(i) < t1) {
        t1 = u[std::size_t(i)] / q(i);
        drop = i;
      }
    const double zz = z.squaredNorm();
    const bool dependent = zz <= 1e-24 * std::max(1.0, np.squaredNorm());
    const double t2 = dependent ? std::numeric_limits<double>::infinity() : -violation(p) / zz;  // the full step
    if (dependent && drop < 0) {  // no active constraint to give way: the set is infeasible
      r.status = SmallQpResult::Status::infeasible;
      break;
    }
    const double t = std::min(t1, t2);
    r.x += t * z;
    for (Eigen::Index i = 0; i < k; ++i) u[std::size_t(i)] -= t * q(i);
    u.back() += t;
    if (t == t2) {  // p joins the active set
      W.push_back(p);
      p = -1;
    } else {  // the blocking constraint leaves, and p is tried again
      W.erase(W.begin() + drop);
      u.erase(u.begin() + drop);
    }
  }
  if (r.iterations >= limit) r.status = SmallQpResult::Status::infeasible;  // cycling: never seen, not hidden
  r.multipliers = Eigen::Map<const Eigen::VectorXd>(u.data(), Eigen::Index(std::min(u.size(), W.size())));
  if (r.status == SmallQpResult::Status::infeasible) r.multipliers.resize(0);
  return r;
}

}  // namespace tfc
#undef TFC_QP_INLINE
#endif
