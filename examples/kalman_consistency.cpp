// Is your Kalman filter consistent? A cart pushed by white acceleration noise, its position
// read every 0.1 s by a noisy sensor, estimated by tfc::KalmanFilter: 100 Monte Carlo runs
// of the diagram on the exact engine, and the averaged NEES and NIS held against their
// 95 % chi-square bands, for the filter told the true noise and for one told Q / 100.
//   kalman_consistency [--csv FILE]   (FILE: the traces, drawn in docs/estimation.md)
#include <cstring>
#include <fstream>
#include <iostream>
#include <tfc/estimation/consistency.hpp>
#include <tfc/estimation/kalman_filter.hpp>
#include <tfc/estimation/sensor.hpp>
#include <tfc/sim/block_system.hpp>
#include <tfc/sim/engine.hpp>
#include <tfc/sim/white_noise.hpp>

int main(int argc, char** argv) {
  const double q = 1, sigma = 0.5, T = 0.1;  // acceleration noise [m^2/s^3], sensor [m], period [s]
  const Eigen::Matrix2d A = (Eigen::Matrix2d() << 0, 1, 0, 0).finished();
  const Eigen::Vector2d G(0, 1);
  const Eigen::RowVector2d C(1, 0);
  const Eigen::Matrix2d P0 = Eigen::Vector2d(1, 0.25).asDiagonal();
  const auto study = [&](double q_filter) {
    tfc::FilterSpec spec;
    spec.period = T, spec.G = G, spec.x0 = Eigen::Vector2d::Zero(), spec.P0 = P0;
    spec.QN = Eigen::MatrixXd::Constant(1, 1, q_filter);
    spec.RN = Eigen::MatrixXd::Constant(1, 1, sigma * sigma);
    const tfc::KalmanFilter filter({A, Eigen::MatrixXd(2, 0), C, Eigen::MatrixXd(1, 0), false}, spec);
    std::vector<tfc::sim::Recorder> runs;
    for (std::uint64_t seed = 1; seed <= 100; ++seed) {
      tfc::StateSpace<double, 2, 1, 2> cart(A, G, Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero());
      cart.x0 = Eigen::LLT<Eigen::Matrix2d>(P0).matrixL() *
                Eigen::Vector2d(tfc::sim::counter_normal(seed, 100, 0), tfc::sim::counter_normal(seed, 101, 0));
      tfc::sim::DiagramBuilder b;
      b.add("noise", tfc::sim::WhiteNoise(Eigen::MatrixXd::Constant(1, 1, q), T / 10, seed));
      b.add("cart", cart);
      b.add("position", tfc::StateSpace<double, 0, 2, 1>(Eigen::Matrix<double, 0, 0>(), Eigen::Matrix<double, 0, 2>(),
                                                          Eigen::Matrix<double, 1, 0>(), C));
      tfc::SensorSpec sensor;
      sensor.name = "position", sensor.channels = {{"p", sigma}}, sensor.period = T, sensor.seed = seed;
      b.add("sensor", tfc::Sensor(sensor));
      b.add("filter", filter);
      b.connect("noise.w", "cart.u");
      b.connect("cart.y", "position.u");
      b.connect("position.y", "sensor.u");
      b.connect("sensor.y", "filter.y");
      b.connect("sensor.taken", "filter.y_taken");
      for (const char* port : {"x_hat", "P", "nis", "nis_dof"}) b.export_output(std::string("filter.") + port, port);
      b.export_output("cart.y", "x");
      tfc::sim::BlockSystem system(b.build());
      tfc::sim::SimulationOptions options(0, 20, T);
      options.engine = tfc::sim::Engine::automatic;  // the exact engine: the loop is linear between ticks
      runs.push_back(tfc::sim::simulate_on_engine(system, options).table);
    }
    return tfc::consistency_of_runs(runs, 2);
  };
  const auto tuned = study(q), overconfident = study(q / 100);
  std::cout << "tuned filter: NEES in its band at " << 100 * tuned.nees.share_inside() << " % of the ticks, NIS at "
            << 100 * tuned.nis.share_inside() << " %\nQ / 100: NEES at " << 100 * overconfident.nees.share_inside()
            << " %, NIS at " << 100 * overconfident.nis.share_inside() << " %\n";
  if (argc == 3 && std::strcmp(argv[1], "--csv") == 0) {
    std::ofstream csv(argv[2]);
    csv << "t,nees,nees_q100,nees_low,nees_high,nis,nis_q100,nis_low,nis_high\n";
    for (std::size_t k = 0; k < tuned.nees.time.size(); ++k)
      csv << tuned.nees.time[k] << ',' << tuned.nees.average[k] << ',' << overconfident.nees.average[k] << ','
          << tuned.nees.band.lower << ',' << tuned.nees.band.upper << ',' << tuned.nis.average[k] << ','
          << overconfident.nis.average[k] << ',' << tuned.nis.band.lower << ',' << tuned.nis.band.upper << '\n';
    if (!csv) {
      std::cerr << "kalman_consistency: cannot write " << argv[2] << "\n";
      return 1;
    }
  }
}
