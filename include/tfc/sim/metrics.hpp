#pragma once
/// \file
/// Step-response metrics from sampled responses: settling time in a relative band
/// and overshoot, both relative to the step size.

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

/// Samples (t[i], y[i]) in [t_step, t_end) of a step from `from` to `to`.
inline StepMetrics step_metrics(const std::vector<double>& t, const std::vector<double>& y, double t_step,
                                double t_end, double from, double to, double band = 0.02) {
  StepMetrics m{t_step, from, to, std::nullopt, 0.0, std::nullopt};
  const double size = std::abs(to - from);
  if (size == 0) return m;
  const double direction = to > from ? 1.0 : -1.0;
  double last_outside = t_step;
  bool any = false, outside_at_end = false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t_step || t[i] >= t_end) continue;
    any = true;
    const double error = y[i] - to;
    m.overshoot_pct = std::max(m.overshoot_pct, 100.0 * direction * error / size);
    const bool inside = std::abs(error) <= band * size;
    if (inside && !m.first_entry) m.first_entry = t[i] - t_step;
    if (!inside) last_outside = t[i];
    outside_at_end = !inside;
  }
  if (any && !outside_at_end) m.settling_time = last_outside - t_step;
  return m;
}

}  // namespace tfc::sim
