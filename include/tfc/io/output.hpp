#pragma once
/// \file
/// Output files written atomically: each goes to a temporary name in the target
/// folder and is renamed only when every file of the run is complete, so an
/// interrupted or failed run never leaves output that looks finished.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc::io {

class OutputSet {
 public:
  explicit OutputSet(std::filesystem::path dir) : dir_(std::move(dir)) {
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec) throw Error(ErrorCode::invalid_argument, "cannot create output folder " + dir_.string() + ": " + ec.message());
  }
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet() {  // not committed: remove the partial files
    if (committed_) return;
    std::error_code ec;
    for (const auto& f : files_) std::filesystem::remove(temporary(f), ec);
  }

  /// The temporary path to write `name` to; it becomes dir/name at commit().
  std::filesystem::path stage(const std::string& name) {
    files_.push_back(name);
    return temporary(name);
  }
  void commit() {
    for (const auto& f : files_) {
      std::error_code ec;
      std::filesystem::rename(temporary(f), dir_ / f, ec);
      if (ec) throw Error(ErrorCode::invalid_argument, "cannot write " + (dir_ / f).string() + ": " + ec.message());
    }
    committed_ = true;
  }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path temporary(const std::string& name) const { return dir_ / ("." + name + ".partial"); }
  std::filesystem::path dir_;
  std::vector<std::string> files_;
  bool committed_ = false;
};

/// Writes the table as CSV with a header row; throws on any I/O error.
inline void write_csv(const sim::Recorder& table, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw Error(ErrorCode::invalid_argument, "cannot open " + path.string() + " for writing");
  const auto& names = table.columns();
  for (std::size_t c = 0; c < names.size(); ++c) out << (c ? "," : "") << names[c];
  out << '\n';
  char buffer[32];
  for (std::size_t r = 0; r < table.rows(); ++r) {
    for (std::size_t c = 0; c < names.size(); ++c) {
      std::snprintf(buffer, sizeof buffer, "%.10g", table.at(r, c));
      out << (c ? "," : "") << buffer;
    }
    out << '\n';
  }
  out.flush();
  if (!out) throw Error(ErrorCode::invalid_argument, "error while writing " + path.string());
}

}  // namespace tfc::io
