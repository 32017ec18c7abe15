#pragma once
/// \file
/// The virtual spring-mass-damper of a formation link (dissertation eq. 4.2-4.4):
/// m d'' = -k (d - rest) - b d' + F + w. States [d, d'].

#include <Eigen/Core>

namespace tfc {

struct SpringMassDamper {
  double m = 1, k = 1, b = 1;

  static constexpr int states() { return 2; }
  Eigen::Matrix2d A() const { return (Eigen::Matrix2d() << 0, 1, -k / m, -b / m).finished(); }
  Eigen::Vector2d B() const { return {0, 1 / m}; }

  /// x = [d, d']; force F, disturbance w, rest length of the spring.
  void derivatives(const double* x, double force, double disturbance, double rest_length,
                   double* dx) const {
    dx[0] = x[1];
    dx[1] = (-k * (x[0] - rest_length) - b * x[1] + force + disturbance) / m;
  }
  /// As a plant (tfc/core/plant.hpp): input F, output d, rest length 0, no disturbance.
  void derivatives(const double* x, double force, double* dx) const { derivatives(x, force, 0.0, 0.0, dx); }
  static double output(const double* x) { return x[0]; }
  static double output_rate(const double* x) { return x[1]; }
};

}  // namespace tfc
