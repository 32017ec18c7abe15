// Time per CARE / LQR solve: the dissertation's fixed-size designs (n = 2, 3, 4) and random
// dynamic systems n = 10 ... 200 (n/2 inputs, Q = I, R = I), with and without the
// Kleinman refinement; Google Benchmark fits the growth of the dynamic sizes (O(n^3)
// expected).
#include <cmath>
#include <random>
#include <tfc/models/nomoto.hpp>
#include <tfc/models/spring_mass_damper.hpp>
#include <tfc/tfc.hpp>

#include "bench_main.hpp"

namespace {
tfc::CareOptions with_refinement(bool refine) {
  tfc::CareOptions o;
  o.refine = refine;
  return o;
}

template <typename MA, typename MB, typename MQ>
void add_fixed(tfc::bench::Registry& reg, const std::string& what, const MA& A, const MB& B, const MQ& Q,
               double r) {
  for (const bool refine : {true, false}) {
    reg.add("lqr_fixed/" + what + (refine ? "/kleinman" : "/plain"), [=](benchmark::State& state) {
      const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Constant(r);
      for (auto _ : state) {
        const auto d = tfc::lqr(A, B, Q, R, with_refinement(refine));
        benchmark::DoNotOptimize(d.K);
      }
      state.counters["n"] = double(MA::RowsAtCompileTime);
    })->Unit(benchmark::kMicrosecond);
  }
}

void register_all(tfc::bench::Registry& reg) {
  const tfc::SpringMassDamper link{};
  add_fixed(reg, "smd_link_n2", link.A(), link.B(), Eigen::Matrix2d(Eigen::Vector2d(1000, 10000).asDiagonal()), 5);
  const Eigen::Matrix3d q_link = Eigen::Vector3d(40, 1000, 10000).asDiagonal();
  const auto servo = tfc::lqr_servo(link.A(), link.B(), Eigen::RowVector2d(1, 0), q_link,
                                    Eigen::Matrix<double, 1, 1>::Constant(5));
  add_fixed(reg, "ch4_link_servo_n3", servo.A_aug, servo.B_aug, q_link, 5);
  const auto ship = tfc::NomotoSecondOrder::mariner();
  const Eigen::Matrix4d q_heading = Eigen::Vector4d(3, 1000, 1, 1).asDiagonal();
  const auto heading = tfc::lqr_servo(ship.A(), ship.B(), Eigen::RowVector3d(1, 0, 0), q_heading,
                                      Eigen::Matrix<double, 1, 1>::Constant(100));
  add_fixed(reg, "nomoto2_heading_servo_n4", heading.A_aug, heading.B_aug, q_heading, 100);

  for (const bool refine : {true, false}) {
    auto* b = reg.add(std::string("care_dynamic/") + (refine ? "kleinman" : "plain"), [=](benchmark::State& state) {
      const auto n = static_cast<Eigen::Index>(state.range(0));
      std::mt19937 rng(7);
      std::normal_distribution<double> normal;
      Eigen::MatrixXd A(n, n), B(n, n / 2);
      for (Eigen::Index i = 0; i < A.size(); ++i) A(i) = normal(rng) / std::sqrt(double(n));
      for (Eigen::Index i = 0; i < B.size(); ++i) B(i) = normal(rng);
      const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n), R = Eigen::MatrixXd::Identity(n / 2, n / 2);
      double residual = 0;
      for (auto _ : state) residual = tfc::care(A, B, Q, R, with_refinement(refine)).relative_residual;
      tfc::bench::require(residual < 1e-10, "CARE residual at n = " + std::to_string(n));
      state.SetComplexityN(n);
    });
    for (const int n : reg.sizes<int>({10, 50, 100, 200}, {10})) b->Arg(n);
    if (!reg.smoke) b->Complexity(benchmark::oAuto);
  }
}
}  // namespace

TFC_BENCHMARK_MAIN(register_all)
