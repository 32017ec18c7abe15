#pragma once
/// \file
/// Linear filters as continuous blocks: y' = f(u, y).

namespace tfc {

/// 1 / (tau s + 1); state [y].
struct FirstOrderFilter {
  double tau = 1;
  static constexpr int states = 1;
  void derivatives(double u, const double* x, double* dx) const { dx[0] = (u - x[0]) / tau; }
  static double output(const double* x) { return x[0]; }
};

/// wn^2 / (s^2 + 2 zeta wn s + wn^2); states [y, y'].
struct SecondOrderFilter {
  double wn = 1, zeta = 1;
  static constexpr int states = 2;
  void derivatives(double u, const double* x, double* dx) const {
    dx[0] = x[1];
    dx[1] = wn * wn * (u - x[0]) - 2 * zeta * wn * x[1];
  }
  static double output(const double* x) { return x[0]; }
};

}  // namespace tfc
