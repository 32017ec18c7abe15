#pragma once
/// \file
/// What a heading autopilot sees of its ship (tfc/systems/heading_autopilot.hpp): a compass
/// and, optionally, a yaw-rate gyro (tfc/estimation/sensor.hpp), read raw or through a
/// Kalman filter on the first-order Nomoto model x = (psi, r), x' = A x + B delta + (0, 1) w,
/// w white yaw acceleration of intensity `process_noise` (tfc/estimation/kalman_filter.hpp).
/// As a diagram: inputs "psi", "r" (the truth) and "rudder" (the commanded angle, held over
/// the filter's period); outputs "seen" (the heading and the yaw rate the law reads), the
/// readings "compass" and "gyro", and the filter's "P", "nis" and "nis_dof".

#include <optional>

#include "tfc/estimation/sensor.hpp"
#include "tfc/models/nomoto.hpp"
#include "tfc/sim/diagram.hpp"

namespace tfc {

struct HeadingSensing {
  SensorSpec compass;             ///< one channel, the heading [rad] (an angle)
  std::optional<SensorSpec> gyro; ///< one channel, the yaw rate [rad/s]; needed without a filter
  bool filter = true;             ///< a Kalman filter at the compass's period; false: the law reads the readings
  double process_noise = 1e-9;    ///< the filter's yaw-acceleration intensity [rad^2/s^3]
  double initial_heading_sigma = 0.1;  ///< the filter's initial standard deviations [rad], [rad/s]
  double initial_rate_sigma = 1e-3;
};

/// The sensors and the filter as a diagram (the file's note). Refuses a raw reading without
/// a gyro (the law needs the yaw rate) and a compass or gyro of other than one channel.
sim::Diagram heading_estimator(const HeadingSensing& s, const NomotoFirstOrder& model);

}  // namespace tfc

// Compiled once with the engines (TFC_PRECOMPILED_ENGINES, src/engines.cpp): every unit of
// the scenarios includes the heading autopilot, and the filter's build would cost each.
#if !defined(TFC_PRECOMPILED_ENGINES) || defined(TFC_INSTANTIATE_ENGINES)
#include "tfc/estimation/kalman_filter.hpp"
#ifdef TFC_INSTANTIATE_ENGINES
#define TFC_HEADING_ESTIMATOR_INLINE
#else
#define TFC_HEADING_ESTIMATOR_INLINE inline
#endif
namespace tfc {

namespace detail {

/// A pass-through of two one-value inputs as one output of two (the raw readings as the
/// law's (psi, r)); held between the sensors' ticks as they are.
class Pair final : public sim::Block {
 public:
  std::vector<sim::PortInfo> input_ports() const override { return {{"a", 1}, {"b", 1}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"y", 2}}; }
  void output(const sim::BlockContext& c, double* y) const override { y[0] = c.u[0][0], y[1] = c.u[1][0]; }
  std::optional<sim::LinearModel> linear() const override {
    return sim::LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, 2), Eigen::MatrixXd(2, 0), Eigen::MatrixXd::Identity(2, 2)};
  }
};

}  // namespace detail

TFC_HEADING_ESTIMATOR_INLINE sim::Diagram heading_estimator(const HeadingSensing& s, const NomotoFirstOrder& model) {
  const auto refuse = [](const std::string& why) { throw InputError(ErrorCode::invalid_argument, "heading sensing: " + why); };
  if (s.compass.channels.size() != 1) refuse("the compass reads one value, the heading");
  if (s.gyro && s.gyro->channels.size() != 1) refuse("the gyro reads one value, the yaw rate");
  if (!s.filter && !s.gyro) refuse("without a filter the law reads the yaw rate from a gyro: give one");
  sim::DiagramBuilder b;
  b.add("compass", Sensor(s.compass));
  b.export_input("compass.u", "psi");
  b.export_output("compass.y", "compass");
  if (s.gyro) {
    b.add("gyro", Sensor(*s.gyro));
    b.export_input("gyro.u", "r");
    b.export_output("gyro.y", "gyro");
  }
  if (!s.filter) {
    b.add("raw", detail::Pair());
    b.connect("compass.y", "raw.a");
    b.connect("gyro.y", "raw.b");
    b.export_output("raw.y", "seen");
    return b.build();
  }
  const bool gyro = s.gyro.has_value();
  Eigen::MatrixXd C = Eigen::MatrixXd::Identity(gyro ? 2 : 1, 2);
  FilterSpec f;
  f.period = s.compass.period;
  f.G = Eigen::Vector2d(0, 1);
  f.QN = Eigen::MatrixXd::Constant(1, 1, s.process_noise);
  f.RN = Eigen::MatrixXd::Zero(C.rows(), C.rows());
  f.RN(0, 0) = s.compass.channels[0].white_variance();
  if (gyro) f.RN(1, 1) = s.gyro->channels[0].white_variance();
  f.x0 = Eigen::Vector2d::Zero();
  f.P0 = Eigen::Vector2d(s.initial_heading_sigma * s.initial_heading_sigma, s.initial_rate_sigma * s.initial_rate_sigma).asDiagonal();
  f.groups = {{"compass", 1}};
  if (gyro) f.groups.push_back({"gyro", 1});
  f.angle_rows = {0};
  b.add("filter", KalmanFilter({model.A(), model.B(), C, Eigen::MatrixXd::Zero(C.rows(), 1), false}, f));
  b.export_input("filter.u", "rudder");
  b.connect("compass.y", "filter.compass");
  b.connect("compass.taken", "filter.compass_taken");
  if (gyro) {
    b.connect("gyro.y", "filter.gyro");
    b.connect("gyro.taken", "filter.gyro_taken");
  }
  b.export_output("filter.x_hat", "seen");
  b.export_output("filter.P", "P");
  b.export_output("filter.nis", "nis");
  b.export_output("filter.nis_dof", "nis_dof");
  return b.build();
}

}  // namespace tfc
#undef TFC_HEADING_ESTIMATOR_INLINE
#endif
