#pragma once
/// \file
/// Sliding-mode control (dissertation eq. 3.14, 4.6; SPEC section 2): the surface
/// S = lambda e + beta e' with e = y* - y and e' = y*' - y' (the dissertation's
/// "+beta z2" drops this minus sign, which would make the loop unstable), driving a
/// relay with hysteresis, optionally through a linear filter (section 4.3) — or,
/// without chattering (beyond the dissertation, its chapter 6), a boundary layer or
/// the super-twisting algorithm. Three control laws of the concept in
/// tfc/control/control_law.hpp.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "tfc/control/control_law.hpp"
#include "tfc/control/filters.hpp"
#include "tfc/core/error.hpp"

namespace tfc {

struct SlidingSurface {
  double lambda = 1, beta = 1;
  double operator()(double error, double error_rate) const { return lambda * error + beta * error_rate; }
  double operator()(const LoopSignals& s) const { return (*this)(s.error, s.error_rate); }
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
  /// Takes the state `input` asks for; returns the switches (0 or 1).
  int settle(double input) {
    const int next = next_sign(input);
    if (next == sign) return 0;
    sign = next;
    return 1;
  }
};

/// Defaults of the scenario files, in the units of S (degrees for a ship, metres for a link).
struct SmcDefaults {
  static constexpr double hysteresis = 0.1;
  static constexpr double boundary_layer = 1;
  static constexpr double filter_wn = 300, filter_zeta = 0.9;  ///< the relay's filter [rad/s], [-]
};

namespace detail {
/// A located relay needs a band: with h = 0 the switching function of the new state
/// is zero at the switch itself, and the integrator switches again at once (Zeno).
inline void require_hysteresis(double h, const char* law) {
  if (!(h > 0))
    throw InputError(ErrorCode::invalid_argument,
                     concat(law, ": the relay's hysteresis must be > 0 (got ", h,
                            "); with none it switches endlessly at one instant"));
}
inline double sign_of(double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0; }
}  // namespace detail

/// The dissertation's SMC: u = U sign(S) through a relay with hysteresis h, and with
/// a filter the relay's output through wn^2 / (s^2 + 2 zeta wn s + wn^2) (section 4.3).
struct RelaySmc {
  SlidingSurface surface;
  HysteresisRelay relay;
  std::optional<SecondOrderFilter> filter;

  RelaySmc(SlidingSurface s, double amplitude, double hysteresis, std::optional<SecondOrderFilter> f = std::nullopt)
      : surface(s), relay{amplitude, hysteresis, 1}, filter(f) {
    detail::require_hysteresis(hysteresis, "sliding-mode relay");
  }

  int states() const { return filter ? SecondOrderFilter::states : 0; }
  double output(const LoopSignals&, const double* x) const { return filter ? SecondOrderFilter::output(x) : relay.output(); }
  void derivatives(const LoopSignals&, const double* x, double* dx) const {
    if (filter) filter->derivatives(relay.output(), x, dx);
  }
  void sample(const LoopSignals& s, double* x, double dt) const { detail::euler_sample(*this, s, x, dt); }
  /// With a filter: it restarts at rest at u. A bare relay's output is its sign.
  void rebase(double u, const LoopSignals&, double* x) const {
    if (filter) x[0] = u, x[1] = 0;
  }
  void set_limit(double bound) { relay.amplitude = bound; }
  bool affine() const { return true; }  ///< the filter is linear, the relay level constant between switches
  /// A bare relay gives +-its level; a filter's second-order response may overshoot it.
  double output_bound() const { return filter ? std::numeric_limits<double>::infinity() : relay.amplitude; }

  bool switching() const { return true; }
  double switching_function(const LoopSignals& s) const { return relay.switching_function(surface(s)); }
  int on_switch() { return relay.toggle(); }
  int settle(const LoopSignals& s) { return relay.settle(surface(s)); }
};

/// Boundary-layer SMC: the relay's sign replaced by a saturation, u = U sat(S / phi).
/// Continuous: no switching, at the price of a residual |S| <= phi under disturbance.
struct BoundaryLayerSmc : ContinuousLaw {
  SlidingSurface surface;
  double amplitude = 1, width = 1;  ///< U, and phi in S units

  BoundaryLayerSmc(SlidingSurface s, double u, double phi) : surface(s), amplitude(u), width(phi) {
    if (!(phi > 0)) throw InputError(ErrorCode::invalid_argument, detail::concat("boundary-layer SMC: the layer must be > 0 (got ", phi, ")"));
  }

  int states() const { return 0; }
  double output(const LoopSignals& s, const double*) const { return amplitude * std::clamp(surface(s) / width, -1.0, 1.0); }
  void derivatives(const LoopSignals&, const double*, double*) const {}
  void sample(const LoopSignals&, double*, double) const {}
  void rebase(double, const LoopSignals&, double*) const {}  // no memory: u is a function of S
  void set_limit(double bound) { amplitude = bound; }
  bool affine() const { return false; }  ///< the saturation
};

/// Super-twisting (second-order sliding mode; Levant 1993): u = k1 sqrt|S| sign S + w,
/// w' = k2 sign S. The discontinuity acts on w' only, so u is continuous. The sign of
/// S is a relay with hysteresis (located switches, as for the first-order SMC); w is
/// held within +-limit (no integrator windup against a saturated actuator).
struct SuperTwistingSmc {
  SlidingSurface surface;
  double k1 = 1, k2 = 1, limit = 1;
  HysteresisRelay relay;  ///< sign S, amplitude 1

  SuperTwistingSmc(SlidingSurface s, double gain1, double gain2, double bound, double hysteresis)
      : surface(s), k1(gain1), k2(gain2), limit(bound), relay{1, hysteresis, 1} {
    detail::require_hysteresis(hysteresis, "super-twisting SMC");
  }

  int states() const { return 1; }  ///< w
  double output(const LoopSignals& s, const double* x) const {
    const double S = surface(s);
    return std::clamp(k1 * std::sqrt(std::abs(S)) * detail::sign_of(S) + x[0], -limit, limit);
  }
  /// w' for the relay's current sign.
  void derivatives(const LoopSignals&, const double* x, double* dx) const {
    const double rate = k2 * relay.sign, w = x[0];
    dx[0] = (w >= limit && rate > 0) || (w <= -limit && rate < 0) ? 0.0 : rate;
  }
  void sample(const LoopSignals& s, double* x, double dt) const { detail::euler_sample(*this, s, x, dt); }
  void rebase(double u, const LoopSignals& s, double* x) const {
    const double S = surface(s);
    x[0] = u - k1 * std::sqrt(std::abs(S)) * detail::sign_of(S);
  }
  void set_limit(double bound) { limit = bound; }
  bool affine() const { return false; }  ///< k1 sqrt|S|

  bool switching() const { return true; }
  double switching_function(const LoopSignals& s) const { return relay.switching_function(surface(s)); }
  int on_switch() { return relay.toggle(); }
  int settle(const LoopSignals& s) { return relay.settle(surface(s)); }
};

}  // namespace tfc
