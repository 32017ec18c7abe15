#pragma once
/// \file
/// A run's output folder, all or nothing: every file is written into a staging folder
/// beside the target and the whole folder replaces the target only when the run is
/// complete. A run that fails leaves no output that looks finished: its staging folder
/// is removed, and so is an earlier run's output in the target folder (it would be
/// taken for this run's). One file alone (an answer file) is written atomically by
/// write_file_atomically.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/io/table_writer.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc::io {

class OutputSet {
 public:
  explicit OutputSet(std::filesystem::path dir) : dir_(std::move(dir)) {
    if (dir_.filename().empty()) dir_ = dir_.parent_path();  // "out/" names the folder "out"
    staging_ = sibling(".partial");
    std::error_code ec;
    std::filesystem::remove_all(staging_, ec);
    std::filesystem::create_directories(staging_, ec);
    if (ec) throw Error(ErrorCode::invalid_argument, "cannot create output folder " + staging_.string() + ": " + ec.message());
  }
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet() {
    if (committed_) return;
    std::error_code ec;
    std::filesystem::remove_all(staging_, ec);
    // An earlier run's files would pass for this failed run's: remove them, if they are a run's.
    if (std::filesystem::exists(dir_ / "summary.json", ec)) std::filesystem::remove_all(dir_, ec);
  }

  /// The path to write `name` to; it appears as dir/name at commit().
  std::filesystem::path stage(const std::string& name) { return staging_ / name; }
  /// Replaces the target folder by the staged one.
  void commit() {
    std::error_code ec;
    const auto old = sibling(".old");
    std::filesystem::remove_all(old, ec);
    const bool had = std::filesystem::exists(dir_, ec);
    if (had) std::filesystem::rename(dir_, old, ec);
    if (ec) throw Error(ErrorCode::invalid_argument, "cannot replace " + dir_.string() + ": " + ec.message());
    std::filesystem::rename(staging_, dir_, ec);
    if (ec) {
      std::error_code ignored;
      if (had) std::filesystem::rename(old, dir_, ignored);  // the earlier output, as it was
      throw Error(ErrorCode::invalid_argument, "cannot write " + dir_.string() + ": " + ec.message());
    }
    committed_ = true;
    if (had) std::filesystem::remove_all(old, ec);
  }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path sibling(const std::string& suffix) const {
    const auto parent = dir_.has_parent_path() ? dir_.parent_path() : std::filesystem::path(".");
    return parent / ("." + dir_.filename().string() + suffix + "-" + std::to_string(::getpid()));
  }
  std::filesystem::path dir_, staging_;
  bool committed_ = false;
};

/// Writes `text` to `path` through a temporary file renamed over it: the file is either
/// the old one or the complete new one.
inline void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const auto temporary = path.string() + ".partial-" + std::to_string(::getpid());
  {
    std::ofstream out(temporary);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(temporary, ec);
      throw Error(ErrorCode::invalid_argument, "cannot write " + path.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw Error(ErrorCode::invalid_argument, "cannot write " + path.string() + ": " + ec.message());
}

/// Writes the table as CSV with a header row; throws on any I/O error.
inline void write_csv(const sim::Recorder& table, const std::filesystem::path& path) {
  CsvWriter out(path, table.columns());
  for (std::size_t r = 0; r < table.rows(); ++r) out.write(table.row(r));
  out.close();
}

}  // namespace tfc::io
