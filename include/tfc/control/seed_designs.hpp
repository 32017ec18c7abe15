#pragma once
/// \file
/// The dissertation's three LQR servo designs (SPEC sections 3-5), each a plant
/// with its weights, so that apps, tests and benchmarks share one definition.

#include <array>

#include "tfc/control/lqr.hpp"
#include "tfc/models/nomoto.hpp"
#include "tfc/models/spring_mass_damper.hpp"

namespace tfc {

struct SeedDesign {
  const char* name;
  Eigen::Matrix2d A;
  Eigen::Vector2d B;
  Eigen::Vector3d q_diagonal;  ///< Q = diag over [xi; x]
  double r;

  /// LQR servo tracking the first state.
  auto solve(const CareOptions& options = {}) const {
    return lqr_servo(A, B, Eigen::RowVector2d(1, 0), Eigen::Matrix3d(q_diagonal.asDiagonal()),
                     Eigen::Matrix<double, 1, 1>::Constant(r), options);
  }
};

inline std::array<SeedDesign, 3> seed_designs() {
  const NomotoFirstOrder ship = NomotoFirstOrder::mariner();
  const SpringMassDamper link{};
  return {{
      {"ch3 heading, first-order Nomoto (Mariner)", ship.A(), ship.B(), {3, 1000, 0.1}, 100},
      {"ch4 formation link, m = k = b = 1", link.A(), link.B(), {40, 1000, 10000}, 5},
      {"ch5 NXT link, m = k = b = 1", link.A(), link.B(), {4, 100, 1000}, 6},
  }};
}

}  // namespace tfc
