#pragma once
/// \file
/// The nonlinear models as blocks (tfc/sim/block.hpp), each with its exact linearisation
/// about any point: forward-mode automatic differentiation (Eigen's AutoDiffScalar, one
/// dual number per state and input) of the model's own derivatives, which are written
/// once for any scalar (tfc/core/scalar.hpp), so that neither an engine nor a user takes
/// differences. Each block has, as tfc::StateSpace, the input port "u" and the output
/// ports "y" (the states a loop reads) and "x" (all of them, for a state feedback):
///  - MarinerBlock (tfc/models/mariner.hpp): u = the rudder command [rad, Nomoto sign];
///    y = psi; x = [psi, r, u, v, delta, x, y].
///  - DifferentialDriveBlock (models/differential_drive.hpp): u = the left and right
///    powers [%], not clipped; y = [x, y, heading]; x = [x, y, heading, left and right rim speeds].
///  - FixedWingBlock (models/fixed_wing.hpp): u = the bank and flight-path commands
///    [rad]; y = [x, y, h]; x = [psi, bank, gamma, x, y, h].
///  - RudderLimitedShipBlock (models/rudder_limited_ship.hpp): u = the rudder command
///    [rad] and the throttle; y = [x, y, psi]; x = [psi, r, x3, x, y, surge speed].
/// Where a command is clipped the linearisation is one-sided, as the model is: the
/// derivative of the clipped command is 0 beyond its limit.

#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <array>
#include <optional>
#include <vector>

#include "tfc/models/differential_drive.hpp"
#include "tfc/models/fixed_wing.hpp"
#include "tfc/models/mariner.hpp"
#include "tfc/models/rudder_limited_ship.hpp"
#include "tfc/sim/block.hpp"

namespace tfc {

namespace detail {
/// A block of Nx states and Nu inputs on Derived's model: Derived gives
/// `template <typename T> void flow(const T* x, const T* u, T* dx) const` and the states
/// its output y reads, `static constexpr std::array<int, Ny> outputs`.
template <typename Derived, int Nx, int Nu, int Ny>
class ModelBlock : public sim::Block {
 public:
  Eigen::Matrix<double, Nx, 1> x0 = Eigen::Matrix<double, Nx, 1>::Zero();  ///< the initial state

  std::vector<sim::PortInfo> input_ports() const override { return {{"u", Nu}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"y", Ny}, {"x", Nx}}; }
  Eigen::Index state_size() const override { return Nx; }
  bool feeds_through() const override { return false; }
  void initial_state(double* x, double* /*xd*/) const override { std::copy(x0.data(), x0.data() + Nx, x); }
  void output(const sim::BlockContext& c, double* y) const override {
    for (int i = 0; i < Ny; ++i) y[i] = c.x[Derived::outputs[std::size_t(i)]];
    std::copy(c.x, c.x + Nx, y + Ny);
  }
  void derivatives(const sim::BlockContext& c, double* dx) const override { self().flow(c.x, c.u[0], dx); }

  /// The Jacobians of flow() at (c.x, c.u) by dual numbers: exact to rounding.
  std::optional<sim::LinearModel> linearisation(const sim::BlockContext& c) const override {
    using Gradient = Eigen::Matrix<double, Nx + Nu, 1>;
    using Dual = Eigen::AutoDiffScalar<Gradient>;
    std::array<Dual, Nx> x, dx;
    std::array<Dual, Nu> u;
    for (int i = 0; i < Nx; ++i) x[std::size_t(i)] = Dual(c.x[i], Nx + Nu, i);
    for (int j = 0; j < Nu; ++j) u[std::size_t(j)] = Dual(c.u[0][j], Nx + Nu, Nx + j);
    self().flow(x.data(), u.data(), dx.data());
    sim::LinearModel L{Eigen::MatrixXd(Nx, Nx), Eigen::MatrixXd(Nx, Nu), Eigen::MatrixXd::Zero(Ny + Nx, Nx),
                       Eigen::MatrixXd::Zero(Ny + Nx, Nu)};
    for (int i = 0; i < Nx; ++i) {
      const Gradient& g = dx[std::size_t(i)].derivatives();
      L.A.row(i) = g.template head<Nx>().transpose();
      L.B.row(i) = g.template tail<Nu>().transpose();
    }
    for (int i = 0; i < Ny; ++i) L.C(i, Derived::outputs[std::size_t(i)]) = 1;
    L.C.bottomRows(Nx).setIdentity();
    return L;
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
};
}  // namespace detail

/// The Mariner (tfc/models/mariner.hpp) as a block: u = the rudder command, y = psi.
class MarinerBlock final : public detail::ModelBlock<MarinerBlock, MarinerNonlinear::states(), 1, 1> {
 public:
  explicit MarinerBlock(MarinerNonlinear model = {}) : ship(model) {}
  static constexpr std::array<int, 1> outputs{MarinerNonlinear::psi};
  template <typename T>
  void flow(const T* x, const T* u, T* dx) const {
    ship.derivatives<T>(x, u[0], dx);
  }
  MarinerNonlinear ship;
};

/// The NXT tricycle (tfc/models/differential_drive.hpp) as a block: u = the wheel powers.
class DifferentialDriveBlock final : public detail::ModelBlock<DifferentialDriveBlock, DifferentialDrive::states, 2, 3> {
 public:
  explicit DifferentialDriveBlock(DifferentialDrive model = {}) : robot(model) {}
  static constexpr std::array<int, 3> outputs{0, 1, 2};
  template <typename T>
  void flow(const T* x, const T* u, T* dx) const {
    robot.derivatives<T>(x, u[0], u[1], dx);
  }
  DifferentialDrive robot;
};

/// The kinematic fixed wing (tfc/models/fixed_wing.hpp) as a block: u = the bank and
/// flight-path commands.
class FixedWingBlock final : public detail::ModelBlock<FixedWingBlock, FixedWingKinematics::states, 2, 3> {
 public:
  explicit FixedWingBlock(FixedWingKinematics model = {}) : plane(model) { plane.check(); }
  static constexpr std::array<int, 3> outputs{FixedWingKinematics::px, FixedWingKinematics::py,
                                              FixedWingKinematics::h};
  template <typename T>
  void flow(const T* x, const T* u, T* dx) const {
    plane.derivatives<T>(x, u[0], u[1], dx);
  }
  FixedWingKinematics plane;
};

/// The rudder-limited ship (tfc/models/rudder_limited_ship.hpp) as a block: u = the
/// rudder command and the throttle.
class RudderLimitedShipBlock final : public detail::ModelBlock<RudderLimitedShipBlock, RudderLimitedShip::states, 2, 3> {
 public:
  explicit RudderLimitedShipBlock(RudderLimitedShip model = {}) : ship(model) {}
  static constexpr std::array<int, 3> outputs{RudderLimitedShip::px, RudderLimitedShip::py, RudderLimitedShip::psi};
  template <typename T>
  void flow(const T* x, const T* u, T* dx) const {
    ship.derivatives<T>(x, u[0], u[1], dx);
  }
  RudderLimitedShip ship;
};

}  // namespace tfc
