#pragma once
/// \file
/// The metrics of a formation run, taken sample by sample (SimulationOptions::on_sample),
/// so that a run of 10 000 vehicles need not keep its samples. Per link and per setpoint
/// change: the first entry into the 2 % band ("reaches"), settling time, overshoot and
/// peak speed; the formation error while the disturbance acts, measured in the last 25 s of
/// each setpoint window where setpoint and stair are constant (SPEC section 4); the force's
/// total variation and energy. Over the links: the largest value and the RMS of each.

#include <nlohmann/json.hpp>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "tfc/formation/formation.hpp"
#include "tfc/io/part_readers.hpp"
#include "tfc/io/summary.hpp"
#include "tfc/sim/metrics.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc::io {

/// Seconds at the end of each setpoint window over which the disturbance error is measured.
constexpr double disturbance_window_s = 25;

/// One setpoint of the run: from t0 to t1, the links asked to go from `from` to `to` [m].
struct SetpointWindow {
  double t0, t1, from, to;
  /// Whether t lies in the window's last disturbance_window_s, where the step has settled.
  bool settled(double t) const { return t >= t1 - disturbance_window_s && t < t1; }
};
inline std::vector<SetpointWindow> setpoint_windows(const FormationConfig& c, double t_end) {
  std::vector<SetpointWindow> windows;
  const auto& times = c.setpoints->times();
  const auto& values = c.setpoints->values();
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (times[k] >= t_end) break;
    windows.push_back({times[k], k + 1 < times.size() ? times[k + 1] : t_end,
                       k == 0 ? c.initial_distance : values[k - 1], values[k]});
  }
  return windows;
}

class FormationMetrics {
 public:
  /// `columns`: the names of a sample row ("t", then the formation's outputs).
  FormationMetrics(const Formation& formation, const std::vector<std::string>& columns, double t_end)
      : formation_(formation) {
    const sim::Recorder index(columns);  // its name lookup
    windows_ = setpoint_windows(formation.config(), t_end);
    for (int j = 1; j <= formation.links(); ++j) {
      const std::string p = "link" + std::to_string(j);
      Link link{index.column_index(p + "_d_m"), index.column_index(p + "_speed_m_s"),
                index.column_index(p + "_active"), index.column_index(p + "_force_n"), {}, {}};
      for (const auto& w : windows_) link.steps.emplace_back(w.t0, w.t1, w.from, w.to);
      link.peak.assign(windows_.size(), 0.0);
      links_.push_back(std::move(link));
    }
  }

  /// One sample row.
  void add(const double* row) {
    const double t = row[0];
    std::size_t k = 0;
    while (k < windows_.size() && !(t >= windows_[k].t0 && t < windows_[k].t1)) ++k;
    for (auto& l : links_) {
      const double d = row[l.d], force = row[l.force];
      if (k < windows_.size()) {
        const Window& w = windows_[k];
        l.steps[k].add(t, d);
        if (row[l.active] != 0) {
          l.peak[k] = std::max(l.peak[k], std::abs(row[l.speed]));
          if (t >= w.t1 - disturbance_window_s) {
            const double e = w.to - d;
            l.sum2 += e * e;
            l.max_error = std::max(l.max_error, std::abs(e));
            ++l.samples;
          }
        }
      }
      // Force activity from the samples (a relay's filtered ripple between samples is not seen).
      if (samples_ > 0) {
        l.variation += std::abs(force - l.last_force);
        l.energy += 0.5 * (force * force + l.last_force * l.last_force) * (t - last_t_);
      }
      l.last_force = force;
    }
    if (samples_ == 0) first_t_ = t;
    last_t_ = t;
    ++samples_;
  }

  nlohmann::json json(const sim::SimulationStats& stats, double t_end,
                      OutputOptions::LinkMetrics detail = OutputOptions::LinkMetrics::automatic) const {
    nlohmann::json m;
    const bool each = detail == OutputOptions::LinkMetrics::per_link ||
                      (detail == OutputOptions::LinkMetrics::automatic &&
                       int(links_.size()) <= OutputOptions::automatic_link_limit);
    if (each) {
      nlohmann::json links = nlohmann::json::array();
      for (std::size_t j = 0; j < links_.size(); ++j) links.push_back(link_json(j));
      m["links"] = std::move(links);
    }
    m["links_aggregate"] = aggregate();
    double worst_rms = 0;
    for (const auto& l : links_) worst_rms = std::max(worst_rms, rms(l));
    m["disturbance_error_rms_worst_m"] = worst_rms;
    m["relay_switches"] = stats.switches;  // only a relay switches
    m["waypoints_reached"] = formation_.waypoint_times().size();
    if (formation_.link_design()) {
      const auto& K = formation_.link_design()->K;
      m["link_lqr_gain"] = {K(0), K(1), K(2)};
    }
    m["relay_switches_per_s"] = double(stats.switches) / (t_end - first_t_);
    return m;
  }

 private:
  using Window = SetpointWindow;
  struct Link {
    std::size_t d, speed, active, force;
    std::vector<sim::StepTracker> steps;
    std::vector<double> peak;
    double sum2 = 0, max_error = 0;
    std::size_t samples = 0;
    double variation = 0, energy = 0, last_force = 0;
  };
  static double rms(const Link& l) { return l.samples ? std::sqrt(l.sum2 / double(l.samples)) : 0.0; }

  nlohmann::json link_json(std::size_t j) const {
    const Link& l = links_[j];
    nlohmann::json changes = nlohmann::json::array();
    for (std::size_t k = 0; k < windows_.size(); ++k) {
      const auto m = l.steps[k].result();
      changes.push_back({{"t_s", windows_[k].t0},
                         {"from_m", windows_[k].from},
                         {"to_m", windows_[k].to},
                         {"reached_s", optional_number(m.first_entry)},
                         {"settling_time_s", optional_number(m.settling_time)},
                         {"overshoot_pct", m.overshoot_pct},
                         {"peak_speed_m_s", l.peak[k]}});
    }
    return {{"link", j + 1},
            {"setpoint_changes", changes},
            {"disturbance_error_rms_m", rms(l)},
            {"disturbance_error_max_m", l.max_error},
            {"force_total_variation_n", l.variation},
            {"force_energy_n2_s", l.energy}};
  }

  /// The largest value and the RMS over the links of value(link j); `missing` counts the
  /// links without one (a step not settled in its window). From the records, not from
  /// each link's JSON: 10 000 links cost no document of their own.
  template <typename Value>
  nlohmann::json over_links(const Value& value) const {
    double largest = 0, sum2 = 0;
    long count = 0, missing = 0;
    for (std::size_t j = 0; j < links_.size(); ++j) {
      const std::optional<double> v = value(j);
      if (!v) {
        ++missing;
        continue;
      }
      largest = count ? std::max(largest, *v) : *v;
      sum2 += *v * *v;
      ++count;
    }
    nlohmann::json out{{"max", count ? nlohmann::json(largest) : nlohmann::json(nullptr)},
                       {"rms", count ? nlohmann::json(std::sqrt(sum2 / double(count))) : nlohmann::json(nullptr)}};
    if (missing) out["missing"] = missing;
    return out;
  }
  nlohmann::json aggregate() const {
    nlohmann::json a{{"count", links_.size()}};
    const auto each = [&](auto field) { return over_links([&](std::size_t j) { return std::optional<double>(field(links_[j])); }); };
    a["disturbance_error_rms_m"] = each([](const Link& l) { return rms(l); });
    a["disturbance_error_max_m"] = each([](const Link& l) { return l.max_error; });
    a["force_total_variation_n"] = each([](const Link& l) { return l.variation; });
    a["force_energy_n2_s"] = each([](const Link& l) { return l.energy; });
    nlohmann::json changes = nlohmann::json::array();
    std::vector<sim::StepMetrics> step(links_.size());
    for (std::size_t k = 0; k < windows_.size(); ++k) {
      for (std::size_t j = 0; j < links_.size(); ++j) step[j] = links_[j].steps[k].result();
      nlohmann::json c{{"t_s", windows_[k].t0}, {"from_m", windows_[k].from}, {"to_m", windows_[k].to}};
      c["reached_s"] = over_links([&](std::size_t j) { return step[j].first_entry; });
      c["settling_time_s"] = over_links([&](std::size_t j) { return step[j].settling_time; });
      c["overshoot_pct"] = over_links([&](std::size_t j) { return std::optional<double>(step[j].overshoot_pct); });
      c["peak_speed_m_s"] = over_links([&](std::size_t j) { return std::optional<double>(links_[j].peak[k]); });
      changes.push_back(c);
    }
    a["setpoint_changes"] = changes;
    return a;
  }

  const Formation& formation_;
  std::vector<Window> windows_;
  std::vector<Link> links_;
  std::size_t samples_ = 0;
  double first_t_ = 0, last_t_ = 0;
};

/// The metrics of a run whose samples were kept (result.table).
inline nlohmann::json formation_metrics(const Formation& formation, const sim::SimulationResult& result, double t_end,
                                        OutputOptions::LinkMetrics detail = OutputOptions::LinkMetrics::automatic) {
  FormationMetrics metrics(formation, result.table.columns(), t_end);
  for (std::size_t r = 0; r < result.table.rows(); ++r) metrics.add(result.table.row(r));
  return metrics.json(result.stats, t_end, detail);
}

}  // namespace tfc::io
