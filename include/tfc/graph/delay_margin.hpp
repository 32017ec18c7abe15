#pragma once
/// \file
/// The delay that breaks consensus when the delay is on what each vehicle reads of the
/// others alone (the network's), its own states read at once: the disagreement e then
/// moves on
///     P(s) e = -c(s) (Delta - e^{-s tau} A) e,
/// P = s and c = 1 for the first-order law, P = s^2 and c = k_p + k_d s for the second-order
/// one, with M = L + diag(b) the Laplacian grounded by the leader's weights b (none: L),
/// Delta = diag(M) undelayed and A = Delta - M what is read through the delay. A root
/// crosses the imaginary axis at s = j w where z = e^{-j w tau} solves
///     det(P(jw) + c(jw) Delta - z c(jw) A) = 0,
/// so z = 1 / mu with mu an eigenvalue of diag(c / (P + c Delta_ii)) A, and |mu| = 1: the
/// margin is the least tau = arg(mu) / w (mod 2 pi / w) over the frequencies where some
/// |mu| crosses 1. No crossing: stable at every delay (first-order consensus over an
/// undirected graph, Moreau 2004). Where every mode crosses 1 the loop is not stable at
/// zero delay and the margin is 0. The frequencies are scanned on a log grid and each
/// crossing bisected; two crossings inside one cell of the grid (300 over 6 decades) would
/// be seen as none.

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include <Eigen/Eigenvalues>

#include "tfc/core/error.hpp"
#include "tfc/graph/consensus.hpp"

namespace tfc {

/// The margin of the law of order `order` (gains kp, kd for the second) on the grounded
/// Laplacian M (n x n, rows the readers); infinity where no delay breaks it.
inline double neighbour_delay_margin(const Eigen::MatrixXd& M, ConsensusConfig::Order order, double kp = 1, double kd = 1) {
  const Eigen::Index n = M.rows();
  if (n == 0 || M.cols() != n)
    throw InputError(ErrorCode::dimension_mismatch, detail::concat("delay margin: M is ", M.rows(), " x ", M.cols(), ", not square"));
  const bool second = order == ConsensusConfig::Order::second;
  const Eigen::VectorXd delta = M.diagonal();
  const Eigen::MatrixXd A = Eigen::MatrixXd(delta.asDiagonal()) - M;
  if (A.isZero(0)) return std::numeric_limits<double>::infinity();  // nobody reads anyone: no delay in the loop
  using C = std::complex<double>;
  const auto modes = [&](double w) {
    const C s(0, w), c = second ? C(kp, kd * w) : C(1, 0), p = second ? s * s : s;
    Eigen::MatrixXcd N = A.cast<C>();
    for (Eigen::Index i = 0; i < n; ++i) N.row(i) *= c / (p + c * delta(i));
    return Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(N, false).eigenvalues();
  };
  const auto outside = [&](double w) {
    const Eigen::VectorXcd mu = modes(w);
    return int((mu.array().abs() > 1.0).count());
  };
  // The frequencies that matter lie about those of the loops: sqrt(k_p Delta) and k_d Delta.
  const double top = std::max(1.0, delta.maxCoeff()) * (second ? std::max({1.0, kp, kd}) : 1.0);
  const double lo = 1e-3 * top, hi = 1e3 * top;
  constexpr int cells = 300;
  double margin = std::numeric_limits<double>::infinity();
  double w0 = lo;
  int k0 = outside(w0);
  if (k0 == n) return 0.0;  // every mode outside at the lowest frequency: not stable undelayed
  for (int j = 1; j <= cells; ++j) {
    const double w1 = lo * std::pow(hi / lo, double(j) / cells);
    const int k1 = outside(w1);
    if (k1 != k0) {  // a crossing in (w0, w1): bisect it, then take the mode on the unit circle
      double a = w0, b = w1;
      for (int it = 0; it < 40; ++it) {
        const double m = std::sqrt(a * b);
        (outside(m) == k0 ? a : b) = m;
      }
      const double w = std::sqrt(a * b);
      // Every mode on the unit circle there (a bipartite graph's come in pairs mu, -mu).
      const Eigen::VectorXcd mu = modes(w);
      const double nearest = (mu.array().abs() - 1.0).abs().minCoeff();
      for (Eigen::Index k = 0; k < n; ++k) {
        if (std::abs(std::abs(mu(k)) - 1.0) > nearest + 1e-6) continue;
        double phase = std::arg(mu(k));
        if (phase < 0) phase += 2 * pi;
        margin = std::min(margin, phase / w);
      }
    }
    w0 = w1, k0 = k1;
  }
  return margin;
}

/// The margin of a consensus configuration on graph g: its Laplacian grounded by the
/// leader's readers (ConsensusConfig::leader), the law's order and gains.
inline double neighbour_delay_margin(const Graph& g, const ConsensusConfig& c) {
  Eigen::MatrixXd M = g.laplacian();
  if (c.leader)
    for (const int r : c.leader->readers) M(r - 1, r - 1) += c.leader->gain;
  return neighbour_delay_margin(M, c.order, c.kp, c.kd);
}

}  // namespace tfc
