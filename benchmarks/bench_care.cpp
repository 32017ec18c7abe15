// Time per Riccati solve, tfc against SLICOT on the same problems in the same run (when
// Debian's libslicot-dev is installed: SB02MD, the Schur method on the Hamiltonian, and
// SB02OD, the extended pencil with ordered QZ; both on reference LAPACK):
// - CARE, the dissertation's fixed-size designs (n = 2, 3, 4) with and without the
//   Kleinman step, and random dynamic systems n = 10 ... 200 (n/2 inputs, Q = I, R = I);
// - DARE, a fixed 5-state, 2-input system (the size of the published WPILib/Drake anchor).
// Google Benchmark fits the growth of the dynamic sizes (O(n^3) expected).
#include <cmath>
#include <random>
#include <tfc/models/nomoto.hpp>
#include <tfc/models/spring_mass_damper.hpp>
#include <tfc/tfc.hpp>

#include "bench_main.hpp"
#ifdef TFC_HAVE_SLICOT
#include "slicot.hpp"
#endif

namespace {
tfc::CareOptions with_refinement(bool refine) {
  tfc::CareOptions o;
  o.refine = refine;
  return o;
}

/// SLICOT on the same data, as dynamic matrices (what its Fortran interface takes).
void add_slicot(tfc::bench::Registry& reg, const std::string& what, const Eigen::MatrixXd& A,
                const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R, char dico, bool unit) {
#ifdef TFC_HAVE_SLICOT
  const auto set_unit = [unit](benchmark::internal::Benchmark* b) {
    if (unit) b->Unit(benchmark::kMicrosecond);
  };
  set_unit(reg.add(what + "/slicot_sb02od", [=](benchmark::State& state) {
    int info = 0;
    for (auto _ : state) info = slicot::sb02od(dico, A, B, Q, R, Eigen::MatrixXd()).info;
    tfc::bench::require(info == 0, "SB02OD solves " + what);
  }));
  if (dico == 'C') {
    const Eigen::MatrixXd G = B * R.llt().solve(B.transpose());
    set_unit(reg.add(what + "/slicot_sb02md", [=](benchmark::State& state) {
      int info = 0;
      for (auto _ : state) info = slicot::sb02md(A, G, Q).info;
      tfc::bench::require(info == 0, "SB02MD solves " + what);
    }));
  }
#else
  (void)reg, (void)what, (void)A, (void)B, (void)Q, (void)R, (void)dico, (void)unit;
#endif
}

template <typename MA, typename MB, typename MQ>
void add_fixed(tfc::bench::Registry& reg, const std::string& what, const MA& A, const MB& B, const MQ& Q,
               double r) {
  const Eigen::Matrix<double, 1, 1> R = Eigen::Matrix<double, 1, 1>::Constant(r);
  for (const bool refine : {true, false}) {
    reg.add("care_fixed/" + what + (refine ? "/tfc_kleinman" : "/tfc_plain"), [=](benchmark::State& state) {
      for (auto _ : state) {
        const auto d = tfc::lqr(A, B, Q, R, with_refinement(refine));
        benchmark::DoNotOptimize(d.K);
      }
      state.counters["n"] = double(MA::RowsAtCompileTime);
    })->Unit(benchmark::kMicrosecond);
  }
  add_slicot(reg, "care_fixed/" + what, A, B, Q, R, 'C', true);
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

  for (const int n : reg.sizes<int>({10, 50, 100, 200}, {10})) {
    std::mt19937 rng(7);
    std::normal_distribution<double> normal;
    Eigen::MatrixXd A(n, n), B(n, n / 2);
    for (Eigen::Index i = 0; i < A.size(); ++i) A(i) = normal(rng) / std::sqrt(double(n));
    for (Eigen::Index i = 0; i < B.size(); ++i) B(i) = normal(rng);
    const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n), R = Eigen::MatrixXd::Identity(n / 2, n / 2);
    const std::string what = "care_dynamic/n" + std::to_string(n);
    for (const bool refine : {true, false}) {
      reg.add(what + (refine ? "/tfc_kleinman" : "/tfc_plain"), [=](benchmark::State& state) {
        double residual = 0;
        for (auto _ : state) residual = tfc::care(A, B, Q, R, with_refinement(refine)).relative_residual;
        tfc::bench::require(residual < 1e-10, "CARE residual at n = " + std::to_string(n));
        state.counters["n"] = n;
      });
    }
    add_slicot(reg, what, A, B, Q, R, 'C', false);
  }

  // The refusal beside a solve of the same size (issue 33, CAREX 4.4's n): n - 1 random
  // states under 2 inputs and one unstable mode at 0.7 that they cannot move, rotated by a
  // random orthogonal Q, refused as not stabilisable after the attempted solve (the
  // doubling's, then the Hamiltonian's, whose verdict runs the PBH test: `diagnosis` alone);
  // beside it care_dynamic's recipe at that n (n/2 inputs), solved. (With 2 inputs a random pair of
  // this size is too ill-conditioned to solve: its stable subspace is not a graph.)
  for (const int n : reg.sizes<int>({421}, {40})) {
    std::mt19937 rng(11);
    std::normal_distribution<double> normal;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, 2), M(n, n);
    for (Eigen::Index i = 0; i < n - 1; ++i)
      for (Eigen::Index j = 0; j < n - 1; ++j) A(i, j) = normal(rng) / std::sqrt(double(n));
    for (Eigen::Index i = 0; i < n - 1; ++i) A(i, n - 1) = normal(rng), B(i, 0) = normal(rng), B(i, 1) = normal(rng);
    A(n - 1, n - 1) = 0.7;
    for (Eigen::Index i = 0; i < M.size(); ++i) M(i) = normal(rng);
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(M).householderQ();
    const Eigen::MatrixXd Ar = Q * A * Q.transpose(), Br = Q * B;
    const std::string what = "care_refusal/n" + std::to_string(n);
    reg.add(what + "/refused", [=](benchmark::State& state) {
      bool refusal = false;
      for (auto _ : state) {
        try {
          tfc::care(Ar, Br, Eigen::MatrixXd::Identity(n, n), Eigen::Matrix2d::Identity());
        } catch (const tfc::RiccatiError& e) {
          refusal = e.code() == tfc::ErrorCode::not_stabilisable;
        }
      }
      tfc::bench::require(refusal, "the unstabilisable pair is refused as such, n = " + std::to_string(n));
    });
    reg.add(what + "/diagnosis", [=](benchmark::State& state) {  // the PBH test alone
      std::size_t modes = 0;
      for (auto _ : state)
        modes = tfc::detail::uncontrollable_modes<double>(Ar, Br, true, tfc::default_rank_tolerance<double>(n)).size();
      tfc::bench::require(modes == 1, "the PBH test names the one hidden mode, n = " + std::to_string(n));
    });
    Eigen::MatrixXd As(n, n), Bs(n, n / 2);
    for (Eigen::Index i = 0; i < As.size(); ++i) As(i) = normal(rng) / std::sqrt(double(n));
    for (Eigen::Index i = 0; i < Bs.size(); ++i) Bs(i) = normal(rng);
    reg.add(what + "/solve_same_size", [=](benchmark::State& state) {
      double residual = 1;
      for (auto _ : state)
        residual = tfc::care(As, Bs, Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(n / 2, n / 2)).relative_residual;
      tfc::bench::require(residual < 1e-10, "CARE residual, n = " + std::to_string(n));
    });
  }

  // DARE, 5 states and 2 inputs, fixed size: a lightly damped sampled plant.
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  Eigen::Matrix<double, 5, 5> A;
  Eigen::Matrix<double, 5, 2> B;
  for (Eigen::Index i = 0; i < A.size(); ++i) A(i) = 0.45 * normal(rng);
  for (Eigen::Index i = 0; i < B.size(); ++i) B(i) = normal(rng);
  const Eigen::Matrix<double, 5, 5> Q = Eigen::Matrix<double, 5, 5>::Identity();
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity();
  for (const bool refine : {true, false}) {
    reg.add(std::string("dare_fixed/n5_m2") + (refine ? "/tfc_hewer" : "/tfc_plain"), [=](benchmark::State& state) {
      double residual = 0;
      for (auto _ : state) residual = tfc::dare(A, B, Q, R, with_refinement(refine)).relative_residual;
      tfc::bench::require(residual < 1e-10, "DARE residual, n = 5");
    })->Unit(benchmark::kMicrosecond);
  }
  add_slicot(reg, "dare_fixed/n5_m2", A, B, Q, R, 'D', true);
}
}  // namespace

TFC_BENCHMARK_MAIN(register_all)
