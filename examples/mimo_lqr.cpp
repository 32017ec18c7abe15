// A MIMO loop of blocks: your own plant (a planar point mass with linear drag, 2 forces
// in, its position out), an LQR on tfc::lqr feeding back its state, composed as a diagram
// and simulated on CVODE and on the exact engine (the blocks declare their matrices, so
// the diagram is known to be linear); the two must agree to 1e-8. With --dot it also
// prints the diagram as Graphviz text.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <tfc/sim/diagram_dot.hpp>
#include <tfc/sim.hpp>
#include <tfc/tfc.hpp>

namespace {
// The largest difference between the two runs, over every recorded signal.
void report(const Eigen::MatrixXd& K, const tfc::sim::Recorder& cvode, const tfc::sim::Recorder& exact) {
  double gap = 0;
  for (const auto* name : {"position_1", "position_2", "force_1", "force_2"}) {
    const auto a = cvode.column(name), b = exact.column(name);
    for (std::size_t i = 0; i < a.size(); ++i) gap = std::max(gap, std::abs(a[i] - b[i]));
  }
  std::cout << "K =\n" << K << "\nposition at 20 s: (" << exact.column("position_1").back() << ", "
            << exact.column("position_2").back() << ") m\nCVODE against the exact engine: largest gap " << gap
            << (gap <= 1e-8 ? " (agree to 1e-8)\n" : " (DISAGREE beyond 1e-8)\n");
}
}  // namespace

int main(int argc, char** argv) {
  const double m = 2, c = 0.4;  // mass (kg), drag (N s/m)
  Eigen::MatrixXd A(4, 4), B(4, 2);  // sized at run time: the LQR is the Riccati solver compiled once
  A << 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -c / m, 0, 0, 0, 0, -c / m;  // x = (px, py, vx, vy)
  B << 0, 0, 0, 0, 1 / m, 0, 0, 1 / m;
  tfc::StateSpace<double, 4, 2, 2> plant(A, B, Eigen::Matrix<double, 2, 4>::Identity(), Eigen::Matrix2d::Zero());
  plant.x0 << 10, -5, 0, 0;
  const auto design = tfc::lqr(A, B, Eigen::MatrixXd(Eigen::Vector4d(1, 1, 0.1, 0.1).asDiagonal()), Eigen::MatrixXd::Identity(2, 2));
  tfc::sim::DiagramBuilder loop;
  loop.add("plant", plant);
  loop.add("lqr", tfc::state_feedback(design.K));
  loop.connect("plant.x", "lqr.x");
  loop.connect("lqr.u", "plant.u");
  loop.export_output("plant.y", "position");
  loop.export_output("lqr.u", "force");
  tfc::sim::BlockSystem system(loop.build());
  tfc::sim::SimulationOptions options(0, 20, 0.01);
  const auto exact = tfc::sim::simulate_exact(system, options);
  options.solver.relative_tolerance = 1e-12, options.solver.absolute_tolerance = 1e-13;
  const auto cvode = tfc::sim::simulate(system, options);
  report(design.K, cvode.table, exact.table);
  // --dot: the diagram as Graphviz text (docs/figures/mimo_lqr_diagram.png, scripts/figures.sh).
  if (argc > 1 && std::string(argv[1]) == "--dot")
    std::cout << tfc::sim::to_dot(dynamic_cast<const tfc::sim::Diagram&>(system.block()), "examples/mimo_lqr");
}
