#pragma once
/// \file
/// Sliding-mode control (dissertation eq. 3.14, 4.6; SPEC section 2): the surface
/// S = lambda e + beta e' with e = y* - y and e' = y*' - y' (the dissertation's
/// "+beta z2" drops this minus sign, which would make the loop unstable), driving a
/// relay with hysteresis — or, without chattering (beyond the dissertation, its
/// chapter 6), a boundary layer or the super-twisting algorithm.

#include <algorithm>
#include <cmath>

namespace tfc {

/// How a sliding-mode controller acts on S: the dissertation's relay, or without chattering.
enum class SmcVariant { relay, boundary_layer, super_twisting };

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

/// Boundary-layer SMC: the relay's sign replaced by a saturation, u = U sat(S / phi).
/// Continuous: no switching, at the price of a residual |S| <= phi under disturbance.
struct BoundaryLayer {
  double amplitude = 1, width = 1;  ///< U, and phi in S units
  double output(double S) const { return amplitude * std::clamp(S / width, -1.0, 1.0); }
};

/// Super-twisting (second-order sliding mode; Levant 1993): u = k1 sqrt|S| sign S + w,
/// w' = k2 sign S. The discontinuity acts on w' only, so u is continuous. The sign of
/// S is a relay with hysteresis (located switches, as for the first-order SMC); w is
/// held within +-limit (no integrator windup against a saturated actuator).
struct SuperTwisting {
  double k1 = 1, k2 = 1, limit = 1;
  static constexpr int states = 1;  ///< w
  double output(double S, double w) const {
    return std::clamp(k1 * std::sqrt(std::abs(S)) * (S > 0 ? 1.0 : S < 0 ? -1.0 : 0.0) + w, -limit, limit);
  }
  /// w' for the relay's current sign.
  double derivative(int sign, double w) const {
    const double rate = k2 * sign;
    return (w >= limit && rate > 0) || (w <= -limit && rate < 0) ? 0.0 : rate;
  }
};

}  // namespace tfc
