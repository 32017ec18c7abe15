#pragma once
/// \file
/// A closed loop from parts: a plant (tfc/core/plant.hpp), a control law (tfc::Law),
/// a piecewise-constant reference, an optional first-order reference filter and an
/// actuator saturation, composed into one HybridSystem. The events come from the
/// parts: the law's relay switches are located roots, the reference's steps are
/// scheduled.
///
///   auto loop = tfc::sim::feedback(plant, law, 1.0);   // a step to 1 at t = 0
///   auto result = tfc::sim::simulate(loop, options);  (examples/closed_loop.cpp)

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "tfc/control/law.hpp"
#include "tfc/control/limits.hpp"
#include "tfc/sim/hybrid_system.hpp"
#include "tfc/sim/signals.hpp"

namespace tfc::sim {

struct FeedbackOptions {
  double limit = 0;                      ///< actuator bound +-limit on u (0: none)
  double reference_time_constant = 0;    ///< first-order filter on the reference [s] (0: none)
  std::vector<double> initial_state;     ///< of the plant; zeros when empty
  bool bumpless = true;                  ///< start the law at u = 0 (Law::rebase)
  double t_start = 0;                    ///< where the run starts (SimulationOptions::t_start)
};

template <typename Plant>
class FeedbackLoop final : public HybridSystem {
 public:
  FeedbackLoop(Plant plant, Law law, SignalPtr reference, FeedbackOptions options = {})
      : plant_(std::move(plant)), law_(std::move(law)), reference_(std::move(reference)), o_(std::move(options)) {
    if (!reference_) throw InputError(ErrorCode::invalid_argument, "feedback: no reference signal");
    if (!o_.initial_state.empty() && int(o_.initial_state.size()) != plant_.states())
      throw InputError(ErrorCode::dimension_mismatch,
                       tfc::detail::concat("feedback: the initial state has ", o_.initial_state.size(),
                                      " entries, the plant ", plant_.states(), " states"));
    if (o_.limit > 0) law_.set_limit(o_.limit);
    filtered_ = o_.reference_time_constant > 0 ? 1 : 0;
  }

  const Plant& plant() const { return plant_; }
  const Law& law() const { return law_; }

  std::size_t state_size() const override { return std::size_t(plant_.states() + filtered_ + law_.states()); }

  void initial_state(double* x) override {
    std::fill(x, x + state_size(), 0.0);
    std::copy(o_.initial_state.begin(), o_.initial_state.end(), x);
    if (filtered_) x[plant_.states()] = plant_.output(x);  // the filter starts where the plant is
    const auto s = signals(o_.t_start, x);
    if (o_.bumpless) law_.rebase(0.0, s, x + law_offset());
    law_.settle(s);
  }

  void derivatives(double t, const double* x, double* dx) const override {
    const auto s = signals(t, x);
    plant_.derivatives(x, control(s, x), dx);
    if (filtered_) dx[plant_.states()] = filter_rate(t, x);
    law_.derivatives(s, x + law_offset(), dx + law_offset());
  }

  int root_count() const override { return law_.switching() ? 1 : 0; }
  void roots(double t, const double* x, double* g) const override { g[0] = law_.switching_function(signals(t, x)); }
  int on_roots(double t, double* x, const int* crossed) override {
    int switches = crossed[0] ? law_.on_switch() : 0;
    return switches + law_.settle(signals(t, x));
  }
  double next_scheduled(double t) const override { return reference_->next_change(t); }
  int on_scheduled(double t, double* x) override { return law_.settle(signals(t, x)); }

  std::vector<std::string> output_names() const override {
    std::vector<std::string> names{"y", "r", "e", "u"};
    for (int i = 0; i < plant_.states(); ++i) names.push_back("x" + std::to_string(i + 1));
    return names;
  }
  void outputs(double t, const double* x, double* out) const override {
    const auto s = signals(t, x);
    *out++ = plant_.output(x);
    *out++ = reference_->value(t);
    *out++ = s.error;
    *out++ = control(s, x);
    std::copy(x, x + plant_.states(), out);
  }

 private:
  int law_offset() const { return plant_.states() + filtered_; }
  double filter_rate(double t, const double* x) const {
    return (reference_->value(t) - x[plant_.states()]) / o_.reference_time_constant;
  }
  /// e = r_f - y and e' = r_f' - y', with r_f the filtered reference (r itself without a
  /// filter, whose rate is 0 between its steps).
  LoopSignals signals(double t, const double* x) const {
    const double r = filtered_ ? x[plant_.states()] : reference_->value(t);
    const double r_rate = filtered_ ? filter_rate(t, x) : 0.0;
    return {r - plant_.output(x), r_rate - plant_.output_rate(x), x};
  }
  double control(const LoopSignals& s, const double* x) const {
    const double u = law_.output(s, x + law_offset());
    return o_.limit > 0 ? saturate(u, o_.limit) : u;
  }

  Plant plant_;
  Law law_;
  SignalPtr reference_;
  FeedbackOptions o_;
  int filtered_ = 0;
};

/// The closed loop of `plant` under `law` tracking `reference`.
template <typename Plant>
FeedbackLoop<Plant> feedback(Plant plant, Law law, SignalPtr reference, FeedbackOptions options = {}) {
  return FeedbackLoop<Plant>(std::move(plant), std::move(law), std::move(reference), std::move(options));
}
/// ... tracking a constant reference.
template <typename Plant>
FeedbackLoop<Plant> feedback(Plant plant, Law law, double reference, FeedbackOptions options = {}) {
  return feedback(std::move(plant), std::move(law), std::make_shared<Constant>(reference), std::move(options));
}

}  // namespace tfc::sim
