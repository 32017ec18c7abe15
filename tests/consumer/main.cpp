// Designs the chapter 4 link LQR through the installed package and checks the gain.
#include <cmath>
#include <iostream>
#include <tfc/tfc.hpp>

int main() {
  Eigen::Matrix2d A;
  A << 0, 1, -1, -1;
  const Eigen::Vector2d B(0, 1);
  Eigen::RowVector2d C(1, 0);
  const Eigen::Matrix3d Q = Eigen::Vector3d(40, 1000, 10000).asDiagonal();
  const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Constant(5);
  const auto design = tfc::lqr_servo(A, B, C, Q, R);
  std::cout << "K = " << design.K << "\n";
  return std::abs(design.K(0, 1) - 20.368394) < 1e-5 ? 0 : 1;
}
