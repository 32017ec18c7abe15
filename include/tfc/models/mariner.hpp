#pragma once
/// \file
/// The nonlinear three-degree-of-freedom Mariner class vessel (SPEC section 7; Chislett
/// & Stroem-Tejsen 1965, planar-motion-mechanism tests): Abkowitz polynomials in the
/// non-dimensional ("prime") system, with a rudder servo. The Nomoto constants of
/// SPEC section 1 are its linearisation at service speed.
///
/// States [psi, r, u, v, delta, x, y]: heading, yaw rate, surge and sway perturbations
/// about U0, the rudder angle, position. The first two are those of the Nomoto models,
/// so the chapter 3 autopilots steer either. Rudder in the Nomoto sign (positive turns
/// to starboard, r > 0): the coefficients' own sign is the opposite, converted once in
/// `accelerations`.

#include <algorithm>
#include <array>
#include <cmath>

#include "tfc/core/angles.hpp"
#include "tfc/core/scalar.hpp"
#include "tfc/models/nomoto.hpp"

namespace tfc {

/// Hydrodynamic coefficients (x 1e-5 as in the table of SPEC section 7).
struct MarinerCoefficients {
  double m = 798, Iz = 39.2;  ///< m', I'z
  double xG = -0.023;         ///< x'G, a plain ratio (not x 1e-5)
  double Xudot = -42, Xu = -184, Xuu = -110, Xuuu = -215, Xvv = -899, Xrr = 18, Xdd = -95, Xudd = -190,
         Xrv = 798, Xvd = 93, Xuvd = 93;
  double Yvdot = -748, Yrdot = -9.354, Yv = -1160, Yr = -499, Yvvv = -8078, Yvvr = 15356, Yvu = -1160,
         Yru = -499, Yd = 278, Yddd = -90, Yud = 556, Yuud = 278, Yvdd = -4, Yvvd = 1190, Y0 = -4, Y0u = -8,
         Y0uu = -4;
  double Nvdot = 4.646, Nrdot = -43.8, Nv = -264, Nr = -166, Nvvv = 1636, Nvvr = -5483, Nvu = -264,
         Nru = -166, Nd = -139, Nddd = 45, Nud = -278, Nuud = -139, Nvdd = 13, Nvvd = -489, N0 = 3, N0u = 6,
         N0uu = 3;
};

struct MarinerNonlinear {
  double length = 160.93;       ///< L [m]
  double service_speed = 7.7175;///< U0 [m/s] (15 kn)
  MarinerCoefficients k;
  bool constant_terms = true;   ///< Y0, N0 (and their u terms): the asymmetry that turns the ship at zero rudder
  double rudder_time_constant = 1;       ///< servo [s]
  double rudder_limit = deg2rad(40);     ///< [rad]
  double rudder_rate_limit = deg2rad(5); ///< [rad/s]
  double water_density = 1025;           ///< rho [kg/m^3]: the prime system's scale of a force

  static constexpr int states() { return 7; }
  enum : int { psi, r, u, v, delta, x, y };

  /// (u', v', r') accelerations in m/s^2 and rad/s^2 for perturbations u, v, yaw rate
  /// r and rudder angle delta (Nomoto sign) — the dynamics without the servo. T: double,
  /// or a dual number for the exact linearisation (tfc/core/scalar.hpp).
  template <typename T = double>
  std::array<T, 3> accelerations(detail::scalar_t<T> du, detail::scalar_t<T> dv, detail::scalar_t<T> yaw_rate,
                                 detail::scalar_t<T> rudder) const {
    const double s = 1e-5, L = length;
    const T U = detail::hypot<T>(service_speed + du, dv);
    const T up = du / U, vp = dv / U, rp = yaw_rate * L / U, d = -rudder;
    const T X = s * (k.Xu * up + k.Xuu * up * up + k.Xuuu * up * up * up + k.Xvv * vp * vp + k.Xrr * rp * rp +
                          k.Xrv * rp * vp + k.Xdd * d * d + k.Xudd * up * d * d + k.Xvd * vp * d + k.Xuvd * up * vp * d);
    const double c = constant_terms ? 1.0 : 0.0;
    const T Y = s * (k.Yv * vp + k.Yr * rp + k.Yvvv * vp * vp * vp + k.Yvvr * vp * vp * rp + k.Yvu * vp * up +
                          k.Yru * rp * up + k.Yd * d + k.Yddd * d * d * d + k.Yud * up * d + k.Yuud * up * up * d +
                          k.Yvdd * vp * d * d + k.Yvvd * vp * vp * d + c * (k.Y0 + k.Y0u * up + k.Y0uu * up * up));
    const T N = s * (k.Nv * vp + k.Nr * rp + k.Nvvv * vp * vp * vp + k.Nvvr * vp * vp * rp + k.Nvu * vp * up +
                          k.Nru * rp * up + k.Nd * d + k.Nddd * d * d * d + k.Nud * up * d + k.Nuud * up * up * d +
                          k.Nvdd * vp * d * d + k.Nvvd * vp * vp * d + c * (k.N0 + k.N0u * up + k.N0uu * up * up));
    // Rigid body plus added mass; sway and yaw couple through a 2x2 block.
    const double m = s * k.m, xG = k.xG, Iz = s * k.Iz;
    const double m11 = m - s * k.Xudot, m22 = m - s * k.Yvdot, m23 = m * xG - s * k.Yrdot,
                 m32 = m * xG - s * k.Nvdot, m33 = Iz - s * k.Nrdot;
    const double det = m22 * m33 - m23 * m32;
    const T udot_p = X / m11, vdot_p = (m33 * Y - m23 * N) / det, rdot_p = (m22 * N - m32 * Y) / det;
    return {U * U / L * udot_p, U * U / L * vdot_p, U * U / (L * L) * rdot_p};
  }

  /// The (u', v', r') accelerations [m/s^2, rad/s^2] an external force (Fx, Fy) [N] in the
  /// body axes and a yaw moment N [N m] give: the prime system's X' = Fx / (rho/2 L^2 U^2),
  /// N' = N / (rho/2 L^3 U^2) through the same mass matrix, so that the speed cancels:
  /// u' = Fx / (rho/2 L^3 (m' - X'_udot)) (the 16 600 t ship and its added mass in surge).
  std::array<double, 3> force_accelerations(double Fx, double Fy, double N) const {
    const double s = 1e-5, L = length, q = 0.5 * water_density * L * L * L;
    const double m = s * k.m, xG = k.xG, Iz = s * k.Iz;
    const double m11 = m - s * k.Xudot, m22 = m - s * k.Yvdot, m23 = m * xG - s * k.Yrdot,
                 m32 = m * xG - s * k.Nvdot, m33 = Iz - s * k.Nrdot;
    const double det = m22 * m33 - m23 * m32, Np = N / L;
    return {Fx / (q * m11), (m33 * Fy - m23 * Np) / (q * det), (m22 * Np - m32 * Fy) / (q * L * det)};
  }

  /// Rudder servo: first order towards the (clipped) command, rate limited.
  template <typename T = double>
  T rudder_rate(detail::scalar_t<T> rudder, detail::scalar_t<T> command) const {
    const T target = detail::clip<T>(command, -rudder_limit, rudder_limit);
    return detail::clip<T>((target - rudder) / rudder_time_constant, -rudder_rate_limit, rudder_rate_limit);
  }

  static double output(const double* s) { return s[psi]; }     ///< (tfc/core/plant.hpp)
  static double output_rate(const double* s) { return s[r]; }
  /// x = [psi, r, u, v, delta, x, y]; rudder command in the Nomoto sign.
  template <typename T = double>
  void derivatives(const T* s, detail::scalar_t<T> rudder_command, T* ds) const {
    using std::cos, std::sin;
    const auto a = accelerations<T>(s[u], s[v], s[r], s[delta]);
    ds[psi] = s[r];
    ds[r] = a[2];
    ds[u] = a[0];
    ds[v] = a[1];
    ds[delta] = rudder_rate<T>(s[delta], rudder_command);
    // North-east-down: x north, y east, psi clockwise from north.
    ds[x] = (service_speed + s[u]) * cos(s[psi]) - s[v] * sin(s[psi]);
    ds[y] = (service_speed + s[u]) * sin(s[psi]) + s[v] * cos(s[psi]);
  }
  double speed(const double* s) const { return std::hypot(service_speed + s[u], s[v]); }

  /// The second-order Nomoto model of the sway-yaw dynamics linearised (central
  /// differences) at service speed, straight ahead, rudder amidships — the biases of
  /// the constant terms do not enter a linearisation.
  NomotoSecondOrder linearised_nomoto(double step = 1e-7) const {
    const auto f = [&](double dv, double dr, double dd) {
      const auto a = accelerations(0, dv, dr, dd);
      return Eigen::Vector2d(a[1], a[2]);
    };
    Eigen::Matrix2d A;
    A.col(0) = (f(step, 0, 0) - f(-step, 0, 0)) / (2 * step);
    A.col(1) = (f(0, step, 0) - f(0, -step, 0)) / (2 * step);
    const Eigen::Vector2d B = (f(0, 0, step) - f(0, 0, -step)) / (2 * step);
    // r/delta = (B_r s + A_rv B_v - A_vv B_r) / (s^2 - tr A s + det A) = K (1 + T3 s) / ((1 + T1 s)(1 + T2 s)).
    const double det = A.determinant(), sum = -A.trace() / det, product = 1 / det;
    const double K = (A(1, 0) * B(0) - A(0, 0) * B(1)) / det;
    const double root = std::sqrt(sum * sum - 4 * product);
    return {K, (sum + root) / 2, (sum - root) / 2, B(1) / (K * det)};
  }
};

}  // namespace tfc
