#pragma once
/// \file
/// Planar kinematics of eq. 3.24: x' = v cos psi, y' = v sin psi, constant speed v.

#include <cmath>

namespace tfc {

struct PlanarKinematics {
  double speed = 1;  ///< [m/s]
  static constexpr int states = 2;  ///< [x, y]
  void derivatives(double psi, double* dx) const {
    dx[0] = speed * std::cos(psi);
    dx[1] = speed * std::sin(psi);
  }
};

}  // namespace tfc
