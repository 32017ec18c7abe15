#pragma once
/// \file
/// The control-law concept every law of tfc models, so that a host (a feedback loop,
/// the heading autopilot, a formation link, the NXT follower) drives any law through
/// one interface and has no switch of its own over the laws (docs/models.md).
///
/// A law L provides, with s the loop's signals and x its own continuous states:
///   int    states() const;                          number of continuous states
///   double output(const LoopSignals& s, const double* x) const;
///   void   derivatives(const LoopSignals& s, const double* x, double* dx) const;
///   void   sample(const LoopSignals& s, double* x, double dt) const;   sampled-data use
///   void   rebase(double u, const LoopSignals& s, double* x) const;
///            states for which output(s, x) == u, where the law can: a bumpless start,
///            a step of the reference, a vehicle lost or re-joining;
///   void   set_limit(double limit);                 the actuator bound +-limit (> 0)
///   bool   affine() const;                          output and derivatives affine in s and x
///            between events (no saturation, no sqrt): a loop of linear plants under it is
///            then linear between events, and propagated exactly (tfc/sim/affine_flow.hpp)
/// optionally (detected; without it a law is taken as unbounded):
///   double output_bound() const;                    the largest |output| it can give (a
///            bare relay: its level), so that a host knows its actuator never saturates
/// and its events (ContinuousLaw gives the defaults of a law without any):
///   bool   switching() const;                       has a relay whose switches are located
///   double switching_function(const LoopSignals& s) const;   zero at the next switch
///   int    on_switch();                             at a located root; returns the switches
///   int    settle(const LoopSignals& s);            after a jump: the relay state s asks for

#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

#include "tfc/core/error.hpp"

namespace tfc {

/// What a law sees of its loop at one instant.
struct LoopSignals {
  double error = 0;               ///< e = r - y
  double error_rate = 0;          ///< e' = r' - y'
  const double* plant = nullptr;  ///< the plant's states, for state-feedback laws
};

/// The event part of the concept for a law without discrete states.
struct ContinuousLaw {
  bool switching() const { return false; }
  double switching_function(const LoopSignals&) const { return 1; }
  int on_switch() { return 0; }
  int settle(const LoopSignals&) { return 0; }
};

namespace detail {
template <typename L, typename = void>
struct has_output_bound : std::false_type {};
template <typename L>
struct has_output_bound<L, std::void_t<decltype(std::declval<const L&>().output_bound())>> : std::true_type {};
/// The law's output_bound(), or infinity for a law that declares none.
template <typename L>
double output_bound(const L& law) {
  if constexpr (has_output_bound<L>::value)
    return law.output_bound();
  else
    return std::numeric_limits<double>::infinity();
}

/// Forward Euler on a law's own derivative: the default sampled-data update. Any number
/// of states; up to max_euler_states without a heap allocation.
inline constexpr int max_euler_states = 8;
template <typename Law>
void euler_sample(const Law& law, const LoopSignals& s, double* x, double dt) {
  const int n = law.states();
  double small[max_euler_states];
  std::vector<double> large;
  double* dx = small;
  if (n > max_euler_states) {
    large.resize(std::size_t(n));
    dx = large.data();
  }
  law.derivatives(s, x, dx);
  for (int i = 0; i < n; ++i) x[i] += dt * dx[i];
}
}  // namespace detail

}  // namespace tfc
