// Time per CARE solve: fixed sizes n = 2, 3, 4 and dynamic n = 10 ... 200, with and
// without the Kleinman refinement; prints a Markdown table and the growth exponent.
#include <cmath>
#include <cstdio>
#include <random>
#include <tfc/models/nomoto.hpp>
#include <tfc/models/spring_mass_damper.hpp>
#include <tfc/tfc.hpp>

#include "timing.hpp"

namespace {
// Times one fixed-size design with and without the Kleinman step.
template <typename MA, typename MB, typename MQ>
void fixed_row(const char* what, const MA& A, const MB& B, const MQ& Q, double r) {
  const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Constant(r);
  tfc::CareOptions plain;
  plain.refine = false;
  double sink = 0;
  const auto refined = tfc::bench::time_call([&] { sink += tfc::lqr(A, B, Q, R).K(0); });
  const auto unrefined = tfc::bench::time_call([&] { sink += tfc::lqr(A, B, Q, R, plain).K(0); });
  std::printf("| %3d | fixed   | %10.2f us | %10.2f us | %s\n", int(MA::RowsAtCompileTime),
              refined.median_s * 1e6, unrefined.median_s * 1e6, what);
  if (sink == 12345.678) std::puts("");
}
}  // namespace

int main() {
  std::mt19937 rng(7);
  std::puts("CARE / LQR solve time, median of 21 batches (fixed: the dissertation's designs; dynamic: random A, n/2 inputs, Q = I, R = I)\n");
  std::puts("|   n | sizes   | with Kleinman | without      |");
  std::puts("|----:|---------|--------------:|-------------:|");
  const tfc::SpringMassDamper link{};
  fixed_row("spring-mass-damper link", link.A(), link.B(), Eigen::Matrix2d(Eigen::Vector2d(1000, 10000).asDiagonal()), 5);
  const auto servo = tfc::lqr_servo(link.A(), link.B(), Eigen::RowVector2d(1, 0),
                                    Eigen::Matrix3d(Eigen::Vector3d(40, 1000, 10000).asDiagonal()),
                                    Eigen::Matrix<double, 1, 1>::Constant(5));
  fixed_row("ch4 link servo (3-state LQR)", servo.A_aug, servo.B_aug,
            Eigen::Matrix3d(Eigen::Vector3d(40, 1000, 10000).asDiagonal()), 5);
  const auto ship = tfc::NomotoSecondOrder::mariner();
  const auto heading = tfc::lqr_servo(ship.A(), ship.B(), Eigen::RowVector3d(1, 0, 0),
                                      Eigen::Matrix4d(Eigen::Vector4d(3, 1000, 1, 1).asDiagonal()),
                                      Eigen::Matrix<double, 1, 1>::Constant(100));
  fixed_row("second-order Nomoto heading servo", heading.A_aug, heading.B_aug,
            Eigen::Matrix4d(Eigen::Vector4d(3, 1000, 1, 1).asDiagonal()), 100);
  std::vector<std::pair<int, double>> dynamic;
  for (int n : {10, 50, 100, 200}) {
    std::normal_distribution<double> normal;
    Eigen::MatrixXd A(n, n), B(n, n / 2);
    for (Eigen::Index i = 0; i < A.size(); ++i) A(i) = normal(rng) / std::sqrt(double(n));
    for (Eigen::Index i = 0; i < B.size(); ++i) B(i) = normal(rng);
    const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n), R = Eigen::MatrixXd::Identity(n / 2, n / 2);
    tfc::CareOptions plain;
    plain.refine = false;
    const int batches = n >= 100 ? 5 : 11;
    const auto refined = tfc::bench::time_call([&] { tfc::care(A, B, Q, R); }, batches);
    const auto unrefined = tfc::bench::time_call([&] { tfc::care(A, B, Q, R, plain); }, batches);
    std::printf("| %3d | dynamic | %10.2f ms | %10.2f ms |\n", n, refined.median_s * 1e3,
                unrefined.median_s * 1e3);
    dynamic.emplace_back(n, refined.median_s);
  }
  const double exponent = std::log(dynamic.back().second / dynamic[1].second) /
                          std::log(double(dynamic.back().first) / dynamic[1].first);
  std::printf("\ngrowth exponent from n = 50 to 200: %.2f (O(n^3) is 3)\n", exponent);
  return 0;
}
