// A user's own plant, written against the plant concept (tfc/core/plant.hpp) without
// any tfc base class: a DC motor's speed, J w' = -b w + k i, L i' = -R i - k w + v.
// Designed with tfc::lqr_servo, composed with tfc::sim::feedback, simulated, and its
// settling time checked against the design's slowest pole.
#include <cmath>
#include <iostream>
#include <tfc/sim.hpp>
#include <tfc/tfc.hpp>

struct DcMotor {
  double J = 0.01, b = 0.1, k = 0.01, R = 1, L = 0.5;
  int states() const { return 2; }  // [w, i]
  void derivatives(const double* x, double v, double* dx) const {
    dx[0] = (-b * x[0] + k * x[1]) / J;
    dx[1] = (-R * x[1] - k * x[0] + v) / L;
  }
  double output(const double* x) const { return x[0]; }
  double output_rate(const double* x) const { return (-b * x[0] + k * x[1]) / J; }
  Eigen::Matrix2d A() const { return (Eigen::Matrix2d() << -b / J, k / J, -k / L, -R / L).finished(); }
  Eigen::Vector2d B() const { return {0, 1 / L}; }
};

int main() {
  const DcMotor motor;
  const auto design = tfc::lqr_servo(motor.A(), motor.B(), Eigen::RowVector2d(1, 0),
                                     Eigen::Matrix3d(Eigen::Vector3d(100, 1, 0.1).asDiagonal()),
                                     Eigen::Matrix<double, 1, 1>::Constant(0.01));
  auto loop = tfc::sim::feedback(motor, tfc::LqrServoLaw::from(design), 1.0);  // 1 rad/s
  const auto result = tfc::sim::simulate(loop, {0, 10, 0.005});
  const auto m = tfc::sim::step_metrics(result.table.column("t"), result.table.column("y"), 0, 10, 0, 1);
  double slowest = 1e9;
  for (int i = 0; i < 3; ++i) slowest = std::min(slowest, -design.poles(i).real());
  std::cout << "K = " << design.K << ", settling " << m.settling_time.value_or(-1) << " s, slowest pole "
            << slowest << "\n";
  // A 2 % band is reached within 4 / |Re p| of a dominant real pole, give or take the others.
  const bool settled = m.settling_time && *m.settling_time > 0.5 / slowest && *m.settling_time < 6 / slowest;
  const bool tracks = std::abs(result.table.column("y").back() - 1) < 1e-3;
  return settled && tracks ? 0 : 1;
}
