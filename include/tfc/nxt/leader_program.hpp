#pragma once
/// \file
/// The leader's NXT program (dissertation Fig. 5.11): a straight line at a scheduled
/// power; the right wheel runs at that power, the left wheel at the output of a
/// steering control holding the initial heading.

#include <memory>
#include <utility>

#include "tfc/control/limits.hpp"
#include "tfc/sim/signals.hpp"

namespace tfc::nxt {

struct LeaderProgramConfig {
  double period = 0.01;                            ///< [s]
  std::shared_ptr<const sim::StepSequence> power;  ///< right-wheel power [%] over time; 0 = at rest
  double heading_gain = 100;                       ///< left-right power difference [%] per rad of heading error
  double heading = 0;                              ///< held heading [rad]
};

struct LeaderProgram {
  LeaderProgramConfig config;

  double power(double t) const { return config.power ? config.power->value(t) : 0.0; }
  /// (left, right) powers [%] at time t for the measured heading.
  std::pair<double, double> step(double t, double heading) const {
    const double p = power(t);
    if (p == 0) return {0.0, 0.0};
    // psi' = (v_right - v_left) / track: a left wheel faster by k (psi - psi_ref) turns back.
    return {saturate(p + config.heading_gain * (heading - config.heading), 100.0), saturate(p, 100.0)};
  }
};

}  // namespace tfc::nxt
