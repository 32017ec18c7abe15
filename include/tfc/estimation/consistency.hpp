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
#include <vector>

#include "tfc/core/error.hpp"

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

}  // namespace tfc
