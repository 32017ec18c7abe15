#pragma once
/// \file
/// One link of the tensegrity formation (SPEC section 4, eq. 4.2): the virtual
/// spring-mass-damper between a follower and its reference vehicle, the first-order filter
/// of its setpoint, and its own copy of the law that sets the force. The law reads the
/// link as it is or, through a network, the distance and rate last received
/// (tfc/formation/network.hpp: `seen`, null without one). States l: d, d', the filtered
/// setpoint, then the law's (any number).

#include <utility>

#include "tfc/control/law.hpp"
#include "tfc/formation/formation_config.hpp"
#include "tfc/formation/network.hpp"

namespace tfc {

class FormationLink {
 public:
  FormationLink(const FormationConfig& c, Law law)
      : plant_(c.link_dynamics),
        setpoint_time_constant_(c.setpoint_time_constant),
        rest_at_setpoint_(c.rest_at_setpoint),
        law_(std::move(law)) {}

  const Law& law() const { return law_; }

  /// l' at the setpoint, with the force w beside the law's (the disturbance, a gust).
  void derivatives(double setpoint, double w, const double* l, const LinkMeasurement* seen, double* dl) const {
    dl[2] = (setpoint - l[2]) / setpoint_time_constant_;
    double held[2];
    const auto s = signals(l, setpoint, seen, held);
    plant_.derivatives(l, law_.output(s, l + 3), w, rest_at_setpoint_ ? l[2] : 0.0, dl);
    law_.derivatives(s, l + 3, dl + 3);
  }
  /// The law's force.
  double force(double setpoint, const double* l, const LinkMeasurement* seen) const {
    double held[2];
    return law_.output(signals(l, setpoint, seen, held), l + 3);
  }
  /// Zero where the relay switches next (a switching law only).
  double switching_function(double setpoint, const double* l, const LinkMeasurement* seen) const {
    double held[2];
    return law_.switching_function(signals(l, setpoint, seen, held));
  }
  /// The located switch of the relay; returns the switches.
  int on_switch() { return law_.on_switch(); }
  /// After a jump of the signals: the relay state they ask for; returns the switches.
  int settle(double setpoint, const double* l, const LinkMeasurement* seen) {
    double held[2];
    return law_.settle(signals(l, setpoint, seen, held));
  }
  /// The law's states re-based (into l) so that its force is `force`, then settled.
  void rebase(double force, double setpoint, double* l, const LinkMeasurement* seen) {
    double held[2];
    law_.rebase(force, signals(l, setpoint, seen, held), l + 3);
    law_.settle(signals(l, setpoint, seen, held));
  }

 private:
  /// The loop on the filtered setpoint: e = l2 - d, e' = l2' - d' with
  /// l2' = (setpoint - l2) / tau; the plant states [d, d'] as the law sees them (through a
  /// network: the sample held, copied into `held`).
  LoopSignals signals(const double* l, double setpoint, const LinkMeasurement* seen, double* held) const {
    if (!seen) return {l[2] - l[0], (setpoint - l[2]) / setpoint_time_constant_ - l[1], l};
    held[0] = seen->distance;
    held[1] = seen->rate;
    return {l[2] - seen->distance, (setpoint - l[2]) / setpoint_time_constant_ - seen->rate, held};
  }

  SpringMassDamper plant_;
  double setpoint_time_constant_;
  bool rest_at_setpoint_;
  Law law_;
};

}  // namespace tfc
