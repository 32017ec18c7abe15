#pragma once
/// \file
/// Sliding-mode control (dissertation eq. 3.14, 4.6; SPEC section 2): the surface
/// S = lambda e + beta e' with e = y* - y and e' = y*' - y' (the dissertation's
/// "+beta z2" drops this minus sign, which would make the loop unstable), driving a
/// relay with hysteresis.

namespace tfc {

struct SlidingSurface {
  double lambda = 1, beta = 1;
  double operator()(double error, double error_rate) const { return lambda * error + beta * error_rate; }
};

/// Relay with hysteresis: switches to +amplitude when the input rises above +h and to
/// -amplitude when it falls below -h; holds otherwise. Its state is the sign of the output.
/// The switching instants are roots of `switching_function`, to be located by the integrator.
struct HysteresisRelay {
  double amplitude = 1, hysteresis = 0;
  int sign = 1;

  double output() const { return sign * amplitude; }
  /// Zero where the relay switches next: S + h while high, S - h while low.
  double switching_function(double input) const { return sign > 0 ? input + hysteresis : input - hysteresis; }
  /// The state the relay takes for `input` from its current one (no change inside the band).
  int next_sign(double input) const {
    if (input > hysteresis) return 1;
    if (input < -hysteresis) return -1;
    return sign;
  }
  /// Called at a located root: flips the output. Returns 1 (one switch).
  int toggle() {
    sign = -sign;
    return 1;
  }
};

}  // namespace tfc
