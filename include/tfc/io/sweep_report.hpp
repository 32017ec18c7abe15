#pragma once
/// \file
/// A [sweep] scenario's run (docs/scenarios.md): the scenario once per value of one key,
/// each run into DIR/run<k> as a run of its own; DIR/summary.json holds the key, the
/// values and every run's metrics, and the solver's counts summed. A network's sweep also
/// draws DIR/sweep.png: each run's peak link error, against the value, with the latency at
/// which the nominal delay reaches the link loop's delay margin marked.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "tfc/io/output.hpp"
#include "tfc/io/plot.hpp"
#include "tfc/io/scenario.hpp"
#include "tfc/io/summary.hpp"

namespace tfc::io {

namespace detail {
inline void add_counts(nlohmann::json& total, const nlohmann::json& counts) {
  for (const auto& [key, v] : counts.items()) {
    if (v.is_number_integer())
      total[key] = total.value(key, std::int64_t(0)) + v.get<std::int64_t>();
    else if (v.is_number())
      total[key] = total.value(key, 0.0) + v.get<double>();
  }
}

/// The network sweep's figure: peak link error per run, the margin's latency marked.
inline void draw_network_sweep(const Scenario& scenario, const nlohmann::json& runs, const std::filesystem::path& png) {
  std::vector<double> x, peak;
  std::vector<std::pair<double, std::string>> marks;
  for (const auto& r : runs) {
    const auto& n = r["metrics"]["network"];
    x.push_back(r["value"].get<double>());
    peak.push_back(std::max(n["peak_link_error_m"].get<double>(), 1e-9));
  }
  const auto& first = runs.front()["metrics"]["network"];
  const auto& dm = first["link_margins"];
  if (scenario.sweep_key == "network.latency_s" && dm.is_object() && dm["delay_margin_s"].is_number() &&
      first["architecture"] != "relay")  // one hop: latency + T = the margin
    marks.emplace_back(dm["delay_margin_s"].get<double>() - first["period_s"].get<double>(), "delay margin - T");
  plot_series(x, {{"peak |d - filtered setpoint| [m]", peak}}, marks, scenario.sweep_key, "peak link error [m]", true,
              scenario.name + ": peak link error against " + scenario.sweep_key, png);
}
}  // namespace detail

/// Runs the sweep of `scenario` (sweep_runs not empty) into `dir`, each run by
/// run_one(run, folder).
template <typename RunOne>
nlohmann::json run_sweep(const Scenario& scenario, const std::filesystem::path& dir, bool plot, RunOne run_one) {
  OutputSet out(dir);
  const auto warnings = figures_possible(plot);
  nlohmann::json runs = nlohmann::json::array(), solver = nlohmann::json::object(), engine, reason;
  for (std::size_t k = 0; k < scenario.sweep_runs.size(); ++k) {
    const std::string folder = "run" + std::to_string(k + 1);
    const auto summary = run_one(scenario.sweep_runs[k], out.stage(folder));
    runs.push_back({{"value", scenario.sweep_values[k]}, {"folder", folder}, {"metrics", summary["metrics"]}});
    detail::add_counts(solver, summary["solver"]);
    if (k == 0) engine = summary["engine"], reason = summary["engine_reason"];  // every run's: one model
  }
  nlohmann::json summary = {{"scenario", scenario.name},
                            {"description", scenario.description},
                            {"kind", scenario.kind},
                            {"parameters", scenario.parameters},
                            {"engine", engine},
                            {"engine_reason", reason},
                            {"metrics", {{"sweep", {{"key", scenario.sweep_key}, {"runs", runs}}}}},
                            {"solver", solver}};
  if (!warnings.empty()) summary["warnings"] = warnings;
  write_summary(summary, out);
  if (plot && runs.front()["metrics"].contains("network")) detail::draw_network_sweep(scenario, runs, out.stage("sweep.png"));
  out.commit();
  return summary;
}

}  // namespace tfc::io
