#pragma once
/// \file
/// One gnuplot run that draws one PNG: gnuplot is started without a shell (posix_spawnp,
/// found on PATH), fed its script on a pipe, and waited for; the figure counts as written
/// only if gnuplot exits 0 and the PNG ends with its IEND chunk (a full disk leaves a
/// truncated file that gnuplot does not report). User text reaches the script only
/// through gnuplot_string(), never as code.

#include <gnuplot-iostream.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "tfc/core/error.hpp"

extern char** environ;

namespace tfc::io {

/// A gnuplot single-quoted string literal: a quote is doubled (inside single quotes gnuplot
/// expands neither backquotes nor @macros), and a control character, which would end the
/// command line, becomes a space.
inline std::string gnuplot_string(const std::string& text) {
  std::string out = "'";
  for (char ch : text) {
    if (ch == '\'')
      out += "''";
    else
      out += (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ? ' ' : ch;
  }
  return out + "'";
}

/// The executable `program` on PATH, if there is one.
inline std::optional<std::filesystem::path> find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::string dirs = path;
  for (std::size_t start = 0; start <= dirs.size();) {
    const auto colon = dirs.find(':', start);
    const std::string dir = dirs.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    const std::filesystem::path candidate = std::filesystem::path(dir.empty() ? "." : dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate)) return candidate;
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return std::nullopt;
}

/// True if `png` is a whole PNG file: the signature first and the IEND chunk last.
inline bool is_complete_png(const std::filesystem::path& png) {
  std::ifstream in(png, std::ios::binary);
  std::array<char, 8> head{};
  if (!in.read(head.data(), 8) || std::string(head.data(), 8) != "\x89PNG\r\n\x1a\n") return false;
  in.seekg(-12, std::ios::end);
  std::array<char, 12> tail{};
  if (!in.read(tail.data(), 12)) return false;
  return std::string(tail.data(), 12) == std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12);
}

/// gnuplot reading a script that writes `png`. A write to a gnuplot that has died fails
/// (SIGPIPE is blocked in the writing thread while the pipe is open) instead of killing
/// the process.
class GnuplotProcess {
 public:
  explicit GnuplotProcess(std::filesystem::path png) : png_(std::move(png)) {
    const auto program = find_on_path("gnuplot");
    if (!program) throw OutputError(ErrorCode::invalid_argument, "gnuplot is not on PATH: cannot draw " + png_.string());
    const sigset_t pipe_only = pipe_signal();
    pthread_sigmask(SIG_BLOCK, &pipe_only, &saved_mask_);
    int fds[2];
    if (::pipe(fds) != 0) {
      restore_mask();
      throw OutputError(ErrorCode::invalid_argument, "cannot start gnuplot for " + png_.string());
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    posix_spawnattr_t attributes;
    posix_spawnattr_init(&attributes);
    posix_spawnattr_setsigmask(&attributes, &saved_mask_);  // gnuplot gets the caller's mask
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
    char* argv[] = {const_cast<char*>("gnuplot"), nullptr};
    const int spawned = posix_spawn(&pid_, program->c_str(), &actions, &attributes, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attributes);
    ::close(fds[0]);
    FILE* sink = spawned == 0 ? ::fdopen(fds[1], "w") : nullptr;
    if (!sink) {
      ::close(fds[1]);
      if (spawned == 0) ::waitpid(pid_, nullptr, 0);
      restore_mask();
      throw OutputError(ErrorCode::invalid_argument, "cannot start gnuplot for " + png_.string());
    }
    stream_ = std::make_unique<Gnuplot>(sink);
    *stream_ << "set terminal pngcairo noenhanced ";
  }
  GnuplotProcess(const GnuplotProcess&) = delete;
  GnuplotProcess& operator=(const GnuplotProcess&) = delete;
  ~GnuplotProcess() {
    if (stream_) close_and_wait();
  }

  /// The script's stream, after the terminal's own options: the caller goes on with the
  /// size and font, a newline, then set_output().
  Gnuplot& script() { return *stream_; }
  /// `set output` to the PNG, its name quoted.
  void set_output() { *stream_ << "set output " << gnuplot_string(png_.string()) << "\n"; }

  /// Ends the script, waits for gnuplot and checks the figure; throws OutputError naming
  /// the PNG if gnuplot failed or the file is not whole.
  void finish() {
    *stream_ << "set output\n";
    const bool written = bool(*stream_ << std::flush);
    const int status = close_and_wait();
    if (!written || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw OutputError(ErrorCode::invalid_argument,
                        "gnuplot failed to draw " + png_.string() +
                            (WIFEXITED(status) ? " (exit status " + std::to_string(WEXITSTATUS(status)) + ")"
                                               : std::string(" (killed by a signal)")));
    if (!is_complete_png(png_)) throw OutputError(ErrorCode::invalid_argument, "cannot write " + png_.string() + " (incomplete)");
  }

 private:
  static sigset_t pipe_signal() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGPIPE);
    return set;
  }
  int close_and_wait() {
    stream_.reset();  // flushes and closes the pipe: gnuplot reads its end of input
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    const sigset_t pipe_only = pipe_signal();
    const timespec now{0, 0};
    while (sigtimedwait(&pipe_only, nullptr, &now) == SIGPIPE) {  // the SIGPIPEs of failed writes
    }
    restore_mask();
    return status;
  }
  void restore_mask() { pthread_sigmask(SIG_SETMASK, &saved_mask_, nullptr); }

  std::filesystem::path png_;
  sigset_t saved_mask_{};
  pid_t pid_ = -1;
  std::unique_ptr<Gnuplot> stream_;
};

}  // namespace tfc::io
