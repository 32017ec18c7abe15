#pragma once
/// \file
/// Saturation and rate limiting.

#include <algorithm>

namespace tfc {

inline double saturate(double u, double limit) { return std::clamp(u, -limit, limit); }

/// Discrete rate limiter for sampled-data logic: the output moves towards the input
/// by at most rate * dt per sample (Simulink's Rate Limiter, sampled).
struct RateLimiter {
  double rising_rate = 1, falling_rate = 1;  ///< units per second, both > 0
  double output = 0;
  double update(double input, double dt) {
    output += std::clamp(input - output, -falling_rate * dt, rising_rate * dt);
    return output;
  }
};

}  // namespace tfc
