#pragma once
/// \file
/// A seeded random stream whose numbers are the same on every standard library
/// (std::normal_distribution is implementation-defined; mt19937_64 is not), so a
/// scenario run is reproducible from its seed; and counter-based numbers (counter_uniform,
/// counter_normal), a pure function of (seed, stream, index), for a block whose k-th sample
/// must be the same however often and in whatever order an engine asks for it.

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

/// SplitMix64's finaliser (Steele, Lea and Flood 2014): a bijection of 64 bits whose
/// outputs for neighbouring inputs are statistically independent.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Uniform in (0, 1), 53 bits, from (seed, stream, index) alone.
inline double counter_uniform(std::uint64_t seed, std::uint64_t stream, std::int64_t index) {
  const std::uint64_t key = mix64(mix64(seed + 0x9e3779b97f4a7c15ULL) ^ (stream * 0xd1b54a32d192ed03ULL));
  return (double(mix64(key ^ std::uint64_t(index) * 0x9e3779b97f4a7c15ULL) >> 11) + 0.5) * 0x1.0p-53;
}

/// Standard normal from (seed, stream, index) alone (Box-Muller on two counter uniforms).
inline double counter_normal(std::uint64_t seed, std::uint64_t stream, std::int64_t index) {
  const double u1 = counter_uniform(seed, 2 * stream, index), u2 = counter_uniform(seed, 2 * stream + 1, index);
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * 3.14159265358979323846 * u2);
}

}  // namespace tfc::sim
