#pragma once
/// \file
/// The LQR servo control law (eq. 3.22-3.23): xi' = r - y, u = -Ki xi - Kx x.

#include <Eigen/Core>

namespace tfc {

/// Single-input, single-output servo with plant states x (of any count).
struct LqrServoLaw {
  double Ki = 0;              ///< gain on the integrated error (negative for a tracking servo)
  Eigen::RowVectorXd Kx;      ///< gain on the plant states
  static constexpr int states = 1;  ///< xi

  /// From a design's K over [xi; x].
  template <typename Design>
  static LqrServoLaw from(const Design& d) {
    return {d.K(0, 0), d.K.rightCols(d.K.cols() - 1)};
  }
  double output(double xi, const double* x) const {
    double u = -Ki * xi;
    for (Eigen::Index i = 0; i < Kx.size(); ++i) u -= Kx(i) * x[i];
    return u;
  }
  static void derivatives(double error, double* dxi) { dxi[0] = error; }
};

}  // namespace tfc
