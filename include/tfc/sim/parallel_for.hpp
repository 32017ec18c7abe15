#pragma once
/// \file
/// A loop over independent items on a fixed set of threads that live as long as the
/// object: f(begin, end) on contiguous chunks of [0, n), the calling thread taking the
/// first. The chunks depend only on n and the thread count, and each item is computed by
/// one thread alone, so a loop whose items share nothing gives bit-identical results for
/// any thread count. For the exact engine's links (tfc/formation/run_by_parts.hpp), whose
/// loop runs once per synchronisation time: a persistent pool costs a wake-up there, not
/// a thread start.

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace tfc::sim {

/// The threads of `requested` (0: one per hardware thread), at least 1.
inline int thread_count(int requested) {
  if (requested > 0) return requested;
  return std::max(1, int(std::thread::hardware_concurrency()));
}

class ParallelFor {
 public:
  using Body = std::function<void(std::size_t begin, std::size_t end)>;

  explicit ParallelFor(int threads) : threads_(std::max(1, threads)) {
    for (int w = 1; w < threads_; ++w) workers_.emplace_back([this, w] { work(w); });
  }
  ~ParallelFor() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    start_.notify_all();
    for (auto& t : workers_) t.join();
  }
  ParallelFor(const ParallelFor&) = delete;
  ParallelFor& operator=(const ParallelFor&) = delete;

  int threads() const { return threads_; }

  /// f(begin, end) over [0, n); returns when every chunk is done. An exception thrown by
  /// a chunk is rethrown here (the lowest chunk's, when several throw).
  void run(std::size_t n, const Body& f) {
    if (threads_ == 1 || n < 2) {
      if (n > 0) f(0, n);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      body_ = &f;
      n_ = n;
      pending_ = threads_ - 1;
      errors_.assign(std::size_t(threads_), nullptr);
      ++generation_;
    }
    start_.notify_all();
    chunk(0);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    body_ = nullptr;
    for (auto& e : errors_)
      if (e) std::rethrow_exception(e);
  }

 private:
  void chunk(int w) {
    const std::size_t per = (n_ + std::size_t(threads_) - 1) / std::size_t(threads_);
    const std::size_t begin = std::min(n_, per * std::size_t(w)), end = std::min(n_, begin + per);
    try {
      if (begin < end) (*body_)(begin, end);
    } catch (...) {
      errors_[std::size_t(w)] = std::current_exception();
    }
  }
  void work(int w) {
    long seen = 0;
    while (true) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        start_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      chunk(w);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --pending_;
      }
      done_.notify_one();
    }
  }

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const Body* body_ = nullptr;
  std::size_t n_ = 0;
  int pending_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::vector<std::exception_ptr> errors_;
};

}  // namespace tfc::sim
