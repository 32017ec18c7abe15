#pragma once
/// \file
/// The exact flow of an affine system x' = A x + b, with b constant between events:
///   x(t + s) = Phi(s) x(t) + Gamma(s) b,  Phi(s) = e^{A s},  Gamma(s) = int_0^s e^{A r} dr.
/// Built once per A as a ladder of spans h 2^-k: the Taylor series where ||A||_1 h 2^-k
/// <= 1/2 (20 terms reach rounding), squaring above (Phi(2s) = Phi(s)^2, Gamma(2s) =
/// Gamma(s) + Phi(s) Gamma(s)). Any span is then a product of ladder steps, exact to
/// rounding, and the first root of an affine function g(x) = c x + g0 along the flow is
/// located by bisection on the ladder to far below the resolution of the time axis. A
/// formation link under an LQR, PID or filtered relay law is such a system between its
/// events (tfc/formation/run_by_parts.hpp): no integrator, no step-size control, no
/// restart at a switch.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "tfc/core/error.hpp"

namespace tfc::sim {

/// N states, fixed at compile time: the steps are N x N products in registers (the
/// engine's hot loop; a runtime size spends 40 % of it in Eigen's general kernel); or
/// Eigen::Dynamic, any number, given by A (its steps allocate).
template <int N>
class AffineFlow {
  static_assert(N == Eigen::Dynamic || (N >= 1 && N <= 16), "AffineFlow: 1 to 16 states, or Eigen::Dynamic");
  static constexpr int levels = 53;  ///< spans down to span 2^-52
  static constexpr int series_terms = 20;
  static constexpr int polish_terms = 8;  ///< the series of x(t + r) where ||A r|| <= 1e-3

 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  using RowVector = Eigen::Matrix<double, 1, N>;

  /// Where a bounded advance stopped: `elapsed` <= the span asked for; `root` when it
  /// stopped at a root of g (the state is the one just past it).
  struct Stop {
    double elapsed = 0;
    bool root = false;
  };

  /// A: finite; `span`: the longest single advance (> 0), e.g.
  /// the output interval.
  AffineFlow(const Matrix& A, double span) : A_(A) {
    if (A.rows() != A.cols() || A.rows() == 0)
      throw InputError(ErrorCode::dimension_mismatch,
                       tfc::detail::concat("AffineFlow: A must be square and not empty, got ", A.rows(), " x ", A.cols()));
    if (!A.allFinite()) throw InputError(ErrorCode::non_finite, "AffineFlow: A has a non-finite entry");
    if (!(span > 0) || !std::isfinite(span))
      throw InputError(ErrorCode::invalid_argument, tfc::detail::concat("AffineFlow: the span must be > 0, got ", span));
    // The ladder is built for D^-1 A D, balanced by powers of two (Parlett-Reinsch): a
    // filter's w^2 beside its 1 would otherwise call for more squarings, each adding
    // rounding, than its time constants do.
    const Vector d = balancing(A);
    const Matrix balanced = d.cwiseInverse().asDiagonal() * A * d.asDiagonal();
    const double norm = balanced.cwiseAbs().colwise().sum().maxCoeff();
    spans_.resize(levels);
    Phi_.resize(levels);
    Gamma_.resize(levels);
    int first_series = levels - 1;  // the longest span the series serves
    for (int k = 0; k < levels; ++k) {
      spans_[std::size_t(k)] = std::ldexp(span, -k);
      if (norm * spans_[std::size_t(k)] <= 0.5 && first_series == levels - 1) first_series = k;
    }
    for (int k = levels - 1; k >= first_series; --k)
      series(balanced, spans_[std::size_t(k)], Phi_[std::size_t(k)], Gamma_[std::size_t(k)]);
    for (int k = first_series - 1; k >= 0; --k) {
      const Matrix& P = Phi_[std::size_t(k + 1)];
      Phi_[std::size_t(k)] = P * P;
      Gamma_[std::size_t(k)] = Gamma_[std::size_t(k + 1)] + P * Gamma_[std::size_t(k + 1)];
    }
    for (int k = 0; k < levels; ++k) {  // back to the states of A
      Phi_[std::size_t(k)] = d.asDiagonal() * Phi_[std::size_t(k)] * d.cwiseInverse().asDiagonal();
      Gamma_[std::size_t(k)] = d.asDiagonal() * Gamma_[std::size_t(k)] * d.cwiseInverse().asDiagonal();
    }
    // Root scan: steps of at most half the fastest time constant, so that a root and its
    // return within one step (a grazing double crossing) is the exception the slope test
    // below looks for. The spectral radius from ||A^16||^(1/16) (Gelfand; an upper bound
    // within a small factor), on A scaled to norm one against overflow.
    double radius = 0;
    if (norm > 0) {
      Matrix M = balanced / norm;
      for (int i = 0; i < 4; ++i) M = (M * M).eval();
      radius = norm * std::pow(M.cwiseAbs().colwise().sum().maxCoeff(), 1.0 / 16);
    }
    scan_level_ = 0;
    while (scan_level_ < levels - 8 && radius * spans_[std::size_t(scan_level_)] > 0.5) ++scan_level_;
    while (polish_level_ < levels - 1 && norm * spans_[std::size_t(polish_level_)] > 1e-3) ++polish_level_;
  }

  /// The longest single advance.
  double span() const { return spans_[0]; }
  /// The step of the root scan (a ladder span).
  double scan_step() const { return spans_[std::size_t(scan_level_)]; }

  /// x <- x(t + s), 0 <= s <= span() (give or take rounding): s as a sum of ladder spans
  /// (to span() 2^-52).
  void advance(Vector& x, const Vector& b, double s) const {
    check_span(s);
    Forced forced(*this, b);
    for (int k = 0; k < levels && s > 0; ++k)
      if (takes(s, k)) {
        forced.step(k, x);
        s -= spans_[std::size_t(k)];
      }
  }

  /// Systems that share A, each with its own b: the columns of X and of B. A batch of
  /// identical links advances by one N x N by N x k product per ladder step, Gamma_k B
  /// taken once per level and set of inputs.
  class Batch {
   public:
    using Columns = Eigen::Matrix<double, N, Eigen::Dynamic>;
    explicit Batch(const AffineFlow& flow) : flow_(flow), Gb_(levels) {}
    /// The inputs' columns, one per system, until the next call.
    Columns& inputs() {
      known_.reset();
      return B_;
    }
    /// X <- X(t + s), 0 <= s <= span(): the columns of X with those of inputs().
    void advance(Eigen::Ref<Columns> X, double s) {
      flow_.check_span(s);
      if (X.cols() != B_.cols())
        throw InputError(ErrorCode::dimension_mismatch,
                         tfc::detail::concat("AffineFlow::Batch: ", X.cols(), " states for ", B_.cols(), " inputs"));
      for (int k = 0; k < levels && s > 0; ++k)
        if (flow_.takes(s, k)) {
          const auto i = std::size_t(k);
          if (!known_[i]) {
            Gb_[i].noalias() = flow_.Gamma_[i] * B_;
            known_[i] = true;
          }
          next_.noalias() = flow_.Phi_[i] * X;  // into storage kept from step to step
          X = next_ + Gb_[i];
          s -= flow_.spans_[std::size_t(k)];
        }
    }

   private:
    const AffineFlow& flow_;
    Columns B_, next_;
    std::vector<Columns> Gb_;
    std::bitset<levels> known_;
  };

  /// x <- x(t + r) for the first r in (0, s] where g(x) = c x + g0 changes sign, or r = s
  /// if it keeps it. A root is bracketed on steps of scan_step() (and the ladder pieces of
  /// what is left of s), also where g turns back within one step (its slope c x' changes
  /// sign while heading for zero: the step is scanned again at 1/64 of it), bisected down
  /// the ladder until the series of x(t + r) needs a few terms, then polished by Newton's
  /// method on that polynomial; x is then the state at the root. g(x) = 0 at the start is
  /// not a root: it is the switch that started this segment.
  Stop advance_to_root(Vector& x, const Vector& b, const RowVector& c, double g0, double s) const {
    check_span(s);
    Forced forced(*this, b);
    const RowVector cA = c * A_;
    const double cb = c.dot(b);
    Stop stop;
    double g = c.dot(x) + g0;
    while (s > 0) {
      int k = scan_level_;
      while (k < levels - 1 && spans_[std::size_t(k)] > s) ++k;
      if (spans_[std::size_t(k)] > s) break;  // less than the finest span left
      Vector next = x;
      forced.step(k, next);
      const double g_next = c.dot(next) + g0;
      const bool crossed = opposite(g, g_next) || (g_next == 0 && g != 0);
      if (crossed || turns_back(g, cA.dot(x) + cb, g_next, cA.dot(next) + cb)) {
        if (const auto r = locate(forced, k, x, b, c, g0, g, crossed)) {
          stop.elapsed += *r;
          stop.root = true;
          return stop;
        }
      }
      x = next;
      g = g_next;
      stop.elapsed += spans_[std::size_t(k)];
      s -= spans_[std::size_t(k)];
    }
    return stop;
  }

 private:

  /// Ladder steps under one b, Gamma_k b computed the first time level k is taken.
  class Forced {
   public:
    Forced(const AffineFlow& flow, const Vector& b) : flow_(flow), b_(b) {}
    void step(int k, Vector& x) {
      const auto i = std::size_t(k);
      if (!known_[i]) {
        Gb_[i] = flow_.Gamma_[i] * b_;
        known_[i] = true;
      }
      x = flow_.Phi_[i] * x + Gb_[i];
    }

   private:
    const AffineFlow& flow_;
    const Vector& b_;
    std::bitset<levels> known_;
    std::array<Vector, levels> Gb_;  // on the stack: a switch allocates nothing
  };

  static bool opposite(double a, double b) { return (a < 0 && b > 0) || (a > 0 && b < 0); }
  /// g heads for zero and its slope changes sign within the step: it may touch zero and return.
  static bool turns_back(double g0, double slope0, double g1, double slope1) {
    return opposite(slope0, slope1) && opposite(g0, slope0) && !opposite(g0, g1);
  }
  /// Whether s takes ladder step k: s >= its span, give or take the rounding of s (an
  /// output interval t_out - t one unit short of h would otherwise cost 52 steps).
  bool takes(double s, int k) const {
    return s >= spans_[std::size_t(k)] * (1 - 8 * std::numeric_limits<double>::epsilon());
  }
  void check_span(double s) const {
    if (!(s >= 0) || s > spans_[0] * (1 + 1e-6))  // the rounding of t_out - t at large t
      throw InputError(ErrorCode::invalid_argument,
                       tfc::detail::concat("AffineFlow: a span of ", s, " s, outside [0, ", spans_[0], "]"));
  }
  /// Powers of two d with D^-1 A D balanced: off-diagonal row and column sums within a
  /// factor of about two (Parlett-Reinsch, as LAPACK's dgebal without the permutation).
  static Vector balancing(const Matrix& A) {
    const Eigen::Index n = A.rows();
    Vector d = Vector::Ones(n);
    Matrix M = A;
    for (int sweep = 0; sweep < 40; ++sweep) {
      bool changed = false;
      for (Eigen::Index i = 0; i < n; ++i) {
        const double col = M.col(i).cwiseAbs().sum() - std::abs(M(i, i));
        const double row = M.row(i).cwiseAbs().sum() - std::abs(M(i, i));
        if (!(col > 0) || !(row > 0)) continue;
        int e = 0;
        std::frexp(std::sqrt(row / col), &e);
        if (e >= -1 && e <= 1) continue;
        const double f = std::ldexp(1.0, e);
        M.col(i) *= f;
        M.row(i) /= f;
        d(i) *= f;
        changed = true;
      }
      if (!changed) break;
    }
    return d;
  }
  /// Phi(h) and Gamma(h) of A by their Taylor series (||A h||_1 <= 1/2).
  static void series(const Matrix& A, double h, Matrix& Phi, Matrix& Gamma) {
    const Matrix Ah = A * h;
    Matrix term = Matrix::Identity(A.rows(), A.cols());  // (A h)^j / j!
    Phi = term;
    Gamma = term;  // h sum (A h)^j / (j + 1)!
    for (int j = 1; j < series_terms; ++j) {
      term = (term * Ah / double(j)).eval();
      Phi += term;
      Gamma += term / double(j + 1);
    }
    Gamma *= h;
  }
  /// The root in the step of level k from x (g there): x <- the state at it, the elapsed
  /// time returned. `crossed`: g changes sign over the step; otherwise (a turn back) the
  /// step is scanned at level k + 6 for a sign change first, nothing if there is none.
  std::optional<double> locate(Forced& forced, int k, Vector& x, const Vector& b, const RowVector& c, double g0,
                               double g, bool crossed) const {
    double elapsed = 0;
    if (!crossed) {
      const int fine = std::min(k + 6, levels - 1);
      Vector probe = x;
      bool found = false;
      for (int i = 0; i < (1 << (fine - k)) && !found; ++i) {
        Vector next = probe;
        forced.step(fine, next);
        const double g_next = c.dot(next) + g0;
        if (opposite(g, g_next) || g_next == 0) {
          found = true;
          k = fine;
          x = probe;
        } else {
          probe = next;
          g = g_next;
          elapsed += spans_[std::size_t(fine)];
        }
      }
      if (!found) return std::nullopt;
    }
    // The root lies in (0, spans_[k]] from x: halve down the ladder to the polish level.
    for (int j = k + 1; j <= std::max(k, polish_level_); ++j) {
      Vector mid = x;
      forced.step(j, mid);
      const double g_mid = c.dot(mid) + g0;
      if (!opposite(g, g_mid) && g_mid != 0) {  // not yet: the root is past the midpoint
        x = mid;
        g = g_mid;
        elapsed += spans_[std::size_t(j)];
      }
    }
    const double width = spans_[std::size_t(std::max(k, polish_level_))];
    // x(r) = x + sum_j r^j / j! A^(j-1) (A x + b), and g(x(r)) its polynomial in r.
    Vector terms[polish_terms];
    double coeff[polish_terms + 1];
    terms[0] = A_ * x + b;
    coeff[0] = g;
    coeff[1] = c.dot(terms[0]);
    for (int j = 1; j < polish_terms; ++j) {
      terms[j] = A_ * terms[j - 1] / double(j + 1);
      coeff[j + 1] = c.dot(terms[j]);
    }
    const auto poly = [&](double r, double& slope) {
      double p = coeff[polish_terms], dp = 0;
      for (int j = polish_terms - 1; j >= 0; --j) {
        dp = dp * r + p;
        p = p * r + coeff[j];
      }
      slope = dp;
      return p;
    };
    // Newton's method safeguarded by the bracket [lo, hi] (g's sign at lo is g's).
    double lo = 0, hi = width, r = coeff[1] != 0 ? std::clamp(-g / coeff[1], 0.0, width) : width / 2;
    for (int it = 0; it < 30; ++it) {
      double slope = 0;
      const double p = poly(r, slope);
      if (p == 0) break;
      (opposite(g, p) ? hi : lo) = r;
      double next = slope != 0 ? r - p / slope : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const bool done = std::abs(next - r) <= 4 * std::numeric_limits<double>::epsilon() * std::max(width, r);
      r = next;
      if (done || hi - lo <= 4 * std::numeric_limits<double>::epsilon() * width) break;
    }
    Vector at = x;
    double power = r;
    for (int j = 0; j < polish_terms; ++j, power *= r) at += power * terms[j];
    x = at;
    return elapsed + r;
  }

  Matrix A_;
  std::vector<double> spans_;
  std::vector<Matrix> Phi_, Gamma_;
  int scan_level_ = 0;
  int polish_level_ = 0;  ///< the first span with ||A span||_1 <= 1e-3 (balanced)
};

}  // namespace tfc::sim
