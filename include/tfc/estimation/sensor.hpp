#pragma once
/// \file
/// A sensor as a block: it samples its input every `period` and shows a reading, held
/// until its next delivery. Per channel: white noise, a constant bias, a random-walk bias,
/// a range it clips to, an angle wrapped to (-pi, pi], and quantisation (in that order).
/// Per sample: a dropout probability (the sample is lost and the last reading stays) and
/// a latency of whole periods (the sample taken at t_j is shown from t_{j+d}).
///
/// Ports: input "u" (what it measures; or the input of its `measure` function, e.g. two
/// vehicles' positions for a range and a bearing); outputs "y" (the reading) and "taken"
/// (the time its sample was taken; -infinity before the first delivery), from which a
/// filter tells a new reading from one it has used, and its age.
///
/// The noise is counter-based (sim::counter_normal of the seed, the channel and the sample's
/// index): the j-th reading is the same whoever asks, whenever. At a tick, before the
/// diagram's blocks update together, the sensor already shows that tick's delivery (its
/// output feeds through from its input there): a filter ticking with it reads z_k =
/// h(x(t_k)) + v_k, the Kalman filter's measurement, not the one a period before. Between
/// ticks the reading is a constant, so the exact engine runs a loop through it.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"
#include "tfc/sim/block.hpp"
#include "tfc/sim/random.hpp"

namespace tfc {

struct SensorChannel {
  std::string name = "y";
  double sigma = 0;      ///< white noise: its standard deviation per sample
  double bias = 0;       ///< a constant bias
  double bias_walk = 0;  ///< a random-walk bias: its standard deviation grows as bias_walk sqrt(t) [unit/sqrt(s)]
  double lowest = -std::numeric_limits<double>::infinity();   ///< the reading is clipped to [lowest, highest]
  double highest = std::numeric_limits<double>::infinity();
  bool angle = false;    ///< wrapped to (-pi, pi]
  double quantum = 0;    ///< the reading is a multiple of it (0: not quantised)

  /// The variance a filter sees per sample from the white noise and the quantisation
  /// (quantum^2 / 12, the uniform rounding error's); the biases are not white.
  double white_variance() const { return sigma * sigma + quantum * quantum / 12; }
};

struct SensorSpec {
  std::string name = "sensor";  ///< for messages
  std::vector<SensorChannel> channels;
  double period = 0;            ///< [s] between samples, > 0
  int latency = 0;              ///< whole periods between a sample and its delivery
  double dropout = 0;           ///< the probability that a sample is lost, in [0, 1)
  std::uint64_t seed = 1;
  /// Where the sensor measures a function of its input (a range and a bearing between two
  /// vehicles): its input's size and the function; none: it measures its input as it is.
  Eigen::Index input_size = 0;
  std::function<void(const double* in, double* out)> measure;
};

class Sensor final : public sim::Block {
 public:
  explicit Sensor(SensorSpec spec) : spec_(std::move(spec)) {
    const auto& s = spec_;
    const auto refuse = [&](const std::string& what) {
      throw InputError(ErrorCode::invalid_argument, "sensor '" + s.name + "': " + what);
    };
    if (s.channels.empty()) refuse("has no channel");
    if (!(s.period > 0) || !std::isfinite(s.period)) refuse(detail::concat("the period must be > 0 s, got ", s.period));
    if (s.latency < 0) refuse(detail::concat("the latency must be >= 0 periods, got ", s.latency));
    if (!(s.dropout >= 0 && s.dropout < 1)) refuse(detail::concat("the dropout probability must be in [0, 1), got ", s.dropout));
    if (s.measure && s.input_size < 1) refuse("a measure function needs its input's size");
    for (const auto& ch : s.channels) {
      const auto bad = [&](const char* key, double v) {
        refuse(detail::concat("channel '", ch.name, "': ", key, " must be finite and >= 0, got ", v));
      };
      if (!(ch.sigma >= 0) || !std::isfinite(ch.sigma)) bad("sigma", ch.sigma);
      if (!(ch.bias_walk >= 0) || !std::isfinite(ch.bias_walk)) bad("bias_walk", ch.bias_walk);
      if (!(ch.quantum >= 0) || !std::isfinite(ch.quantum)) bad("quantum", ch.quantum);
      if (!std::isfinite(ch.bias)) refuse(detail::concat("channel '", ch.name, "': the bias must be finite, got ", ch.bias));
      if (!(ch.lowest < ch.highest))
        refuse(detail::concat("channel '", ch.name, "': the range [", ch.lowest, ", ", ch.highest, "] is empty"));
    }
  }
  const SensorSpec& spec() const { return spec_; }

  std::vector<sim::PortInfo> input_ports() const override { return {{"u", spec_.measure ? spec_.input_size : m()}}; }
  std::vector<sim::PortInfo> output_ports() const override { return {{"y", m()}, {"taken", 1}}; }
  bool feeds_through() const override { return true; }  // at its ticks (see the file's note)
  double period() const override { return spec_.period; }
  /// The reading shown and its time, the walk's biases, the newest sample's index, the
  /// pipeline's head, then `latency` slots of samples on their way (reading, time).
  Eigen::Index discrete_size() const override { return (m() + 1) + m() + 2 + spec_.latency * (m() + 1); }

  void initial_state(double* /*x*/, double* xd) const override {
    std::fill(xd, xd + discrete_size(), 0.0);
    xd[m()] = none;
    xd[2 * m() + 1] = -std::numeric_limits<double>::max();  // no sample yet
    for (int k = 0; k < spec_.latency; ++k) xd[slot(k) + m()] = none;
  }
  void output(const sim::BlockContext& c, double* y) const override {
    if (!pending(c)) {
      std::copy_n(c.xd, m() + 1, y);
      return;
    }
    std::vector<double> xd(c.xd, c.xd + discrete_size());
    advance(c, xd.data());
    std::copy_n(xd.data(), m() + 1, y);
  }
  void update(const sim::BlockContext& c, double* next) const override {
    std::copy_n(c.xd, discrete_size(), next);
    advance(c, next);
  }
  void sample(const sim::BlockContext& c, double* xd) override {
    if (pending(c)) advance(c, xd);
  }
  /// Constant between its ticks.
  std::optional<sim::LinearModel> linear() const override {
    const Eigen::Index in = input_ports()[0].size;
    return sim::LinearModel{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, in), Eigen::MatrixXd(m() + 1, 0),
                            Eigen::MatrixXd::Zero(m() + 1, in)};
  }

  /// The reading of sample k from the ideal values and the bias walk's present values.
  void read(std::int64_t k, const double* ideal, const double* walk, double* reading) const {
    for (Eigen::Index i = 0; i < m(); ++i) {
      const auto& ch = spec_.channels[std::size_t(i)];
      double r = ideal[i] + ch.bias + walk[i];
      if (ch.sigma > 0) r += ch.sigma * sim::counter_normal(spec_.seed, std::uint64_t(2 * i), k);
      r = std::clamp(r, ch.lowest, ch.highest);
      if (ch.angle) r = wrap_angle(r);
      if (ch.quantum > 0) r = ch.quantum * std::round(r / ch.quantum);
      reading[i] = r;
    }
  }

 private:
  static constexpr double none = -std::numeric_limits<double>::infinity();
  Eigen::Index m() const { return Eigen::Index(spec_.channels.size()); }
  Eigen::Index slot(int k) const { return 2 * m() + 3 + k * (m() + 1); }
  std::int64_t index_at(double t) const { return std::int64_t(std::llround(t / spec_.period)); }
  /// At a tick whose sample is not taken yet.
  bool pending(const sim::BlockContext& c) const { return ticks_at(c.t) && double(index_at(c.t)) > c.xd[2 * m() + 1]; }

  /// Takes the sample of the tick at c.t and delivers the one due then.
  void advance(const sim::BlockContext& c, double* xd) const {
    const std::int64_t k = index_at(c.t);
    double* walk = xd + m() + 1;
    for (Eigen::Index i = 0; i < m(); ++i) {  // the walk's step from the last sample to this one
      const double rate = spec_.channels[std::size_t(i)].bias_walk;
      if (rate > 0 && xd[2 * m() + 1] > -std::numeric_limits<double>::max())
        walk[i] += rate * std::sqrt(double(k - std::int64_t(xd[2 * m() + 1])) * spec_.period) *
                   sim::counter_normal(spec_.seed, std::uint64_t(2 * i + 1), k);
    }
    std::vector<double> ideal(static_cast<std::size_t>(m())), sample(static_cast<std::size_t>(m() + 1));
    if (spec_.measure) spec_.measure(c.u[0], ideal.data());
    else std::copy_n(c.u[0], m(), ideal.data());
    read(k, ideal.data(), walk, sample.data());
    const bool lost = spec_.dropout > 0 && sim::counter_uniform(spec_.seed, std::uint64_t(2 * m()), k) < spec_.dropout;
    sample[std::size_t(m())] = lost ? none : double(k) * spec_.period;
    xd[2 * m() + 1] = double(k);
    if (spec_.latency > 0) {  // the oldest on its way is delivered; this one takes its slot
      const auto head = int(xd[2 * m() + 2]);
      double* s = xd + slot(head);
      std::vector<double> due(s, s + m() + 1);
      std::copy(sample.begin(), sample.end(), s);
      xd[2 * m() + 2] = double((head + 1) % spec_.latency);
      sample = std::move(due);
    }
    if (sample[std::size_t(m())] != none) std::copy(sample.begin(), sample.end(), xd);
  }

  SensorSpec spec_;
};

}  // namespace tfc
