#pragma once
/// \file
/// PID in the Simulink parallel form (dissertation eq. 3.16, SPEC section 2):
/// u = P e + I integral(e) + D N s / (s + N) e. States [integral of e, derivative filter z]
/// with z' = N (e - z); the filtered derivative is N (e - z).

#include <algorithm>
#include <cmath>

namespace tfc {

struct Pid {
  double P = 1, I = 0, D = 0, N = 100;
  /// Conditional integration: the integral holds while the output is saturated at
  /// `limit` and the error would drive it further (off by default, as in the dissertation).
  bool anti_windup = false;
  double limit = 0;

  static constexpr int states = 2;

  double unsaturated(double e, const double* x) const { return P * e + I * x[0] + D * N * (e - x[1]); }

  /// Output, saturated at +-limit when limit > 0.
  double output(double e, const double* x) const {
    const double u = unsaturated(e, x);
    return limit > 0 ? std::clamp(u, -limit, limit) : u;
  }

  void derivatives(double e, const double* x, double* dx) const {
    const double u = unsaturated(e, x);
    const bool winding = anti_windup && limit > 0 && std::abs(u) > limit && u * e > 0;
    dx[0] = winding ? 0.0 : e;
    dx[1] = N * (e - x[1]);
  }

  /// Sampled-data use (a program running every dt): returns the output for error e,
  /// then advances the states over dt — the integral by forward Euler, the derivative
  /// filter exactly, so that any N dt is stable.
  double sample(double e, double* x, double dt) const {
    const double u = output(e, x);
    double dx[states];
    derivatives(e, x, dx);
    x[0] += dt * dx[0];
    x[1] += (1 - std::exp(-N * dt)) * (e - x[1]);
    return u;
  }
};

}  // namespace tfc
