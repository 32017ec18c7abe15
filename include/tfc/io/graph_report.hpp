#pragma once
/// \file
/// Runs a graph scenario (tfc/io/graph_scenario.hpp) and reports it: the graph's analysis
/// (the Laplacian's spectrum, lambda_2, lambda_max, connectivity, degrees) beside what
/// the run measured. For consensus: the disagreement with the shape, its decay rate
/// measured against the rate the spectrum predicts, and with a delay the growth of the
/// disagreement against the bound pi / (2 lambda_max); for the distance law: the rigidity
/// matrix's rank and the edges' length errors. For both: settling time, peak speed,
/// actuator use (and with a command limit the time at it), each vehicle's peak error
/// against its hops from the leader.

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>

#include "tfc/graph/delay_margin.hpp"
#include "tfc/io/graph_scenario.hpp"
#include "tfc/io/output.hpp"
#include "tfc/io/plot.hpp"
#include "tfc/io/scenario.hpp"
#include "tfc/io/summary.hpp"
#include "tfc/sim/block_system.hpp"

namespace tfc::io {

/// The graph's analysis as summary.json gives it.
inline nlohmann::json graph_json(const Graph& g, const GraphAnalysis& a) {
  nlohmann::json eigenvalues = nlohmann::json::array();
  for (const auto& x : a.eigenvalues)
    eigenvalues.push_back(g.directed() ? nlohmann::json::array({x.real(), x.imag()}) : nlohmann::json(x.real()));
  return {{"vehicles", g.vertices()},        {"edges", g.edges().size()},
          {"directed", g.directed()},        {"connected", a.connected},
          {"components", a.components},      {"degrees", a.degrees},
          {"eigenvalues", eigenvalues},      {"lambda2", a.lambda2},
          {"lambda_max", a.lambda_max},      {"delay_margin_s", a.delay_margin()}};
}

/// Hops from the vehicles that read the leader (none: from vehicle 1) along whom each
/// vehicle reads: how far a disturbance at the leader travels to reach it.
inline std::vector<int> hops_from_leader(const Graph& g, const std::vector<int>& readers) {
  std::vector<int> hops(std::size_t(g.vertices()), -1);
  std::vector<std::vector<int>> heard_by(std::size_t(g.vertices()) + 1);  // j -> those who read j
  for (int i = 1; i <= g.vertices(); ++i)
    for (const auto& r : g.reads(i)) heard_by[std::size_t(r.vehicle)].push_back(i);
  std::deque<int> todo;
  for (const int r : readers.empty() ? std::vector<int>{1} : readers) hops[std::size_t(r - 1)] = 1, todo.push_back(r);
  while (!todo.empty()) {
    const int v = todo.front();
    todo.pop_front();
    for (const int w : heard_by[std::size_t(v)])
      if (hops[std::size_t(w - 1)] < 0) hops[std::size_t(w - 1)] = hops[std::size_t(v - 1)] + 1, todo.push_back(w);
  }
  return hops;
}

/// What a run of a graph formation measured, sample by sample and overall.
struct GraphRunMeasures {
  std::vector<double> t, error;         ///< the disagreement with the shape [m] at every sample
  std::vector<double> vehicle_peak;     ///< each vehicle's peak error [m]
  double peak_speed = 0, peak_command = 0, command_energy = 0;
  double time_at_limit = 0;  ///< the time some vehicle's command is at the limit [s]
};

/// The disagreement: consensus, sqrt(sum_i |p_i - r_i|^2) with r_i = delta_i + the
/// leader's position, or without a leader + the mean of p - delta; the distance law,
/// sqrt(sum over edges of (|p_i - p_j| - d_ij)^2), each vehicle's error its edges' worst.
inline GraphRunMeasures measure_graph_run(const GraphScenario& s, const sim::Recorder& table) {
  const auto& c = s.consensus;
  const int n = s.graph->vertices(), d = c.dimensions;
  const bool second = s.law == GraphScenario::Law::consensus && c.order == ConsensusConfig::Order::second;
  GraphRunMeasures m;
  m.t = table.column("t");
  const std::size_t samples = m.t.size();
  const auto column = [&](const std::string& name, int k) { return table.column(name + "_" + std::to_string(k)); };
  std::vector<std::vector<double>> p, v, u, leader;
  for (int i = 1; i <= n; ++i)
    for (int k = 1; k <= d; ++k) {
      p.push_back(column("uv" + std::to_string(i), k));
      if (second) v.push_back(column("uv" + std::to_string(i), d + k));
      u.push_back(column("u" + std::to_string(i), k));
    }
  if (c.leader)
    for (int k = 1; k <= d; ++k) leader.push_back(column("leader", k));
  const auto place = [&](int i, int k) {
    const Point3& q = c.shape[std::size_t(i)];
    return k == 0 ? q.x : k == 1 ? q.y : q.z;
  };
  m.error.assign(samples, 0.0);
  m.vehicle_peak.assign(std::size_t(n), 0.0);
  std::vector<double> e(static_cast<std::size_t>(n));
  for (std::size_t j = 0; j < samples; ++j) {
    std::fill(e.begin(), e.end(), 0.0);
    bool at_limit = false;
    if (s.law == GraphScenario::Law::distance) {
      double sum = 0;
      for (const auto& edge : s.graph->edges()) {
        double now = 0, target = 0;
        for (int k = 0; k < d; ++k) {
          const double a = p[std::size_t((edge.from - 1) * d + k)][j] - p[std::size_t((edge.to - 1) * d + k)][j];
          const double b = place(edge.from - 1, k) - place(edge.to - 1, k);
          now += a * a, target += b * b;
        }
        const double err = std::abs(std::sqrt(now) - std::sqrt(target));
        sum += err * err;
        e[std::size_t(edge.from - 1)] = std::max(e[std::size_t(edge.from - 1)], err);
        e[std::size_t(edge.to - 1)] = std::max(e[std::size_t(edge.to - 1)], err);
      }
      m.error[j] = std::sqrt(sum);
    } else {
      double sum = 0;
      for (int k = 0; k < d; ++k) {
        double centre = 0;  // where the shape's origin is: the leader, or the vehicles' mean
        if (c.leader) {
          centre = leader[std::size_t(k)][j];
        } else {
          for (int i = 0; i < n; ++i) centre += p[std::size_t(i * d + k)][j] - place(i, k);
          centre /= n;
        }
        for (int i = 0; i < n; ++i) {
          const double x = p[std::size_t(i * d + k)][j] - place(i, k) - centre;
          e[std::size_t(i)] += x * x;
          sum += x * x;
        }
      }
      m.error[j] = std::sqrt(sum);
      for (auto& x : e) x = std::sqrt(x);
    }
    for (int i = 0; i < n; ++i) {
      m.vehicle_peak[std::size_t(i)] = std::max(m.vehicle_peak[std::size_t(i)], e[std::size_t(i)]);
      double speed = 0, command = 0;
      for (int k = 0; k < d; ++k) {
        const double uk = u[std::size_t(i * d + k)][j], vk = second ? v[std::size_t(i * d + k)][j] : uk;
        speed += vk * vk, command += uk * uk;
      }
      m.peak_speed = std::max(m.peak_speed, std::sqrt(speed));
      m.peak_command = std::max(m.peak_command, std::sqrt(command));
      at_limit = at_limit || std::sqrt(command) >= c.command_limit * (1 - 1e-9);
      if (j > 0) {  // the trapezoid rule on sum_i |u_i|^2
        double before = 0;
        for (int k = 0; k < d; ++k) before += u[std::size_t(i * d + k)][j - 1] * u[std::size_t(i * d + k)][j - 1];
        m.command_energy += 0.5 * (command + before) * (m.t[j] - m.t[j - 1]);
      }
    }
    if (at_limit && j + 1 < samples) m.time_at_limit += m.t[j + 1] - m.t[j];
  }
  return m;
}

/// The decay rate of the disagreement, measured: the least-squares slope of ln e over
/// [t1, t2], t1 past the faster modes (7 time constants of the gap between the slowest
/// rate and the next more than 2 % above it, or one of the slowest where there is none;
/// at most half the run),
/// t2 the last sample above 1e-8 of the peak (clear of the positions' rounding, some
/// 1e-13 of their size, accumulated over the run). Null where the
/// disagreement has not decayed a thousandfold by the end (a steady error: a leader some
/// do not hear; a run too short) or the window is shorter than a time constant.
struct MeasuredRate {
  std::optional<double> rate;
  double from = 0, to = 0;
};
inline MeasuredRate measure_rate(const GraphRunMeasures& m, const std::vector<double>& rates) {
  MeasuredRate r;
  if (rates.empty() || m.t.size() < 3 || !(rates.front() > 0)) return r;
  const double slow = rates.front(), peak = *std::max_element(m.error.begin(), m.error.end());
  double next = 0;
  for (const double x : rates)
    if (x > slow * 1.02) {  // modes within 2 % of the slowest decay as one, within 2 % of it
      next = x;
      break;
    }
  r.from = std::min(next > 0 ? 7 / (next - slow) : 1 / slow, m.t.back() / 2);
  if (!(peak > 0) || m.error.back() > 1e-3 * peak) return r;  // not decayed a thousandfold: a steady error
  std::size_t j2 = m.t.size() - 1;
  while (j2 > 0 && m.error[j2] <= 1e-8 * peak) --j2;
  r.to = m.t[j2];
  if (r.to - r.from < 1 / slow) return r;
  double n = 0, st = 0, se = 0, stt = 0, ste = 0;
  for (std::size_t j = 0; j <= j2; ++j) {
    if (m.t[j] < r.from) continue;
    const double y = std::log(m.error[j]);
    n += 1, st += m.t[j], se += y, stt += m.t[j] * m.t[j], ste += m.t[j] * y;
  }
  r.rate = -(n * ste - st * se) / (n * stt - st * st);
  return r;
}

/// The metrics of a graph run (summary.json's "metrics") from what it measured.
inline nlohmann::json graph_metrics(const GraphScenario& s, const GraphRunMeasures& m) {
  const auto& c = s.consensus;
  const double peak = *std::max_element(m.error.begin(), m.error.end());
  nlohmann::json settling = nullptr;  // the first time after which e stays below 2 % of its peak
  if (m.error.back() <= 0.02 * peak) {
    std::size_t j = m.error.size() - 1;
    while (j > 0 && m.error[j - 1] <= 0.02 * peak) --j;
    settling = m.t[j];
  }
  const auto hops = hops_from_leader(*s.graph, c.leader ? c.leader->readers : std::vector<int>{});
  nlohmann::json by_vehicle = nlohmann::json::array();
  for (int i = 0; i < s.graph->vertices(); ++i)
    by_vehicle.push_back({{"vehicle", i + 1}, {"hops_from_leader", hops[std::size_t(i)]}, {"peak_error_m", m.vehicle_peak[std::size_t(i)]}});
  nlohmann::json metrics{{"graph", graph_json(*s.graph, s.analysis)},
                         {"law", s.law == GraphScenario::Law::distance ? "distance"
                                 : c.order == ConsensusConfig::Order::first ? "consensus, first order"
                                                                            : "consensus, second order"},
                         {"initial_disagreement_m", m.error.front()},
                         {"peak_disagreement_m", peak},
                         {"final_disagreement_m", m.error.back()},
                         {"settling_time_s", settling},
                         {"peak_speed_m_s", m.peak_speed},
                         {"peak_command", m.peak_command},
                         {"command_energy", m.command_energy},
                         {"vehicles", by_vehicle}};
  if (s.law == GraphScenario::Law::distance) {
    metrics["rigidity"] = {{"rank", s.rigidity->rank}, {"needed", s.rigidity->needed}, {"rigid", s.rigidity->rigid}};
    return metrics;
  }
  const auto rates = mode_rates(disagreement_modes(*s.graph, s.analysis, c), c);
  nlohmann::json consensus{{"predicted_rate_1_s", rates.empty() ? nlohmann::json(nullptr) : nlohmann::json(rates.front())}};
  if (std::isfinite(c.command_limit)) {  // the spectrum's rate is the unbounded law's
    consensus["command_limit"] = c.command_limit;
    consensus["time_at_limit_s"] = m.time_at_limit;
  }
  if (c.delay > 0) {
    // The bound is the first-order law's; the growth: the peak of e in the run's last fifth
    // against its peak in the second fifth (> 1: growing).
    const std::size_t k = m.error.size();
    const auto peak_in = [&](std::size_t a, std::size_t b) { return *std::max_element(m.error.begin() + long(a), m.error.begin() + long(b)); };
    const double growth = k >= 5 ? peak_in(4 * k / 5, k) / std::max(peak_in(k / 5, 2 * k / 5), 1e-300) : 0.0;
    // The bound holds where the delay is on the vehicles' own states too; on the others'
    // alone, first-order consensus over an undirected graph holds at any delay.
    // With a leader and the delay on the others alone, the margin of tfc/graph/delay_margin.hpp
    // (either order; none: no delay breaks it).
    const bool first = c.order == ConsensusConfig::Order::first;
    consensus["delay_s"] = c.delay;
    consensus["delay_own_states"] = c.delay_own_states;
    if (!c.delay_own_states && c.leader) {
      const double margin = neighbour_delay_margin(*s.graph, c);
      consensus["delay_margin_s"] = finite_or_null(margin);
      consensus["stable_by_the_bound"] = c.delay < margin;
    } else {
      consensus["delay_margin_s"] = first && c.delay_own_states ? nlohmann::json(s.analysis.delay_margin()) : nlohmann::json(nullptr);
      consensus["stable_by_the_bound"] = !first ? nlohmann::json(nullptr)
                                         : c.delay_own_states ? nlohmann::json(c.delay < s.analysis.delay_margin())
                                         : !s.graph->directed() ? nlohmann::json(true) : nlohmann::json(nullptr);
    }
    consensus["growth"] = growth;
    consensus["predicted_rate_1_s"] = nullptr;  // the spectrum's rate is the undelayed law's
  } else {
    const auto measured = measure_rate(m, rates);
    consensus["measured_rate_1_s"] = optional_number(measured.rate);
    consensus["measured_over_s"] = {measured.from, measured.to};
    if (measured.rate && !rates.empty()) consensus["rate_error_pct"] = 100 * (*measured.rate - rates.front()) / rates.front();
  }
  metrics["consensus"] = consensus;
  return metrics;
}

/// Runs a scenario of this kind into `dir` (run_scenario dispatches here): the diagram on
/// the scenario's engine (automatic: the exact one for consensus, which is linear).
inline nlohmann::json run_kind(const Scenario& scenario, const GraphScenario& kind, const std::filesystem::path& dir, bool plot) {
  sim::BlockSystem system(kind.law == GraphScenario::Law::distance ? distance_diagram(*kind.graph, kind.distance())
                                                                   : consensus_diagram(*kind.graph, kind.consensus));
  std::optional<GraphRunMeasures> measured;  // taken once, for the metrics and then the figures
  const auto metrics = [&](const sim::SimulationResult& r) {
    measured = measure_graph_run(kind, r.table);
    return graph_metrics(kind, *measured);
  };
  const auto draw = [&](const sim::Recorder& table, OutputSet& out) {
    const int shown = std::min(kind.graph->vertices(), 20);
    std::vector<std::pair<std::string, std::string>> xy;
    std::vector<std::string> titles;
    if (kind.consensus.leader) xy.emplace_back("leader_1", "leader_2"), titles.push_back("leader");
    for (int i = 1; i <= shown; ++i)
      xy.emplace_back("uv" + std::to_string(i) + "_1", "uv" + std::to_string(i) + "_2"), titles.push_back("UV" + std::to_string(i));
    plot_trajectories(table, xy, titles, {}, scenario.name, out.stage("trajectories.png"));
    std::vector<double> e;
    for (const double x : measured->error) e.push_back(std::max(x, 1e-16));
    plot_series(measured->t, {{"disagreement with the shape", e}}, {}, "t [s]", "disagreement [m]", true, scenario.name,
                out.stage("disagreement.png"));
  };
  return simulate_and_write(scenario, system, dir, plot, metrics, draw);
}

}  // namespace tfc::io
