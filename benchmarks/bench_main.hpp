#pragma once
// The benchmarks' common main on Google Benchmark. `--smoke` registers one small case of
// each benchmark and runs it once (the CI smoke stage: it still fails when a benchmark
// throws); without it every case runs with repetitions and reports mean, median and
// stddev. All other flags are Google Benchmark's (--benchmark_filter, --benchmark_out...).
#include <benchmark/benchmark.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "paths.hpp"

namespace tfc::bench {

struct Registry {
  bool smoke = false;
  /// Registers `fn` as `name`; `repetitions` apply to the full run only.
  template <typename F>
  benchmark::internal::Benchmark* add(const std::string& name, F&& fn, int repetitions = 5) {
    auto* b = benchmark::RegisterBenchmark(name.c_str(), std::forward<F>(fn));
    b->Unit(benchmark::kMillisecond);
    if (smoke) return b->Iterations(1)->Repetitions(1);
    return b->Repetitions(repetitions)->ReportAggregatesOnly(true);
  }
  /// `full` in a full run, `small` in a smoke run.
  template <typename T>
  std::vector<T> sizes(std::vector<T> full, std::vector<T> small) const {
    return smoke ? small : full;
  }
};

/// Throws (which fails the program, and so the ctest of a smoke run) unless `ok`.
inline void require(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("benchmark check failed: " + what);
}

/// Counter of a per-run total shown as cost per unit: seconds per switch, per event...
inline benchmark::Counter per_unit(double units) {
  return benchmark::Counter(units, benchmark::Counter::kIsIterationInvariantRate |
                                       benchmark::Counter::kInvert);
}

inline int run(int argc, char** argv, void (*register_all)(Registry&)) {
  Registry registry;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--smoke") == 0)
      registry.smoke = true;
    else
      args.push_back(argv[i]);
  }
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
  register_all(registry);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace tfc::bench

#define TFC_BENCHMARK_MAIN(register_all) \
  int main(int argc, char** argv) { return tfc::bench::run(argc, argv, register_all); }
