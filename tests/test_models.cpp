// Linear plant models against the dissertation's equations.
#include <tfc/models/nomoto.hpp>
#include <tfc/control/seed_designs.hpp>
#include <tfc/models/spring_mass_damper.hpp>

#include "test_helpers.hpp"

TEST_CASE("second-order Nomoto: eq. 3.8 has the transfer function of eq. 3.1") {
  const auto ship = tfc::NomotoSecondOrder::mariner();
  // r/delta at s: C2 (sI - A)^-1 B with C2 = [0 1 0]; compare with K(1+T3 s)/((1+T1 s)(1+T2 s)).
  for (double w : {1e-3, 1e-2, 0.1, 1.0}) {
    const std::complex<double> s(0, w);
    const Eigen::Matrix3cd M = s * Eigen::Matrix3cd::Identity() - ship.A().cast<std::complex<double>>();
    const std::complex<double> r = M.partialPivLu().solve(ship.B().cast<std::complex<double>>())(1);
    const std::complex<double> expected =
        ship.K * (1.0 + ship.T3 * s) / ((1.0 + ship.T1 * s) * (1.0 + ship.T2 * s));
    CHECK(std::abs(r - expected) <= 1e-12 * std::abs(expected));
  }
}

TEST_CASE("first-order Nomoto: T = T1 + T2 - T3 and the steady turn rate K delta") {
  const auto ship = tfc::NomotoFirstOrder::mariner();
  CHECK(ship.T == Approx(107.3));
  double dx[2];
  const double x[2] = {0, ship.K * 0.1};
  ship.derivatives(x, 0.1, dx);
  CHECK(dx[0] == Approx(ship.K * 0.1));
  CHECK(dx[1] == Approx(0).margin(1e-15));
}

TEST_CASE("spring-mass-damper: equilibrium at the rest length plus (F + w) / k") {
  const tfc::SpringMassDamper link{};
  double dx[2];
  const double x[2] = {26 + 0.5, 0};
  link.derivatives(x, 0.3, 0.2, 26, dx);
  CHECK(dx[0] == 0);
  CHECK(dx[1] == Approx(0).margin(1e-15));
}
