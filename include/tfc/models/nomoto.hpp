#pragma once
/// \file
/// Nomoto ship-steering models (dissertation section 3.1, SPEC section 1). Rudder
/// delta and heading psi in radians, yaw rate r in rad/s. Plants of the concept in
/// tfc/core/plant.hpp (input delta, output psi). Each gives A() and B(), which
/// tfc::state_space (tfc/models/linear_models.hpp) makes a StateSpace block; the
/// derivatives are the same equations written out (bit for bit the answers' arithmetic),
/// held against A and B by tests/test_models.cpp.

#include <Eigen/Core>

#include "tfc/core/scalar.hpp"

namespace tfc {

/// First-order Nomoto model T psi'' + psi' = K delta (eq. 3.9-3.11); states [psi, r].
struct NomotoFirstOrder {
  double K = 0.185;  ///< static yaw-rate gain [1/s]
  double T = 107.3;  ///< effective time constant T1 + T2 - T3 [s]

  /// Mariner class vessel: K = 0.185 1/s, T = 118 + 7.8 - 18.5 s.
  static NomotoFirstOrder mariner() { return {0.185, 118.0 + 7.8 - 18.5}; }

  static constexpr int states() { return 2; }
  Eigen::Matrix2d A() const { return (Eigen::Matrix2d() << 0, 1, 0, -1 / T).finished(); }
  Eigen::Vector2d B() const { return {0, K / T}; }

  /// x = [psi, r]; writes dx.
  void derivatives(const double* x, double delta, double* dx) const {
    dx[0] = x[1];
    dx[1] = (K * delta - x[1]) / T;
  }
  static double yaw_rate(const double* x) { return x[1]; }
  static double output(const double* x) { return x[0]; }       ///< psi (tfc/core/plant.hpp)
  static double output_rate(const double* x) { return x[1]; }  ///< r
  /// d(yaw rate)/dt, for a derivative-free sliding surface.
  double yaw_acceleration(const double* x, double delta) const { return (K * delta - x[1]) / T; }
};

/// Second-order Nomoto model r/delta = K (1 + T3 s) / ((1 + T1 s)(1 + T2 s)) in the
/// state space of eq. 3.8: x1 = psi, x2 = r, x3 = r' - b0 delta.
struct NomotoSecondOrder {
  double K = 0.185, T1 = 118.0, T2 = 7.8, T3 = 18.5;

  static NomotoSecondOrder mariner() { return {}; }
  /// A hull of the Mariner's form, `length` [m] long, at `speed` [m/s]: the Mariner's
  /// nondimensional K' = K L / U and T' = T U / L kept (L = 160.93 m, U = 7.7175 m/s), so
  /// K = K' U / length, T = T' length / U (Froude similarity).
  static NomotoSecondOrder mariner_form(double length, double speed) {
    const NomotoSecondOrder m;
    const double time = (length / speed) / (160.93 / 7.7175);
    return {m.K / time, m.T1 * time, m.T2 * time, m.T3 * time};
  }

  static constexpr int states() { return 3; }
  double a1() const { return (T1 + T2) / (T1 * T2); }
  double a2() const { return 1 / (T1 * T2); }
  double b1() const { return K / (T1 * T2); }
  double b0() const { return T3 * K / (T1 * T2); }

  Eigen::Matrix3d A() const {
    return (Eigen::Matrix3d() << 0, 1, 0, 0, 0, 1, 0, -a2(), -a1()).finished();
  }
  Eigen::Vector3d B() const { return {0, b0(), b1() - a1() * b0()}; }

  /// T: double, or a dual number (tfc/core/scalar.hpp).
  template <typename T = double>
  void derivatives(const T* x, detail::scalar_t<T> delta, T* dx) const {
    dx[0] = x[1];
    dx[1] = x[2] + b0() * delta;
    dx[2] = -a2() * x[1] - a1() * x[2] + (b1() - a1() * b0()) * delta;
  }
  static double yaw_rate(const double* x) { return x[1]; }
  static double output(const double* x) { return x[0]; }       ///< psi (tfc/core/plant.hpp)
  static double output_rate(const double* x) { return x[1]; }  ///< r
  double yaw_acceleration(const double* x, double delta) const { return x[2] + b0() * delta; }
};

}  // namespace tfc
