#pragma once
/// \file
/// The open loop of any tfc::Law on a linear plant x' = A x + B u, y = C x, regulating y
/// to 0 (e = -y, e' = -C x'), broken at the plant's input: L(s) from an input v injected
/// there to -u, so that 1 + L is the return difference (tfc/control/margins.hpp). The law
/// is linearised about the origin by differences of its output and its states'
/// derivatives, so that a saturating law is taken inside its linear range (a boundary-layer
/// SMC inside its layer). A relay has no linear loop: its output does not move with e.

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <optional>

#include "tfc/control/law.hpp"
#include "tfc/control/margins.hpp"
#include "tfc/sim/affine_map.hpp"

namespace tfc {

/// L(jw) of `law` on (A, B, C) (B a column, C a row, C B = 0; any number of states).
inline FrequencyResponse law_loop(const Law& law, const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                                  const Eigen::RowVectorXd& C) {
  const int n = int(A.rows()), N = n + law.states();
  if (A.cols() != n || B.size() != n || C.size() != n)
    throw InputError(ErrorCode::dimension_mismatch,
                     detail::concat("law_loop: A is ", A.rows(), " x ", A.cols(), ", B has ", B.size(), " rows, C ",
                                    C.size(), " columns"));
  if ((C * B)(0) != 0)
    throw InputError(ErrorCode::invalid_argument, "law_loop: needs C B = 0 (the law's e' reads the plant's states alone)");
  if (law.switching())
    throw InputError(ErrorCode::invalid_argument,
                     "law_loop: a switching law (a relay) has no linear loop to take margins of");
  // z = [x; law states], input v at the plant: x' = A x + B (u(z) + v).
  const auto signals = [&](const double* z, Eigen::VectorXd& xdot_free) {
    const Eigen::Map<const Eigen::VectorXd> x(z, n);
    xdot_free = A * x;  // the law's e' reads C x' with the loop broken: the plant's own motion
    return LoopSignals{-(C * x)(0), -(C * xdot_free)(0), z};
  };
  const auto output = [&](const double* z, double* u) {
    Eigen::VectorXd free;
    *u = law.output(signals(z, free), z + n);
  };
  const auto closed = [&](const double* z, double* dz) {
    Eigen::VectorXd free;
    const auto s = signals(z, free);
    Eigen::Map<Eigen::VectorXd>(dz, n) = free;  // the input enters through B alone
    law.derivatives(s, z + n, dz + n);
  };
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(N);
  Eigen::MatrixXd F(N, N);
  Eigen::RowVectorXd K(N);
  sim::difference_jacobian(closed, zero.data(), N, F.data());
  const double h = 1e-7;  // within any law's linear range
  for (int j = 0; j < N; ++j) {
    Eigen::VectorXd up = zero, down = zero;
    up(j) = h;
    down(j) = -h;
    double u_up, u_down;
    output(up.data(), &u_up);
    output(down.data(), &u_down);
    K(j) = (u_up - u_down) / (2 * h);
  }
  // Open at the input: z' = F z + [B; 0] v, and the loop returns -u = -K z.
  Eigen::VectorXd G = Eigen::VectorXd::Zero(N);
  G.head(n) = B;
  return loop_response(F, G, -K);
}

/// The limit cycle a relay of amplitude U sets up on the linear part L(s) of its loop, by
/// the describing function of the ideal relay, N(a) = 4 U / (pi a): where L's phase reaches
/// -180 deg (with a delay, L e^{-j w tau}), at the amplitude a = 4 U |L(j w)| / pi of the
/// relay's input. None where the phase never reaches -180 deg (the chatter is then the
/// hysteresis's and the integrator's, not the loop's).
struct LimitCycle {
  double frequency = 0;  ///< [rad/s]
  double amplitude = 0;  ///< of the relay's input (the sliding variable)
};
inline std::optional<LimitCycle> relay_limit_cycle(const FrequencyResponse& L, double amplitude, double delay = 0,
                                                   double w_min = 1e-3, double w_max = 1e6) {
  const auto m = margins(L, delay, w_min, w_max);
  if (!std::isfinite(m.gain_margin)) return std::nullopt;
  return LimitCycle{m.phase_crossover, 4 * amplitude / (pi * m.gain_margin)};
}

/// The linear part a sliding-mode relay sees on the plant (A, B, C): its surface
/// lambda e + beta e' through the relay's filter, if it has one, on the plant (C B = 0).
inline FrequencyResponse relay_linear_part(const RelaySmc& smc, const Eigen::MatrixXd& A, const Eigen::VectorXd& B,
                                           const Eigen::RowVectorXd& C) {
  const auto G = loop_response(A, B, C);
  return [G, smc](double w) {
    const std::complex<double> s(0, w);
    std::complex<double> L = (smc.surface.lambda + smc.surface.beta * s) * G(w);
    if (smc.filter) L *= smc.filter->wn * smc.filter->wn / (s * s + 2 * smc.filter->zeta * smc.filter->wn * s +
                                                            smc.filter->wn * smc.filter->wn);
    return L;
  };
}

}  // namespace tfc
