#pragma once
/// \file
/// A seeded random stream whose numbers are the same on every standard library
/// (std::normal_distribution is implementation-defined; mt19937_64 is not), so a
/// scenario run is reproducible from its seed.

#include <cmath>
#include <cstdint>
#include <random>

namespace tfc::sim {

class Random {
 public:
  explicit Random(std::uint64_t seed = 1) : engine_(seed) {}
  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return double(engine_() >> 11) * 0x1.0p-53; }
  /// Standard normal (Box-Muller, both values used).
  double normal() {
    if (spare_) {
      spare_ = false;
      return spare_value_;
    }
    const double u1 = 1.0 - uniform(), u2 = uniform();
    const double r = std::sqrt(-2 * std::log(u1)), a = 2 * 3.14159265358979323846 * u2;
    spare_value_ = r * std::sin(a);
    spare_ = true;
    return r * std::cos(a);
  }
  bool bernoulli(double p) { return uniform() < p; }

 private:
  std::mt19937_64 engine_;
  bool spare_ = false;
  double spare_value_ = 0;
};

}  // namespace tfc::sim
