#pragma once
/// \file
/// PID in the Simulink parallel form (dissertation eq. 3.16, SPEC section 2):
/// u = P e + I integral(e) + D N s / (s + N) e. States [integral of e, derivative filter z]
/// with z' = N (e - z); the filtered derivative is N (e - z). A control law of the
/// concept in tfc/control/control_law.hpp.

#include <algorithm>
#include <cmath>

#include "tfc/control/control_law.hpp"

namespace tfc {

struct Pid : ContinuousLaw {
  double P = 1, I = 0, D = 0, N = 100;
  /// Conditional integration: the integral holds while the output is saturated at
  /// `limit` and the error would drive it further (off by default, as in the dissertation).
  bool anti_windup = false;
  double limit = 0;

  Pid() = default;
  Pid(double p, double i, double d, double n) : P(p), I(i), D(d), N(n) {}

  int states() const { return 2; }

  double unsaturated(double e, const double* x) const { return P * e + I * x[0] + D * N * (e - x[1]); }

  /// Output, saturated at +-limit when limit > 0.
  double output(const LoopSignals& s, const double* x) const {
    const double u = unsaturated(s.error, x);
    return limit > 0 ? std::clamp(u, -limit, limit) : u;
  }

  void derivatives(const LoopSignals& s, const double* x, double* dx) const {
    const double e = s.error, u = unsaturated(e, x);
    const bool winding = anti_windup && limit > 0 && std::abs(u) > limit && u * e > 0;
    dx[0] = winding ? 0.0 : e;
    dx[1] = N * (e - x[1]);
  }

  /// Sampled-data use (a program running every dt): advances the states over dt — the
  /// integral by forward Euler, the derivative filter exactly, so that any N dt is stable.
  void sample(const LoopSignals& s, double* x, double dt) const {
    double dx[2];
    derivatives(s, x, dx);
    x[0] += dt * dx[0];
    x[1] += (1 - std::exp(-N * dt)) * (s.error - x[1]);
  }

  /// Output u with no derivative kick: through the integral where there is one (it
  /// lasts), else through the derivative filter's state (it decays at the rate N).
  void rebase(double u, const LoopSignals& s, double* x) const {
    const double e = s.error;
    x[1] = e;
    if (I != 0)
      x[0] = (u - P * e) / I;
    else if (D * N != 0)
      x[1] = e - (u - P * e - I * x[0]) / (D * N);
  }
  void set_limit(double bound) { limit = bound; }
  bool affine() const { return !(limit > 0); }
};

}  // namespace tfc
