#pragma once
/// \file
/// A run's output folder, all or nothing, and never anyone else's files. Every file is
/// written into a staging folder of this run's own beside the target; the staging folder
/// replaces the target in one atomic rename (an exchange, when the target exists) only
/// when the run is complete. The rules:
/// - tfc removes only what it created: its staging folders and earlier results, each
///   marked by the file `.tfc-output`;
/// - an earlier result is replaced only by a complete new one, and a failed or interrupted
///   (SIGINT, SIGTERM) run leaves it as it was and no staging folder behind; a staging
///   folder whose process is gone (killed) is removed by the next run beside it;
/// - a target that is not a folder, or a folder that is neither empty nor a tfc result, is
///   refused, as is the working folder (".") or one that holds it.
/// One file alone (an answer file) is written atomically by write_file_atomically.

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/io/table_writer.hpp"
#include "tfc/sim/recorder.hpp"

namespace tfc::io {

namespace detail {
using tfc::detail::concat;  // this namespace would hide it from tfc::io's own detail:: calls

/// The file that marks a folder as tfc's own output (or staging) folder.
inline constexpr const char* output_marker = ".tfc-output";

/// Removes the tree at `path` (absolute) with async-signal-safe calls only; a signal handler
/// runs it.
inline void remove_tree_signal_safe(int parent, const char* name, int depth) {
  const int fd = ::openat(parent, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    ::unlinkat(parent, name, 0);
    return;
  }
  alignas(8) char buffer[4096];
  for (bool removed = true; removed && depth < 16;) {  // entries removed while listed: list again
    removed = false;
    ::lseek(fd, 0, SEEK_SET);
    for (long n; (n = ::getdents64(fd, buffer, sizeof buffer)) > 0;) {
      for (long at = 0; at < n;) {
        const auto* entry = reinterpret_cast<const struct dirent64*>(buffer + at);
        at += entry->d_reclen;
        if (std::strcmp(entry->d_name, ".") == 0 || std::strcmp(entry->d_name, "..") == 0) continue;
        if (entry->d_type == DT_DIR)
          remove_tree_signal_safe(fd, entry->d_name, depth + 1);
        else
          ::unlinkat(fd, entry->d_name, 0);
        removed = true;
      }
    }
  }
  ::close(fd);
  ::unlinkat(parent, name, AT_REMOVEDIR);
}

/// The staging folders of the runs in progress, removed if SIGINT or SIGTERM ends the
/// process (the handler is installed only where the signal would end it anyway, and
/// re-raises it).
class StagingFolders {
 public:
  static constexpr std::size_t slots = 16, path_size = 4096;
  static StagingFolders& instance() {
    static StagingFolders folders;
    return folders;
  }
  /// The slot holding `path`, or -1 if it is too long or every slot is taken (the folder is
  /// then left to the next run's sweep of stale folders).
  int add(const std::filesystem::path& path) {
    const std::string text = path.string();
    if (text.size() >= path_size) return -1;
    install();
    for (std::size_t i = 0; i < slots; ++i) {
      bool expected = false;
      if (!claimed_[i].compare_exchange_strong(expected, true)) continue;
      std::memcpy(paths_[i].data(), text.c_str(), text.size() + 1);
      live_[i].store(true);
      return int(i);
    }
    return -1;
  }
  void remove(int slot) {
    if (slot < 0) return;
    live_[std::size_t(slot)].store(false);
    claimed_[std::size_t(slot)].store(false);
  }

 private:
  static void on_signal(int signal) {
    auto& folders = instance();
    for (std::size_t i = 0; i < slots; ++i)
      if (folders.live_[i].load()) remove_tree_signal_safe(AT_FDCWD, folders.paths_[i].data(), 0);
    ::signal(signal, SIG_DFL);
    ::raise(signal);
  }
  void install() {
    bool expected = false;
    if (!installed_.compare_exchange_strong(expected, true)) return;
    for (int signal : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction current {};
      if (::sigaction(signal, nullptr, &current) != 0 || current.sa_handler != SIG_DFL) continue;  // the caller's own
      struct sigaction handler {};
      handler.sa_handler = &StagingFolders::on_signal;
      sigemptyset(&handler.sa_mask);
      ::sigaction(signal, &handler, nullptr);
    }
  }
  std::array<std::array<char, path_size>, slots> paths_{};
  std::array<std::atomic<bool>, slots> claimed_{}, live_{};
  std::atomic<bool> installed_{false};
};

/// The process id in a staging folder's name ".NAME.partial-PID-K", or 0.
inline long staging_pid(const std::string& file, const std::string& prefix) {
  if (file.compare(0, prefix.size(), prefix) != 0) return 0;
  const std::string rest = file.substr(prefix.size());
  const auto dash = rest.find('-');
  if (dash == 0 || dash == std::string::npos || rest.find_first_not_of("0123456789") != dash) return 0;
  return std::stol(rest.substr(0, dash));
}
}  // namespace detail

class OutputSet {
 public:
  explicit OutputSet(std::filesystem::path dir) : dir_(std::move(dir)) {
    namespace fs = std::filesystem;
    if (dir_.filename().empty()) dir_ = dir_.parent_path();  // "out/" names the folder "out"
    const std::string name = dir_.filename().string();
    std::error_code ec;
    const fs::path absolute = fs::weakly_canonical(fs::absolute(dir_, ec), ec);
    const fs::path here = fs::current_path(ec);
    if (dir_.empty() || name == "." || name == ".." || absolute == absolute.root_path() ||
        (!ec && std::mismatch(absolute.begin(), absolute.end(), here.begin(), here.end()).first == absolute.end()))
      throw OutputError(ErrorCode::invalid_argument,
                        "output folder '" + dir_.string() + "' is the working folder or holds it: name a folder of its own");
    const auto status = fs::symlink_status(dir_, ec);
    if (fs::exists(status)) {
      if (!fs::is_directory(status))
        throw OutputError(ErrorCode::invalid_argument,
                          "output folder '" + dir_.string() + "' exists and is not a folder: tfc replaces only its own results");
      if (!is_own(dir_))
        throw OutputError(ErrorCode::invalid_argument,
                          "output folder '" + dir_.string() + "' is not empty and not a tfc result (it has no " +
                              detail::output_marker + "): choose another folder, or empty it");
    }
    parent_ = dir_.has_parent_path() ? dir_.parent_path() : fs::path(".");
    fs::create_directories(parent_, ec);
    remove_stale();
    static std::atomic<int> count{0};
    staging_ = parent_ / (prefix() + std::to_string(::getpid()) + "-" + std::to_string(count++));
    if (!fs::create_directory(staging_, ec) || ec)
      throw OutputError(ErrorCode::invalid_argument, "cannot create output folder " + staging_.string() + ": " +
                                                         (ec ? ec.message() : std::string("it exists")));
    slot_ = detail::StagingFolders::instance().add(fs::absolute(staging_, ec));
    std::ofstream marker(staging_ / detail::output_marker);
    marker << "written by tfc; the folder is replaced whole by the next run into it\n";
    marker.close();
    if (!marker) {
      discard();
      throw OutputError(ErrorCode::invalid_argument, "cannot write in " + staging_.string());
    }
  }
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet() {
    if (!committed_) discard();
  }

  /// The path to write `name` to; it appears as dir/name at commit().
  std::filesystem::path stage(const std::string& name) { return staging_ / name; }
  /// Replaces the target folder by the staged one, atomically: the target is at every
  /// moment the earlier result or the new one. Concurrent runs into one folder each replace
  /// it whole; the last to commit wins.
  void commit() {
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_NOREPLACE) == 0) return done();
    if (errno == EEXIST || errno == ENOTEMPTY) {
      if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) == 0) {
        // staging_ now holds what was the target: remove it only if it was tfc's
        if (is_own(staging_)) {
          done();
          std::error_code ec;
          std::filesystem::remove_all(staging_, ec);
          return;
        }
        ::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE);  // put it back
        refuse_filled();
      }
      if (errno == EINVAL || errno == ENOSYS) return commit_by_two_renames();
    }
    throw OutputError(ErrorCode::invalid_argument, "cannot write " + dir_.string() + ": " + std::strerror(errno));
  }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  /// Empty, or a tfc result (the marker file is there).
  static bool is_own(const std::filesystem::path& dir) {
    std::error_code ec;
    return std::filesystem::is_empty(dir, ec) || std::filesystem::exists(dir / detail::output_marker, ec);
  }
  /// The target became a folder that is not tfc's while the run was writing.
  [[noreturn]] void refuse_filled() const {
    throw OutputError(ErrorCode::invalid_argument,
                      "output folder '" + dir_.string() + "' was filled by something else during the run: not replaced");
  }
  std::string prefix() const { return "." + dir_.filename().string() + ".partial-"; }
  /// Staging folders of this target whose process is gone.
  void remove_stale() const {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(parent_, ec)) {
      const long pid = detail::staging_pid(entry.path().filename().string(), prefix());
      if (pid <= 0 || pid == ::getpid() || ::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // running
      if (std::filesystem::exists(entry.path() / detail::output_marker, ec)) std::filesystem::remove_all(entry.path(), ec);
    }
  }
  /// Where the file system cannot exchange two names: the target aside, the new one in.
  void commit_by_two_renames() {
    if (!is_own(dir_)) refuse_filled();  // as the exchange checks what it took out
    const auto old = parent_ / ("." + dir_.filename().string() + ".old-" + std::to_string(::getpid()));
    std::error_code ec;
    std::filesystem::rename(dir_, old, ec);
    if (ec) throw OutputError(ErrorCode::invalid_argument, "cannot replace " + dir_.string() + ": " + ec.message());
    std::filesystem::rename(staging_, dir_, ec);
    if (ec) {
      std::error_code ignored;
      std::filesystem::rename(old, dir_, ignored);  // the earlier output, as it was
      throw OutputError(ErrorCode::invalid_argument, "cannot write " + dir_.string() + ": " + ec.message());
    }
    done();
    std::filesystem::remove_all(old, ec);
  }
  void done() {
    committed_ = true;
    detail::StagingFolders::instance().remove(slot_);
  }
  void discard() {
    std::error_code ec;
    std::filesystem::remove_all(staging_, ec);
    detail::StagingFolders::instance().remove(slot_);
  }

  std::filesystem::path dir_, parent_, staging_;
  int slot_ = -1;
  bool committed_ = false;
};

/// Writes `text` to `path` through a temporary file renamed over it: the file is either
/// the old one or the complete new one.
inline void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const auto temporary = path.string() + ".partial-" + std::to_string(::getpid());
  {
    std::ofstream out(temporary);
    out << text;
    out.close();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(temporary, ec);
      throw OutputError(ErrorCode::invalid_argument, "cannot write " + path.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw OutputError(ErrorCode::invalid_argument, "cannot write " + path.string() + ": " + ec.message());
}

/// Writes the table as CSV with a header row; throws on any I/O error.
inline void write_csv(const sim::Recorder& table, const std::filesystem::path& path) {
  CsvWriter out(path, table.columns());
  for (std::size_t r = 0; r < table.rows(); ++r) out.write(table.row(r));
  out.close();
}

}  // namespace tfc::io
