#pragma once
/// \file
/// Piecewise-constant signal sources: step sequence, pulse train, repeating stair
/// and their sum. Each knows its next change, so the simulator stops exactly there
/// (a scheduled event) instead of stepping over the edge.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "tfc/core/error.hpp"

namespace tfc::sim {

constexpr double never = std::numeric_limits<double>::infinity();

class Signal {
 public:
  virtual ~Signal() = default;
  virtual double value(double t) const = 0;
  /// The first time > t at which value() changes (never if none).
  virtual double next_change(double t) const = 0;
};
using SignalPtr = std::shared_ptr<const Signal>;

/// Two times closer than the signals' rounding tolerance (1e-9 relative) are one instant:
/// an edge, an event or a root there happens at the same time.
inline double time_tolerance(double t) { return 1e-9 * std::max(1.0, std::abs(t)); }
inline bool same_instant(double a, double b) { return std::abs(a - b) <= time_tolerance(b); }
/// `s` where it is after t (not the same instant) and before `next`; else `next`: the
/// step of a search for the first scheduled time after t.
inline double earlier_after(double t, double s, double next) {
  return s > t && !same_instant(s, t) && s < next ? s : next;
}

namespace detail {
/// Edge counting tolerant of rounding: an edge at t counts as passed at t.
inline double edges_passed(double t, double origin, double period) {
  return std::floor((t - origin) / period + 1e-9);
}
}  // namespace detail

/// value = values[k] for times[k] <= t < times[k+1]; values[0] before times[0] too.
class StepSequence final : public Signal {
 public:
  StepSequence(std::vector<double> times, std::vector<double> values)
      : times_(std::move(times)), values_(std::move(values)) {
    if (times_.empty() || times_.size() != values_.size())
      throw InputError(ErrorCode::invalid_argument,
                       "step sequence: times and values must be non-empty and of equal length");
    for (std::size_t i = 1; i < times_.size(); ++i)
      if (!(times_[i] > times_[i - 1]))
        throw InputError(ErrorCode::invalid_argument, "step sequence: times must increase");
  }
  double value(double t) const override { return values_[index(t)]; }
  double next_change(double t) const override {
    for (double edge : times_)
      if (edge > t + tolerance(t)) return edge;
    return never;
  }
  const std::vector<double>& times() const { return times_; }
  const std::vector<double>& values() const { return values_; }

 private:
  static double tolerance(double t) { return time_tolerance(t); }
  std::size_t index(double t) const {
    std::size_t k = 0;
    while (k + 1 < times_.size() && times_[k + 1] <= t + tolerance(t)) ++k;
    return k;
  }
  std::vector<double> times_, values_;
};

/// amplitude during [delay + k period, delay + k period + width), 0 otherwise.
class PulseTrain final : public Signal {
 public:
  PulseTrain(double amplitude, double period, double width, double delay = 0)
      : amplitude_(amplitude), period_(period), width_(width), delay_(delay) {
    if (!(period > 0) || !(width > 0) || !(width < period))
      throw InputError(ErrorCode::invalid_argument, "pulse train: need 0 < width < period");
  }
  double value(double t) const override {
    if (t + 1e-9 < delay_) return 0;
    const double k = detail::edges_passed(t, delay_, period_);
    return (t - delay_ - k * period_) < width_ - 1e-9 * period_ ? amplitude_ : 0;
  }
  double next_change(double t) const override {
    if (t + 1e-9 < delay_) return delay_;
    const double start = delay_ + detail::edges_passed(t, delay_, period_) * period_;
    return t + 1e-9 * period_ < start + width_ ? start + width_ : start + period_;
  }

 private:
  double amplitude_, period_, width_, delay_;
};

/// values[k mod n] during [k step, (k+1) step).
class RepeatingStair final : public Signal {
 public:
  RepeatingStair(std::vector<double> values, double step) : values_(std::move(values)), step_(step) {
    if (values_.empty() || !(step > 0))
      throw InputError(ErrorCode::invalid_argument, "repeating stair: need values and step > 0");
  }
  double value(double t) const override {
    const auto k = static_cast<long long>(std::max(0.0, detail::edges_passed(t, 0, step_)));
    return values_[static_cast<std::size_t>(k % static_cast<long long>(values_.size()))];
  }
  double next_change(double t) const override {
    return (std::max(0.0, detail::edges_passed(t, 0, step_)) + 1) * step_;
  }

 private:
  std::vector<double> values_;
  double step_;
};

class SignalSum final : public Signal {
 public:
  explicit SignalSum(std::vector<SignalPtr> terms) : terms_(std::move(terms)) {}
  double value(double t) const override {
    double sum = 0;
    for (const auto& s : terms_) sum += s->value(t);
    return sum;
  }
  double next_change(double t) const override {
    double next = never;
    for (const auto& s : terms_) next = std::min(next, s->next_change(t));
    return next;
  }

 private:
  std::vector<SignalPtr> terms_;
};

class Constant final : public Signal {
 public:
  explicit Constant(double v) : v_(v) {}
  double value(double) const override { return v_; }
  double next_change(double) const override { return never; }

 private:
  double v_;
};

}  // namespace tfc::sim
