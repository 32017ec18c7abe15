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
/// undirected graph, Moreau 2004). Where every mode lies outside at the lowest frequency the
/// loop is not stable at zero delay and the margin is 0. The frequencies are scanned on a
/// log grid (40 a decade, two decades past the loops on M's slowest mode and its largest
/// degree), each mode followed from cell to cell and its crossing bisected; a mode that
/// crosses twice inside one cell would be seen as none. A continuous delay: the sampling of
/// a network adds its own (docs/graphs.md).

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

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
  // The frequencies that matter lie between those of the loop on M's slowest mode and on its
  // largest degree: sqrt(k_p mu) and k_d mu, or mu in first order, two decades beyond each.
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  const double slow = std::max(eig.cwiseAbs().minCoeff(), 1e-12 * std::max(1.0, delta.maxCoeff()));
  const auto loop = [&](double mu, bool fastest) {
    return second ? (fastest ? std::max(std::sqrt(kp * mu), kd * mu) : std::min(std::sqrt(kp * mu), kd * mu)) : mu;
  };
  const double lo = 1e-2 * loop(slow, false), hi = 1e2 * loop(delta.maxCoeff(), true);
  const int cells = int(std::ceil(40 * std::log10(hi / lo)));  // 40 a decade
  // Each mode followed from cell to cell (the nearest of the next cell's, greedily): near
  // |mu| = 1 a large graph's modes lie close, and one may leave the disc where another
  // enters it, which a count of those outside would not see.
  const auto follow = [&](const Eigen::VectorXcd& before, const Eigen::VectorXcd& now) {
    Eigen::VectorXcd next(n);
    std::vector<char> taken(std::size_t(n), 0);
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::Index best = -1;
      for (Eigen::Index j = 0; j < n; ++j)
        if (!taken[std::size_t(j)] && (best < 0 || std::abs(now(j) - before(k)) < std::abs(now(best) - before(k)))) best = j;
      taken[std::size_t(best)] = 1;
      next(k) = now(best);
    }
    return next;
  };
  const auto phase_delay = [](C mu, double w) {
    double phase = std::arg(mu);
    if (phase < 0) phase += 2 * pi;
    return phase / w;
  };
  double margin = std::numeric_limits<double>::infinity();
  double w0 = lo;
  Eigen::VectorXcd mu0 = modes(w0);
  if ((mu0.array().abs() > 1.0).all()) return 0.0;  // every mode outside at the lowest frequency
  for (int j = 1; j <= cells; ++j) {
    const double w1 = lo * std::pow(hi / lo, double(j) / cells);
    const Eigen::VectorXcd mu1 = follow(mu0, modes(w1));
    for (Eigen::Index k = 0; k < n; ++k) {
      const double g0 = std::abs(mu0(k)) - 1, g1 = std::abs(mu1(k)) - 1;
      if ((g0 > 0) == (g1 > 0)) continue;
      // Mode k meets the circle in (w0, w1): bisect on it (the mode nearest its last value).
      double a = w0, b = w1;
      C at = mu0(k), end = mu1(k);
      for (int it = 0; it < 24; ++it) {
        const double m = std::sqrt(a * b);
        const Eigen::VectorXcd v = modes(m);
        Eigen::Index near = 0;
        (v.array() - 0.5 * (at + end)).abs().minCoeff(&near);
        if ((std::abs(v(near)) > 1) == (g0 > 0)) a = m, at = v(near);
        else b = m, end = v(near);
      }
      margin = std::min(margin, phase_delay(0.5 * (at + end), std::sqrt(a * b)));
    }
    w0 = w1, mu0 = mu1;
  }
  return margin;
}

/// The margin of a consensus configuration on graph g: its Laplacian grounded by the
/// leader's readers (ConsensusConfig::leader), the law's order and gains.
inline double neighbour_delay_margin(const Graph& g, const ConsensusConfig& c) {
  return neighbour_delay_margin(grounded_laplacian(g, c), c.order, c.kp, c.kd);
}

}  // namespace tfc
