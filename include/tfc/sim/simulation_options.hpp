#pragma once
/// \file
/// What a run takes and gives, on every engine: the options (span, sampling, solver,
/// engine, limits), the statistics and the result's table; the output table's size check.
///
/// The engines are header-only by default. tfc's own programs and the installed package
/// compile them once (CMake target tfc_engines, src/engines.cpp, which defines
/// TFC_PRECOMPILED_ENGINES for its users): their units see only the engines' declarations
/// (sim::simulate, sim::simulate_exact, the formation's simulate_formation ...), instead of
/// compiling CVODE's wrapper, the exact flows and the engines by parts again (20 to 40 s of
/// each such unit's compile time).

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/integrator.hpp"
#include "tfc/sim/recorder.hpp"

#if defined(TFC_PRECOMPILED_ENGINES) && !defined(TFC_INSTANTIATE_ENGINES)
#define TFC_ENGINES_DECLARED  // the engines' functions are declared, not defined, here
#endif
// An engine's entry point: inline where the headers define it, of external linkage where
// it is compiled once.
#if defined(TFC_PRECOMPILED_ENGINES) || defined(TFC_INSTANTIATE_ENGINES)
#define TFC_ENGINE_FUNCTION
#else
#define TFC_ENGINE_FUNCTION inline
#endif

namespace tfc::sim {

/// How a system is integrated: as one system on one integrator; a formation by its parts,
/// the links each on an integrator of its own (partitioned) or by their exact flow; or a
/// system linear between events by its exact flow (tfc/formation/run_by_parts.hpp,
/// tfc/sim/exact_simulator.hpp).
/// automatic: the fastest engine that runs the system exactly, from what it declares
/// (tfc/sim/engine.hpp, tfc/formation/run_by_parts.hpp).
enum class Engine { monolithic, exact, partitioned, automatic };
inline const char* to_string(Engine e) {
  return e == Engine::exact         ? "exact"
         : e == Engine::partitioned ? "partitioned"
         : e == Engine::automatic   ? "automatic"
                                    : "monolithic";
}

/// The engine chosen for a system, and why (summary.json says both).
struct EngineChoice {
  Engine engine = Engine::monolithic;
  std::string reason;
};

struct SimulationOptions {
  double t_start = 0;
  double t_end = 100;
  double output_interval = 0.1;
  CvodeOptions solver;
  Engine engine = Engine::monolithic;  ///< read by the systems that have another engine
  int threads = 0;  ///< the exact engine's threads for the links (0: automatic)
  /// Zeno guard: a run whose events come faster than this many per simulated second
  /// (over any `event_window` consecutive events) is stopped with a SolverError.
  double max_event_rate = 1e6;
  long event_window = 1000;
  /// A run whose samples would exceed this many values (rows x columns) is refused
  /// before it starts.
  double max_output_values = 1e8;
  /// Called at every sample with (t, t_end), e.g. to show progress (tfc/io/progress.hpp).
  std::function<void(double, double)> progress;
  /// Called with every sample: the row (t, then the outputs) and its length; e.g. to
  /// stream it to a file or to feed metrics that are taken as the run goes.
  std::function<void(const double* row, std::size_t size)> on_sample;
  /// false: the samples go to on_sample only and the result's table keeps the columns but
  /// no rows (a run too large to hold; max_output_values then does not apply).
  bool keep_table = true;

  SimulationOptions() = default;
  /// simulate(system, {0, 20, 0.01}): from t_start to t_end, sampled every output_interval.
  SimulationOptions(double start, double end, double interval, CvodeOptions s = {})
      : t_start(start), t_end(end), output_interval(interval), solver(s) {}
};

struct SimulationStats {
  SolverStats solver;
  long root_events = 0;       ///< located root returns
  long switches = 0;          ///< discrete switches reported by the system
  long scheduled_events = 0;
  double wall_time_s = 0;
  /// The engine that ran, where it was chosen (Engine::automatic), and why; empty otherwise.
  std::string engine, engine_reason;
};

struct SimulationResult {
  Recorder table;
  SimulationStats stats;
  /// Records the engine an automatic choice ran, and why (summary.json's engine, engine_reason).
  void ran_on(EngineChoice choice) {
    stats.engine = to_string(choice.engine);
    stats.engine_reason = std::move(choice.reason);
  }
};
namespace detail {
inline bool close_in_time(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(a)); }
/// A run has reached t_end at t: past it, or within rounding of it (a root located just
/// before t_end ends the run there, where the engines would not move again).
inline bool reached(double t, double t_end) { return t >= t_end || close_in_time(t, t_end); }

inline void require_span(const SimulationOptions& options) {
  if (!(options.t_end > options.t_start) || !(options.output_interval > 0))
    throw InputError(ErrorCode::invalid_argument, "simulate: need t_end > t_start and output_interval > 0");
}

/// The sample times t_start + k interval, the last one t_end.
inline double output_time(const SimulationOptions& options, long k) {
  return std::min(options.t_end, options.t_start + double(k) * options.output_interval);
}
}  // namespace detail

/// Refuses, before the run, samples of `columns` values each that would pass
/// options.max_output_values (rows x columns), whether they are kept or written.
inline void require_output_size(std::size_t columns, const SimulationOptions& options) {
  const double rows = std::floor((options.t_end - options.t_start) / options.output_interval) + 2;
  if (rows * double(columns) > options.max_output_values)
    throw InputError(ErrorCode::invalid_argument,
                     tfc::detail::concat("simulate: the output would hold ", rows, " samples x ", columns,
                                         " columns = ", rows * double(columns), " values, past the limit of ",
                                         options.max_output_values, "; sample less often (a larger output interval), "
                                         "simulate a shorter span or fewer vehicles, record fewer links, or raise the "
                                         "limit (max_output_values)"));
}

/// The output table of a run: its columns ("t", then `names`), refused before the run when
/// it is kept and would pass options.max_output_values.
inline Recorder output_table(const std::vector<std::string>& names, const SimulationOptions& options) {
  std::vector<std::string> columns{"t"};
  columns.insert(columns.end(), names.begin(), names.end());
  if (options.keep_table) require_output_size(columns.size(), options);
  return Recorder(columns);
}

}  // namespace tfc::sim
