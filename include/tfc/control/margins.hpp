#pragma once
/// \file
/// Stability margins of a single-input, single-output loop (issue 15: the link loops'
/// tolerance of communication delay). L(jw) is given as a function of w, or built from a
/// state-space model; a delay tau multiplies it by e^{-j w tau}. On a logarithmic grid the
/// magnitude and the unwrapped phase are tabulated (the frequency response), and every
/// crossing is refined by bisection on the exact L:
/// - gain crossovers |L(jw_c)| = 1: the phase margin PM = 180 deg + arg L(jw_c), taken in
///   (-180, 180], the crossover with the smallest |PM| (as python-control's `margin`); the
///   delay margin, the smallest over the crossovers of the phase lag that brings L(jw_c) to
///   -1 turning clockwise, in [0, 360) deg, over w_c (a delay adds -w tau and leaves |L|
///   alone);
/// - phase crossovers arg L(jw_p) = -180 deg (mod 360): the gain margin 1 / |L(jw_p)|, the
///   smallest over them (infinite when the phase never crosses).
/// Crossings outside [w_min, w_max] are not seen: choose the grid to hold the loop's
/// dynamics.

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <vector>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"

namespace tfc {

/// L(jw) as a function of w [rad/s].
using FrequencyResponse = std::function<std::complex<double>(double)>;

/// L(s) = C (sI - A)^-1 B + D of a state-space loop (B a column, C a row).
inline FrequencyResponse loop_response(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& C,
                                       double D = 0) {
  if (A.rows() != A.cols() || B.size() != A.rows() || C.size() != A.rows())
    throw InputError(ErrorCode::dimension_mismatch,
                     detail::concat("loop_response: A is ", A.rows(), " x ", A.cols(), ", B has ", B.size(),
                                    " rows, C ", C.size(), " columns"));
  const Eigen::MatrixXcd Ac = A.cast<std::complex<double>>();
  const Eigen::VectorXcd Bc = B.cast<std::complex<double>>();
  const Eigen::RowVectorXcd Cc = C.cast<std::complex<double>>();
  return [Ac, Bc, Cc, D](double w) {
    Eigen::MatrixXcd M = -Ac;
    M.diagonal().array() += std::complex<double>(0, w);
    return (Cc * M.partialPivLu().solve(Bc))(0) + D;
  };
}

/// The loop of a state feedback u = -K x on x' = A x + B u, broken at the plant's input:
/// L(s) = K (sI - A)^-1 B (negative feedback: 1 + L is the return difference).
inline FrequencyResponse state_feedback_loop(const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                                             const Eigen::RowVectorXd& K) {
  return loop_response(A, B, K);
}

struct Margins {
  static constexpr double none = std::numeric_limits<double>::infinity();
  double gain_margin = none;      ///< factor (none: the phase never crosses -180 deg)
  double phase_crossover = std::numeric_limits<double>::quiet_NaN();  ///< w_p [rad/s]
  double phase_margin = none;     ///< [rad] (none: |L| never crosses 1)
  double gain_crossover = std::numeric_limits<double>::quiet_NaN();   ///< w_c [rad/s]
  double delay_margin = none;     ///< [s]
  /// The grid: w [rad/s], |L|, arg L unwrapped [rad].
  std::vector<double> frequency, magnitude, phase;
};

/// The margins of L(jw) e^{-j w delay} over [w_min, w_max] (`points` on a log grid).
inline Margins margins(const FrequencyResponse& L, double delay = 0, double w_min = 1e-4, double w_max = 1e4,
                       int points = 4000) {
  if (!(w_min > 0 && w_max > w_min && points >= 2) || !(delay >= 0))
    throw InputError(ErrorCode::invalid_argument,
                     detail::concat("margins: needs 0 < w_min < w_max, points >= 2 and a delay >= 0; got w_min = ",
                                    w_min, ", w_max = ", w_max, ", points = ", points, ", delay = ", delay));
  const auto at = [&](double w) { return L(w) * std::polar(1.0, -w * delay); };
  Margins m;
  const double ratio = std::log(w_max / w_min) / (points - 1);
  for (int k = 0; k < points; ++k) {
    const double w = w_min * std::exp(ratio * k);
    const auto l = at(w);
    if (!std::isfinite(l.real()) || !std::isfinite(l.imag()))
      throw InputError(ErrorCode::invalid_argument, detail::concat("margins: L(jw) is not finite at w = ", w, " rad/s"));
    double phase = std::arg(l);
    if (k > 0) phase += 2 * pi * std::round((m.phase.back() - phase) / (2 * pi));  // continuous
    m.frequency.push_back(w);
    m.magnitude.push_back(std::abs(l));
    m.phase.push_back(phase);
  }
  // The unwrapped phase near w, for a point between grid points k and k + 1.
  const auto phase_near = [&](double w, std::size_t k) {
    const double p = std::arg(at(w));
    return p + 2 * pi * std::round((m.phase[k] - p) / (2 * pi));
  };
  const auto refine = [&](double lo, double hi, const auto& f) {  // f(lo), f(hi) of opposite signs
    const double f_lo = f(lo);
    for (int i = 0; i < 100 && hi - lo > 1e-14 * hi; ++i) {
      const double mid = std::sqrt(lo * hi);
      (f(mid) > 0) == (f_lo > 0) ? lo = mid : hi = mid;
    }
    return std::sqrt(lo * hi);
  };
  for (std::size_t k = 0; k + 1 < m.frequency.size(); ++k) {
    const double w0 = m.frequency[k], w1 = m.frequency[k + 1];
    // Gain crossover: log |L| changes sign.
    const double g0 = std::log(m.magnitude[k]), g1 = std::log(m.magnitude[k + 1]);
    if ((g0 > 0) != (g1 > 0)) {
      const double wc = refine(w0, w1, [&](double w) { return std::log(std::abs(at(w))); });
      const double phase = phase_near(wc, k), pm = wrap_angle(pi + phase);
      if (std::abs(pm) < std::abs(m.phase_margin)) {
        m.phase_margin = pm;
        m.gain_crossover = wc;
      }
      // The lag a delay must add to bring L(jw_c) to -1, turning clockwise: in [0, 2 pi).
      const double lag = std::fmod(std::fmod(pi + phase, 2 * pi) + 2 * pi, 2 * pi);
      m.delay_margin = std::min(m.delay_margin, lag / wc);
    }
    // Phase crossover: the phase passes an odd multiple of -pi.
    const auto turns = [&](double p) { return std::floor((p + pi) / (2 * pi)); };
    if (turns(m.phase[k]) != turns(m.phase[k + 1])) {
      const double level = 2 * pi * std::max(turns(m.phase[k]), turns(m.phase[k + 1])) - pi;
      const double wp = refine(w0, w1, [&](double w) { return phase_near(w, k) - level; });
      const double gm = 1 / std::abs(at(wp));
      if (gm < m.gain_margin) {
        m.gain_margin = gm;
        m.phase_crossover = wp;
      }
    }
  }
  return m;
}

}  // namespace tfc
