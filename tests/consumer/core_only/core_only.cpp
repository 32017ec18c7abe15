// tfc::tfc alone: a PID law and a state-space plant, Eigen the only dependency.
#include <cmath>
#include <iostream>
#include <tfc/control/pid.hpp>
#include <tfc/core/state_space.hpp>

int main() {
  const tfc::Pid pid{2, 0, 0, 100};  // P only: u = 2 e
  const tfc::LoopSignals s{0.5, 0, nullptr};
  const double x[2] = {0, 0.5};  // the integral, and the derivative filter at e: no D term
  const double u = pid.output(s, x);
  std::cout << "u = " << u << "\n";
  return std::abs(u - 1.0) < 1e-12 ? 0 : 1;
}
