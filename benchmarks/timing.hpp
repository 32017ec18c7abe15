#pragma once
// Wall-clock timing for the benchmarks: the median over batches, each batch long
// enough (>= 2 ms) for the clock to resolve it.
#include <algorithm>
#include <chrono>
#include <vector>

namespace tfc::bench {

struct Timing {
  double median_s;  ///< median time of one call
  double min_s;
  int calls;  ///< calls per batch
};

template <typename F>
Timing time_call(F&& f, int batches = 21) {
  using Clock = std::chrono::steady_clock;
  int calls = 1;
  for (;;) {  // calibrate the batch size
    const auto t0 = Clock::now();
    for (int i = 0; i < calls; ++i) f();
    if (std::chrono::duration<double>(Clock::now() - t0).count() > 2e-3 || calls > (1 << 22)) break;
    calls *= 2;
  }
  std::vector<double> per_call;
  for (int b = 0; b < batches; ++b) {
    const auto t0 = Clock::now();
    for (int i = 0; i < calls; ++i) f();
    per_call.push_back(std::chrono::duration<double>(Clock::now() - t0).count() / calls);
  }
  std::sort(per_call.begin(), per_call.end());
  return {per_call[per_call.size() / 2], per_call.front(), calls};
}

}  // namespace tfc::bench
