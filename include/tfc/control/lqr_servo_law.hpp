#pragma once
/// \file
/// The LQR servo control law (eq. 3.22-3.23): xi' = r - y, u = -Ki xi - Kx x, with an
/// optional anti-windup (SPEC section 2) by conditional integration. A control law of
/// the concept in tfc/control/control_law.hpp.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "tfc/control/control_law.hpp"

namespace tfc {

/// Single-input servo on plant states x (of any count, LoopSignals::plant).
struct LqrServoLaw : ContinuousLaw {
  double Ki = 0;          ///< gain on the integrated error (negative for a tracking servo)
  Eigen::RowVectorXd Kx;  ///< gain on the plant states
  /// Output bound +-limit (0: none). With anti_windup the integrator holds while the
  /// output is saturated and the error would drive it further into saturation.
  double limit = 0;
  bool anti_windup = false;

  /// From a design's K over [xi; x].
  template <typename Design>
  static LqrServoLaw from(const Design& d, bool anti_windup = false) {
    LqrServoLaw law;
    law.Ki = d.K(0, 0);
    law.Kx = d.K.rightCols(d.K.cols() - 1);
    law.anti_windup = anti_windup;
    return law;
  }

  int states() const { return 1; }  ///< xi
  double unsaturated(const LoopSignals& s, const double* x) const {
    double u = -Ki * x[0];
    for (Eigen::Index i = 0; i < Kx.size(); ++i) u -= Kx(i) * s.plant[i];
    return u;
  }
  double output(const LoopSignals& s, const double* x) const {
    const double u = unsaturated(s, x);
    return limit > 0 ? std::clamp(u, -limit, limit) : u;
  }
  void derivatives(const LoopSignals& s, const double* x, double* dx) const {
    const double u = unsaturated(s, x);
    // xi' = e moves u at -Ki e: winding up when that pushes a saturated u further out.
    const bool winding = anti_windup && limit > 0 && std::abs(u) > limit && u * (-Ki * s.error) > 0;
    dx[0] = winding ? 0.0 : s.error;
  }
  void sample(const LoopSignals& s, double* x, double dt) const { detail::euler_sample(*this, s, x, dt); }
  void rebase(double u, const LoopSignals& s, double* x) const {
    if (Ki == 0) return;
    const double xi0 = 0, state_feedback = unsaturated(s, &xi0);  // -Kx x
    x[0] = (state_feedback - u) / Ki;
  }
  void set_limit(double bound) { limit = bound; }
  bool affine() const { return !(limit > 0); }
};

}  // namespace tfc
