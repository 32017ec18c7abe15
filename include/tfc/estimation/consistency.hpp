#pragma once
/// \file
/// A filter's consistency over a Monte Carlo (Bar-Shalom, Li and Kirubarajan, "Estimation
/// with Applications to Tracking and Navigation", 2001, sec. 5.4): at each time, the
/// normalised estimation error squared e^T P^-1 e (NEES, e = x - x_hat) and the innovation's
/// (NIS), averaged over N independent runs. For a consistent filter N times the average is
/// chi-square with N dof degrees of freedom, so the average lies in
/// [chi2^-1(a/2; N dof), chi2^-1(1 - a/2; N dof)] / N with probability 1 - a (Boost.Math's
/// quantiles). A filter that trusts its model too much (Q too small) lies above the band.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <boost/math/distributions/chi_squared.hpp>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc {

struct ChiSquareBand {
  double lower = 0, upper = 0;
  bool contains(double v) const { return v >= lower && v <= upper; }
};

/// The two-sided `confidence` band of the average of `runs` independent chi-square values
/// of `dof` degrees of freedom each.
inline ChiSquareBand average_chi_square_band(int dof, int runs, double confidence = 0.95) {
  if (dof < 1 || runs < 1 || !(confidence > 0 && confidence < 1))
    throw InputError(ErrorCode::invalid_argument,
                     detail::concat("chi-square band: needs dof >= 1, runs >= 1 and a confidence in (0, 1), got ", dof,
                                    ", ", runs, " and ", confidence));
  const boost::math::chi_squared law(double(dof) * runs);
  const double tail = (1 - confidence) / 2;
  return {boost::math::quantile(law, tail) / runs, boost::math::quantile(boost::math::complement(law, tail)) / runs};
}

/// e^T P^-1 e (P symmetric positive definite).
inline double normalised_error_squared(const Eigen::VectorXd& e, const Eigen::MatrixXd& P) {
  const Eigen::LLT<Eigen::MatrixXd> llt(P);
  if (llt.info() != Eigen::Success)
    throw InputError(ErrorCode::not_positive_definite, "NEES: the covariance is not positive definite");
  return e.dot(llt.solve(e));
}

/// The averages over runs at each time, and the share of the times whose average lies in
/// the band.
struct ConsistencyTrace {
  std::vector<double> time, average;
  ChiSquareBand band;
  double share_inside() const {
    if (average.empty()) return 0;
    std::size_t inside = 0;
    for (const double a : average) inside += band.contains(a) ? 1 : 0;
    return double(inside) / double(average.size());
  }
};

struct Consistency {
  ConsistencyTrace nees, nis;
};

/// The NEES and NIS averaged over runs, from each run's table: the truth's columns
/// `truth`_1..n, the filter's `estimate`_1..n, `covariance`_1..n^2 (column-major, as the
/// filter blocks give P), "nis" and "nis_dof", recorded at the filter's ticks. A row at a
/// tick holds the signals before the tick's update, so the truth at tick k is held against
/// the estimate and covariance of row k + 1, x_k|k and P_k|k; the NIS of row k + 1 is tick
/// k's. Every run must have the same rows, and every tick an update of the same rows.
inline Consistency consistency_of_runs(const std::vector<sim::Recorder>& runs, Eigen::Index n,
                                       const std::string& truth = "x", const std::string& estimate = "x_hat",
                                       const std::string& covariance = "P", double confidence = 0.95) {
  if (runs.empty() || n < 1)
    throw InputError(ErrorCode::invalid_argument, "consistency: needs at least one run and one state");
  const auto name = [](const std::string& base, Eigen::Index i) { return base + "_" + std::to_string(i + 1); };
  Consistency c;
  const std::size_t rows = runs.front().rows();
  if (rows < 2) throw InputError(ErrorCode::invalid_argument, "consistency: a run needs two rows or more");
  c.nees.time = runs.front().column("t");
  c.nees.time.pop_back();
  c.nis.time = c.nees.time;
  c.nees.average.assign(rows - 1, 0.0);
  c.nis.average.assign(rows - 1, 0.0);
  double nis_dof = 0;
  for (const auto& table : runs) {
    if (table.rows() != rows)
      throw InputError(ErrorCode::invalid_argument, detail::concat("consistency: a run has ", table.rows(), " rows, the first ", rows));
    std::vector<std::size_t> x, xh, P;
    for (Eigen::Index i = 0; i < n; ++i) x.push_back(table.column_index(name(truth, i))), xh.push_back(table.column_index(name(estimate, i)));
    for (Eigen::Index i = 0; i < n * n; ++i) P.push_back(table.column_index(name(covariance, i)));
    const std::size_t nis = table.column_index("nis"), dof = table.column_index("nis_dof");
    Eigen::VectorXd e(n);
    Eigen::MatrixXd Pk(n, n);
    for (std::size_t k = 0; k + 1 < rows; ++k) {
      for (Eigen::Index i = 0; i < n; ++i) e(i) = table.at(k, x[std::size_t(i)]) - table.at(k + 1, xh[std::size_t(i)]);
      for (Eigen::Index i = 0; i < n * n; ++i) Pk(i % n, i / n) = table.at(k + 1, P[std::size_t(i)]);
      c.nees.average[k] += normalised_error_squared(e, Pk) / double(runs.size());
      c.nis.average[k] += table.at(k + 1, nis) / double(runs.size());
      nis_dof = std::max(nis_dof, table.at(k + 1, dof));
    }
  }
  const int count = int(runs.size());
  c.nees.band = average_chi_square_band(int(n), count, confidence);
  c.nis.band = average_chi_square_band(std::max(1, int(nis_dof)), count, confidence);
  return c;
}

}  // namespace tfc
