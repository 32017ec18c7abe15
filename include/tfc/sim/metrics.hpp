#pragma once
/// \file
/// Step-response metrics from sampled responses: settling time in a relative band
/// and overshoot, both relative to the step size.

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

namespace tfc::sim {

struct StepMetrics {
  double t_step = 0, from = 0, to = 0;
  std::optional<double> settling_time;  ///< after t_step; empty if not settled in the window
  double overshoot_pct = 0;             ///< beyond `to`, in % of |to - from|
  std::optional<double> first_entry;    ///< first entry into the band, after t_step
};

/// step_metrics taken one sample at a time, for runs whose samples are not kept.
class StepTracker {
 public:
  StepTracker(double t_step, double t_end, double from, double to, double band = 0.02)
      : m_{t_step, from, to, std::nullopt, 0.0, std::nullopt},
        t_end_(t_end),
        size_(std::abs(to - from)),
        direction_(to > from ? 1.0 : -1.0),
        band_(band),
        last_outside_(t_step) {}

  /// The sample (t, y); ignored outside [t_step, t_end).
  void add(double t, double y) {
    if (size_ == 0 || t < m_.t_step || t >= t_end_) return;
    any_ = true;
    const double error = y - m_.to;
    m_.overshoot_pct = std::max(m_.overshoot_pct, 100.0 * direction_ * error / size_);
    const bool inside = std::abs(error) <= band_ * size_;
    if (inside && !m_.first_entry) m_.first_entry = t - m_.t_step;
    if (!inside) last_outside_ = t;
    outside_at_end_ = !inside;
  }
  StepMetrics result() const {
    StepMetrics m = m_;
    if (any_ && !outside_at_end_) m.settling_time = last_outside_ - m_.t_step;
    return m;
  }

 private:
  StepMetrics m_;
  double t_end_, size_, direction_, band_, last_outside_;
  bool any_ = false, outside_at_end_ = false;
};

/// Samples (t[i], y[i]) in [t_step, t_end) of a step from `from` to `to`.
inline StepMetrics step_metrics(const std::vector<double>& t, const std::vector<double>& y, double t_step,
                                double t_end, double from, double to, double band = 0.02) {
  StepTracker tracker(t_step, t_end, from, to, band);
  for (std::size_t i = 0; i < t.size(); ++i) tracker.add(t[i], y[i]);
  return tracker.result();
}

}  // namespace tfc::sim
