#pragma once
/// \file
/// Progress of a long run on stderr, when stderr is a terminal: simulated time, the
/// rate against the wall clock and the time left. Quiet for the first seconds (short
/// runs print nothing) and in pipes, logs and CI.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

namespace tfc::io {

class TerminalProgress {
 public:
  explicit TerminalProgress(std::string name, double quiet_s = 3, bool force = false)
      : state_(std::make_shared<State>()) {
    state_->name = std::move(name);
    state_->quiet_s = quiet_s;
    state_->enabled = force || ::isatty(STDERR_FILENO);
  }
  /// For SimulationOptions::progress.
  std::function<void(double, double)> callback() const {
    return [s = state_](double t, double t_end) { s->update(t, t_end); };
  }
  /// Clears the line if anything was shown.
  ~TerminalProgress() {
    if (state_->shown) std::fprintf(stderr, "\r\033[K");
  }

 private:
  using Clock = std::chrono::steady_clock;
  struct State {
    std::string name;
    double quiet_s = 3;
    bool enabled = false, shown = false;
    Clock::time_point start = Clock::now(), last = start;
    void update(double t, double t_end) {
      if (!enabled) return;
      const auto now = Clock::now();
      const double wall = std::chrono::duration<double>(now - start).count();
      if (wall < quiet_s || std::chrono::duration<double>(now - last).count() < 0.5) return;
      last = now;
      const double rate = t / wall, left = rate > 0 ? (t_end - t) / rate : 0.0;
      std::fprintf(stderr, "\r\033[K%s: t = %.1f of %.1f s (%.0f %%), %.3g x real time, %.0f s left", name.c_str(), t,
                   t_end, 100 * t / t_end, rate, left);
      std::fflush(stderr);
      shown = true;
    }
  };
  std::shared_ptr<State> state_;
};

}  // namespace tfc::io
