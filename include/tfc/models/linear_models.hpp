#pragma once
/// \file
/// The library's linear models as StateSpace blocks (tfc/core/state_space.hpp), from the
/// A and B each writes once: the Nomoto ships (input delta, output psi), the
/// spring-mass-damper (input F, output d) and the point mass within its thrust limit
/// (input F, output the position). A diagram of them is known to be linear.

#include "tfc/core/state_space.hpp"
#include "tfc/models/nomoto.hpp"
#include "tfc/models/point_mass.hpp"
#include "tfc/models/spring_mass_damper.hpp"

namespace tfc {

inline StateSpace<double, 2, 1, 1> state_space(const NomotoFirstOrder& ship) {
  return {ship.A(), ship.B(), Eigen::RowVector2d(1, 0), Eigen::Matrix<double, 1, 1>::Zero()};
}
inline StateSpace<double, 3, 1, 1> state_space(const NomotoSecondOrder& ship) {
  return {ship.A(), ship.B(), Eigen::RowVector3d(1, 0, 0), Eigen::Matrix<double, 1, 1>::Zero()};
}
inline StateSpace<double, 2, 1, 1> state_space(const SpringMassDamper& link) {
  return {link.A(), link.B(), Eigen::RowVector2d(1, 0), Eigen::Matrix<double, 1, 1>::Zero()};
}
/// Within the thrust limit (the block does not clip).
inline StateSpace<double, 6, 3, 3> state_space(const PointMass& body) {
  Eigen::Matrix<double, 3, 6> C = Eigen::Matrix<double, 3, 6>::Zero();
  C.leftCols<3>().setIdentity();
  return {body.A(), body.B(), C, Eigen::Matrix3d::Zero()};
}

}  // namespace tfc
