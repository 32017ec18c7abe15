// A closed loop in ten lines: your own plant (a cart on a spring, 2 states), an LQR
// servo designed on it, composed with tfc::sim::feedback and simulated on CVODE.
#include <iostream>
#include <tfc/tfc.hpp>
#include <tfc/sim.hpp>

int main() {
  Eigen::Matrix2d A;
  A << 0, 1, -2, -0.5;                               // m x'' = -k x - b x' + u, m = 1
  const Eigen::Vector2d B(0, 1);
  const Eigen::RowVector2d C(1, 0);                  // track the position
  const auto design = tfc::lqr_servo(A, B, C, Eigen::Vector3d(10, 1, 1).asDiagonal().toDenseMatrix(),
                                     Eigen::Matrix<double, 1, 1>::Constant(0.1));
  auto loop = tfc::sim::feedback(tfc::linear_plant(A, B, C), tfc::LqrServoLaw::from(design), 1.0);
  const auto result = tfc::sim::simulate(loop, {0, 20, 0.01});
  const auto m = tfc::sim::step_metrics(result.table.column("t"), result.table.column("y"), 0, 20, 0, 1);
  std::cout << "K = " << design.K << "\nsettling time (2 %) " << m.settling_time.value_or(-1) << " s, overshoot "
            << m.overshoot_pct << " %\n";
}
