#pragma once
/// \file
/// A run whose table stays in memory (tfc.run): the scenario runs as formation_sim runs it,
/// its samples are kept column by column, and a folder is written only when one is named.

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "tfc/io/run.hpp"

namespace tfc::io {

struct CapturedRun {
  nlohmann::json summary;
  /// The samples (timeseries.csv's columns); no columns for a sweep, or a kind whose table
  /// is not a time series (compare).
  std::shared_ptr<ColumnTable> table = std::make_shared<ColumnTable>();
  std::filesystem::path dir;  ///< the folder written; empty for none
};

/// A folder of tfc's own under the system's temporary folder, removed with the object: a
/// run with no output folder stages its summary there.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::error_code ec;
    std::string pattern = (std::filesystem::temp_directory_path(ec) / "tfc-run-XXXXXX").string();
    if (ec || !::mkdtemp(pattern.data()))
      throw OutputError(ErrorCode::invalid_argument, "cannot create a temporary folder " + pattern);
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Runs `scenario` keeping its table in memory; into `dir` as run_scenario does when `dir` is
/// not empty (figures too if `plot`), else writing no file that outlives the call.
inline CapturedRun run_capturing(Scenario scenario, const std::filesystem::path& dir, bool plot) {
  if (plot && dir.empty()) throw InputError(ErrorCode::invalid_argument, "plot: figures need an output folder (out=...)");
  CapturedRun run;
  if (scenario.sweep_runs.empty()) {
    scenario.output.capture = run.table;
    scenario.output.write_table = !dir.empty();
  }
  if (dir.empty()) {
    ScratchFolder scratch;
    run.summary = run_scenario(scenario, scratch.path() / scenario.name, false);
  } else {
    run.summary = run_scenario(scenario, dir, plot);
    run.dir = dir;
  }
  return run;
}

}  // namespace tfc::io
