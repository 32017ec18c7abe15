#pragma once
/// \file
/// A point mass in space with a thrust limit (chapter 6 followers, SPEC section 8): the
/// double integrator p'' = F / m, |F| <= force_limit (the thrust vector is scaled back
/// to the limit, keeping its direction). States [x, y, z, vx, vy, vz]; a planar run keeps
/// z = 0. A quadrotor at the level of its translational dynamics is this model with its
/// thrust bound.

#include <Eigen/Core>
#include <cmath>

#include "tfc/core/error.hpp"

namespace tfc {

struct PointMass {
  double mass = 1;          ///< [kg]
  double force_limit = 10;  ///< |F| [N]

  static constexpr int states = 6;

  void check() const {
    if (!(mass > 0) || !std::isfinite(mass))
      throw InputError(ErrorCode::invalid_argument, detail::concat("point mass: mass must be > 0, got ", mass));
    if (!(force_limit > 0))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("point mass: force_limit must be > 0, got ", force_limit));
  }
  /// The factor (<= 1) that brings the force (fx, fy, fz) within the limit.
  double force_scale(double fx, double fy, double fz) const {
    const double f = std::sqrt(fx * fx + fy * fy + fz * fz);
    return f > force_limit ? force_limit / f : 1.0;
  }
  /// The double integrator within the limit: x' = A x + B F.
  Eigen::Matrix<double, 6, 6> A() const {
    Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
    a.topRightCorner<3, 3>().setIdentity();
    return a;
  }
  Eigen::Matrix<double, 6, 3> B() const {
    Eigen::Matrix<double, 6, 3> b = Eigen::Matrix<double, 6, 3>::Zero();
    b.bottomRows<3>().diagonal().setConstant(1 / mass);
    return b;
  }
  /// x' for the commanded force (clipped to the limit).
  void derivatives(const double* x, const double* force, double* dx) const {
    const double s = force_scale(force[0], force[1], force[2]) / mass;
    for (int k = 0; k < 3; ++k) {
      dx[k] = x[3 + k];
      dx[3 + k] = s * force[k];
    }
  }
};

}  // namespace tfc
