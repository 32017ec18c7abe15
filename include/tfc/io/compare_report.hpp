#pragma once
/// \file
/// Runs a compare scenario (tfc/io/compare_scenario.hpp): at every count m and in every
/// case, the tensegrity chain (tfc::Formation) and the consensus formation
/// (tfc::chain_consensus_diagram) on the same task, both measured by one CompareMeter:
/// each follower's error against its place in the chain's shape about UV1
/// (q_1 + l R(psi) c_i, l the filtered setpoint), so that the errors of both grow or not
/// along the chain the same way. Writes compare.csv (a row per design, count and case),
/// summary.json and the figures.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tfc/formation/run_by_parts.hpp"
#include "tfc/graph/delay_margin.hpp"
#include "tfc/io/compare_scenario.hpp"
#include "tfc/io/network_metrics.hpp"
#include "tfc/io/output.hpp"
#include "tfc/io/plot.hpp"
#include "tfc/io/scenario.hpp"
#include "tfc/io/summary.hpp"
#include "tfc/sim/engine.hpp"
#include "tfc/sim/parallel_for.hpp"

namespace tfc::io {

/// One sample of a run, whichever design: UV1's position and heading, and per follower
/// (index 0 for UV2) its position, its link's rate (d/dt |q_i - q_parent|) and its force.
struct CompareSample {
  double t = 0, x1 = 0, y1 = 0, psi = 0;
  std::vector<double> x, y, speed, force;
};

/// What a run over [0, t_end] measured (docs/graphs.md gives the definitions). Errors are
/// taken only while every vehicle is in the formation (the chain closes up over a lost
/// vehicle, the graph keeps its place open: their shapes then differ by design).
class CompareMeter {
 public:
  CompareMeter(const FormationConfig& f, double t_end)
      : f_(f), t_end_(t_end), places_(chain_places(f)), peak_(std::size_t(f.vehicles - 1), 0.0), steady_(peak_),
        l_(f.initial_distance) {
    divergence_ = f.network ? f.network->divergence : 100.0;
    moved_.assign(peak_.size(), 0);
    for (const auto& e : f.events) last_event_ = std::max(last_event_, e.t), moved_[std::size_t(e.vehicle - 2)] = 1;
    windows_.push_back(Window{0.0, 0, -1, true});
    for (double tc = f.setpoints->next_change(0.0); std::isfinite(tc); tc = f.setpoints->next_change(tc))
      windows_.push_back(Window{tc, 0, -1, true});
  }

  void add(const CompareSample& s) {
    advance_spacing(s.t);
    const double cs = std::cos(s.psi), sn = std::sin(s.psi), band = 0.02 * f_.setpoints->value(s.t);
    const bool whole = !anyone_lost(s.t);
    // The window of the setpoint now: settled when the worst error is back within 2 % of the
    // setpoint after its peak (as "reached" reads in chapter 4); its quiet end, the last 25 s.
    const auto at = std::upper_bound(windows_.begin(), windows_.end(), s.t, [](double t, const Window& x) { return t < x.start; });
    Window& w = *std::prev(at);
    const bool quiet = s.t >= (at == windows_.end() ? t_end_ : at->start) - 25;
    double worst = 0, energy = 0;
    bool back = s.t >= last_event_;  // every vehicle that failed or re-joined, at its place
    for (std::size_t i = 0; i < peak_.size(); ++i) {
      if (lost(int(i) + 2, s.t)) {
        back = back && !moved_[i];
        continue;
      }
      const Point3& c = places_[i + 1];
      const double ex = s.x[i] - s.x1 - l_ * (cs * c.x - sn * c.y), ey = s.y[i] - s.y1 - l_ * (sn * c.x + cs * c.y);
      const double e = std::hypot(ex, ey);
      worst = std::max(worst, e);
      back = back && (!moved_[i] || e <= band);
      if (whole) peak_[i] = std::max(peak_[i], e);
      if (whole && quiet) steady_[i] = std::max(steady_[i], e);
      peak_speed_ = std::max(peak_speed_, std::abs(s.speed[i]));
      peak_force_ = std::max(peak_force_, std::abs(s.force[i]));
      energy += s.force[i] * s.force[i];
    }
    if (t_.size() > 0) force_energy_ += 0.5 * (energy + energy_before_) * (s.t - t_.back());
    energy_before_ = energy;
    t_.push_back(s.t);
    worst_.push_back(worst);
    w.whole = w.whole && whole;
    if (worst > w.peak) w.peak = worst, w.settled = -1;  // back within the band after the peak
    if (w.settled < 0 && worst <= band) w.settled = s.t;
    if (!f_.events.empty() && recovered_ < 0 && back) recovered_ = s.t;
  }

  nlohmann::json json() const {
    double settling = 0;
    bool settles = true;
    for (const Window& w : windows_) {
      if (!w.whole || w.start >= t_end_) continue;  // someone lost in it: recovery says
      if (w.settled < 0) settles = false;
      else settling = std::max(settling, w.settled - w.start);
    }
    const double peak = *std::max_element(peak_.begin(), peak_.end()), steady = *std::max_element(steady_.begin(), steady_.end());
    // Diverged: the worst error over the run's last 25 s past the network's divergence bound
    // (100 m without one), or not finite; a large error that passes is a transient.
    bool diverged = false;
    for (std::size_t k = t_.size(); k-- > 0 && t_[k] >= t_end_ - 25;)
      diverged = diverged || !(worst_[k] <= divergence_);
    nlohmann::json j{{"settling_time_s", settles ? nlohmann::json(settling) : nlohmann::json(nullptr)},
                     {"peak_error_m", peak},
                     {"steady_error_m", steady},
                     {"peak_link_speed_m_s", peak_speed_},
                     {"peak_force_n", peak_force_},
                     {"force_energy_n2_s", force_energy_},
                     {"diverged", diverged},
                     {"peak_error_by_vehicle_m", peak_},
                     {"steady_error_by_vehicle_m", steady_}};
    if (!f_.events.empty())
      j["recovered_s"] = recovered_ >= 0 ? nlohmann::json(recovered_ - last_event_) : nlohmann::json(nullptr);
    j["settles"] = settles;
    j["survives"] = !diverged && (f_.events.empty() || recovered_ >= 0);
    return j;
  }
  const std::vector<double>& times() const { return t_; }
  const std::vector<double>& worst_errors() const { return worst_; }

 private:
  struct Window {
    double start;
    double peak = 0;      ///< the worst error in it so far
    double settled = -1;  ///< when the worst error came back within the band after its peak (-1: not yet)
    bool whole = true;    ///< nobody lost in it
  };
  /// The filtered setpoint at t, exactly: l' = (setpoint - l) / tau, the setpoint a step sequence.
  void advance_spacing(double t) {
    const double tau = f_.setpoint_time_constant;
    while (t_spacing_ < t) {
      const double next = std::min(t, f_.setpoints->next_change(t_spacing_)), sp = f_.setpoints->value(t_spacing_);
      l_ = sp + (l_ - sp) * std::exp(-(next - t_spacing_) / tau);
      t_spacing_ = next;
    }
  }
  bool lost(int vehicle, double t) const {
    bool out = false;
    double at = -1;
    for (const auto& e : f_.events)
      if (e.vehicle == vehicle && e.t <= t && e.t >= at) out = !e.rejoin, at = e.t;
    return out;
  }
  bool anyone_lost(double t) const {
    for (int i = 2; i <= f_.vehicles; ++i)
      if (lost(i, t)) return true;
    return false;
  }

  const FormationConfig& f_;
  double t_end_;
  std::vector<Point3> places_;
  std::vector<double> peak_, steady_;  ///< each follower's peak error, and its peak in the quiet ends
  std::vector<char> moved_;            ///< the followers an event acts on
  std::vector<Window> windows_;
  double l_, t_spacing_ = 0;
  double divergence_ = 100, last_event_ = 0, recovered_ = -1;
  double peak_speed_ = 0, peak_force_ = 0, force_energy_ = 0, energy_before_ = 0;
  std::vector<double> t_, worst_;
};

namespace detail {
/// Where each name is among the columns ("t" first, then the outputs).
inline std::size_t column_of(const std::vector<std::string>& outputs, const std::string& name) {
  const auto it = std::find(outputs.begin(), outputs.end(), name);
  if (it == outputs.end()) throw SolverError(ErrorCode::invalid_argument, "compare: no output " + name);
  return std::size_t(it - outputs.begin()) + 1;
}

/// Runs `system` with the scenario's options, each sample read by `read` into the meter.
/// With a network the integrator is the explicit one (sim::Method::rk45): every clock tick
/// restarts it, which a one-step method does for free, and nothing is stiff over a tick.
template <typename Run, typename Read>
double run_measured(const Scenario& scenario, const FormationConfig& task, Run run, CompareMeter& meter, Read read) {
  sim::SimulationOptions options = scenario.simulation;
  options.keep_table = false;
  if (task.network) options.solver.method = sim::Method::rk45;
  CompareSample sample;
  options.on_sample = [&](const double* row, std::size_t) {
    read(row, sample);
    meter.add(sample);
  };
  const auto start = std::chrono::steady_clock::now();
  run(options);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The tensegrity chain's run.
inline double run_tensegrity(const Scenario& scenario, const FormationConfig& f, CompareMeter& meter, nlohmann::json& design) {
  Formation formation(f);
  const auto names = formation.output_names();
  const int n = f.vehicles - 1;
  std::vector<std::size_t> x, y, speed, force;
  for (int i = 2; i <= f.vehicles; ++i) {
    const std::string uv = "uv" + std::to_string(i), link = "link" + std::to_string(i - 1);
    x.push_back(column_of(names, uv + "_x_m")), y.push_back(column_of(names, uv + "_y_m"));
    speed.push_back(column_of(names, link + "_speed_m_s")), force.push_back(column_of(names, link + "_force_n"));
  }
  const std::size_t x1 = column_of(names, "uv1_x_m"), y1 = column_of(names, "uv1_y_m"), psi = column_of(names, "psi_deg");
  design = {{"breaking_delay_s", link_margins_json(formation)["delay_margin_s"]}};
  return run_measured(
      scenario, f, [&](const sim::SimulationOptions& o) { return simulate_formation(formation, o); }, meter,
      [&](const double* row, CompareSample& s) {
        s.t = row[0], s.x1 = row[x1], s.y1 = row[y1], s.psi = deg2rad(row[psi]);
        s.x.resize(std::size_t(n)), s.y.resize(std::size_t(n)), s.speed.resize(std::size_t(n)), s.force.resize(std::size_t(n));
        for (std::size_t i = 0; i < std::size_t(n); ++i)
          s.x[i] = row[x[i]], s.y[i] = row[y[i]], s.speed[i] = row[speed[i]], s.force[i] = row[force[i]];
      });
}

/// The consensus formation's run; its link rates are d/dt |q_i - q_(i-1)| from the states.
inline double run_consensus(const Scenario& scenario, const ChainConsensusConfig& c, const Graph& g, CompareMeter& meter) {
  sim::BlockSystem system(chain_consensus_diagram(c, g));
  const auto names = system.output_names();
  const int m = c.formation.vehicles;
  std::vector<std::size_t> state, force;  // uv<i>_1 (p, v follow) and u<i>_1
  for (int i = 2; i <= m; ++i)
    state.push_back(column_of(names, "uv" + std::to_string(i) + "_1")), force.push_back(column_of(names, "u" + std::to_string(i) + "_1"));
  const std::size_t pose = column_of(names, "uv1_1");  // position 1..3, velocity 4..6, heading 7
  return run_measured(
      scenario, c.formation, [&](const sim::SimulationOptions& o) { return sim::simulate_on_engine(system, o); }, meter,
      [&](const double* row, CompareSample& s) {
        s.t = row[0], s.x1 = row[pose], s.y1 = row[pose + 1], s.psi = row[pose + 6];
        const std::size_t n = std::size_t(m - 1);
        s.x.resize(n), s.y.resize(n), s.speed.resize(n), s.force.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          const double* q = row + state[i];
          const double* parent = i == 0 ? row + pose : row + state[i - 1];
          const double vpx = i == 0 ? parent[3] : parent[2], vpy = i == 0 ? parent[4] : parent[3];
          const double dx = q[0] - parent[0], dy = q[1] - parent[1], d = std::hypot(dx, dy);
          s.x[i] = q[0], s.y[i] = q[1];
          s.speed[i] = d > 0 ? (dx * (q[2] - vpx) + dy * (q[3] - vpy)) / d : std::hypot(q[2] - vpx, q[3] - vpy);
          s.force[i] = std::hypot(row[force[i]], row[force[i] + 1]);
        }
      });
}

/// Whether every follower but `gone` still reaches UV1 along the graph's edges: without
/// gone's edges the graph has two components, gone alone and the rest (Graph::analyse's).
inline bool reaches_leader_without(const Graph& g, int gone) {
  std::vector<GraphEdge> kept;
  for (const auto& e : g.edges())
    if (e.from != gone && e.to != gone) kept.push_back(e);
  return Graph(g.vertices(), std::move(kept), g.directed()).analyse(false).components.size() == 2;
}

/// The consensus graph's part of the summary: its size, the grounded Laplacian's slowest
/// mode rate (tfc::mode_rates), the delay that breaks it, the losses it holds through.
inline nlohmann::json consensus_design_json(const ChainConsensusConfig& c, const Graph& g) {
  const int m = g.vertices();
  const Eigen::MatrixXd M = g.laplacian().bottomRightCorner(m - 1, m - 1);  // grounded by UV1's edges
  constexpr auto second = ConsensusConfig::Order::second;
  const Eigen::VectorXcd mu = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  const auto rates = mode_rates({mu.data(), mu.data() + mu.size()}, second, c.kp, c.kd);
  int readers = 0;
  for (int i = 2; i <= m; ++i)
    for (const auto& r : g.reads(i)) readers += r.vehicle == 1;
  nlohmann::json holds = nlohmann::json::array();
  for (const auto& e : c.formation.events)
    if (!e.rejoin) holds.push_back({{"vehicle", e.vehicle}, {"all_reach_uv1", reaches_leader_without(g, e.vehicle)}});
  return {{"edges", g.edges().size()},
          {"uv1_readers", readers},
          {"slowest_rate_1_s", rates.front()},
          {"breaking_delay_s", finite_or_null(neighbour_delay_margin(M, second, c.kp, c.kd))},
          {"losses", holds}};
}
}  // namespace detail

/// Runs a scenario of this kind into `dir` (run_scenario dispatches here).
inline nlohmann::json run_kind(const Scenario& scenario, const CompareScenario& kind, const std::filesystem::path& dir, bool plot) {
  OutputSet out(dir);
  const auto warnings = figures_possible(plot);
  // Every run is independent: they go to the cores from a queue, the network's (the longest:
  // every clock tick is an event) and the larger counts first.
  struct Run {
    std::size_t count;  ///< index into kind.vehicles
    std::string name;   ///< the case
    bool chain;         ///< the tensegrity chain, or the graph
    FormationConfig task;
    std::optional<CompareMeter> meter;
    nlohmann::json design;  ///< the chain's delay margin
    double wall_s = 0;
  };
  std::vector<Run> jobs;
  std::vector<Graph> graphs;
  for (std::size_t j = 0; j < kind.vehicles.size(); ++j) {
    ChainConsensusConfig c = kind.consensus;
    c.formation = kind.formations[j];
    graphs.push_back(chain_consensus_graph(c));
    for (const auto& name : kind.cases)
      for (const bool chain : {true, false}) jobs.push_back({j, name, chain, kind.task(j, name), std::nullopt, nullptr, 0});
  }
  std::vector<std::size_t> order(jobs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto cost = [&](const Run& r) { return std::pair{r.task.network.has_value(), r.task.vehicles}; };
    return cost(jobs[a]) > cost(jobs[b]);
  });
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(jobs.size());
  const auto work = [&] {
    for (std::size_t k; (k = next++) < order.size();) try {
        Run& r = jobs[order[k]];
        r.meter.emplace(r.task, scenario.simulation.t_end);
        if (r.chain) {
          r.wall_s = detail::run_tensegrity(scenario, r.task, *r.meter, r.design);
        } else {
          ChainConsensusConfig c = kind.consensus;
          c.formation = r.task;
          r.wall_s = detail::run_consensus(scenario, c, graphs[r.count], *r.meter);
        }
      } catch (...) {
        errors[order[k]] = std::current_exception();
      }
  };
  {
    std::vector<std::thread> threads;
    for (int t = 1; t < std::min(sim::thread_count(0), int(jobs.size())); ++t) threads.emplace_back(work);
    work();
    for (auto& t : threads) t.join();
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  nlohmann::json runs = nlohmann::json::array(), designs = nlohmann::json::array(), wall = nlohmann::json::array();
  std::vector<std::pair<int, nlohmann::json>> string_figures;  // m: the first case's runs of both
  std::vector<std::pair<std::string, std::vector<double>>> error_series;  // the first count's first case
  std::vector<double> error_t;
  for (std::size_t i = 0; i < jobs.size(); i += 2) {  // in pairs: the chain, then the graph
    const Run &chain = jobs[i], &graph = jobs[i + 1];
    const int m = kind.vehicles[chain.count];
    for (const Run* r : {&chain, &graph}) {
      auto row = r->meter->json();
      row["design"] = r->chain ? "tensegrity" : "consensus", row["vehicles"] = m, row["case"] = r->name;
      runs.push_back(row);
    }
    wall.push_back({{"vehicles", m}, {"case", chain.name}, {"tensegrity_s", chain.wall_s}, {"consensus_s", graph.wall_s}});
    if (chain.name != kind.cases.front()) continue;
    string_figures.push_back({m, {runs[runs.size() - 2], runs.back()}});
    if (chain.count == 0) {
      error_t = chain.meter->times();
      error_series = {{"tensegrity", chain.meter->worst_errors()}, {"consensus", graph.meter->worst_errors()}};
    }
    ChainConsensusConfig c = kind.consensus;
    c.formation = kind.formations[chain.count];  // with the file's events, for the losses the graph holds through
    designs.push_back({{"vehicles", m}, {"tensegrity", chain.design}, {"consensus", detail::consensus_design_json(c, graphs[chain.count])}});
  }
  {  // compare.csv: a row per design, count and case
    std::ofstream csv(out.stage("compare.csv"));
    const char* keys[] = {"settling_time_s", "peak_error_m", "steady_error_m", "peak_link_speed_m_s", "peak_force_n",
                          "force_energy_n2_s", "recovered_s", "settles", "diverged", "survives"};
    csv << "design,vehicles,case";
    for (const char* k : keys) csv << ',' << k;
    csv << '\n' << std::setprecision(10);
    for (const auto& r : runs) {
      csv << r["design"].get<std::string>() << ',' << r["vehicles"].get<int>() << ',' << r["case"].get<std::string>();
      for (const char* k : keys) {
        const auto& v = r.contains(k) ? r[k] : nlohmann::json(nullptr);
        csv << ',';
        if (v.is_boolean()) csv << (v.get<bool>() ? 1 : 0);
        else if (v.is_number()) csv << v.get<double>();
      }
      csv << '\n';
    }
    csv.close();
    if (!csv) throw OutputError(ErrorCode::invalid_argument, "cannot write " + out.stage("compare.csv").string());
  }
  nlohmann::json summary = summary_of(scenario, {{"runs", runs}, {"designs", designs}}, sim::SimulationStats{});
  summary["engine_reason"] =
      "the chain on its own engine (simulate_formation); the graph's law is not linear: CVODE, or with a network rk45";
  summary["wall_time_s"] = wall;
  if (!warnings.empty()) summary["warnings"] = warnings;
  write_summary(summary, out);
  if (plot) {
    for (const auto& [m, pair] : string_figures) {
      std::vector<double> k;
      for (int i = 2; i <= m; ++i) k.push_back(double(i));
      std::vector<std::pair<std::string, std::vector<double>>> series;
      for (const auto& [key, what] : {std::pair{"peak_error_by_vehicle_m", "peak"}, std::pair{"steady_error_by_vehicle_m", "quiet ends"}})
        for (std::size_t d = 0; d < 2; ++d) {
          auto y = pair[d][key].get<std::vector<double>>();
          for (auto& v : y) v = std::max(v, 1e-6);  // on the log axis
          series.emplace_back(std::string(d == 0 ? "tensegrity chain, " : "consensus, ") + what, std::move(y));
        }
      plot_series(k, series, {}, "vehicle k", "error [m]", true,
                  scenario.name + ": m = " + std::to_string(m) + ", " + kind.cases.front(),
                  out.stage("string_stability_m" + std::to_string(m) + ".png"));
    }
    plot_series(error_t, error_series, {}, "t [s]", "worst error [m]", false,
                scenario.name + ": m = " + std::to_string(kind.vehicles.front()) + ", " + kind.cases.front(),
                out.stage("errors.png"));
  }
  out.commit();
  return summary;
}

}  // namespace tfc::io
