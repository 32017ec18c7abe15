#pragma once
/// \file
/// The medium the vehicles move in: a sea current and a wind, each a mean plus a seeded
/// random part that is a smooth function of time, so that the engine integrates it as any
/// other input (no white noise, no fixed step).
/// - The current: constant plus a slow variation of each horizontal component, a
///   first-order Gauss-Markov process (Fossen, *Handbook of Marine Craft Hydrodynamics*,
///   section 8.3) of standard deviation sigma and time constant T. One realisation for the
///   whole formation: a current varies over kilometres and hours.
/// - The wind: a mean plus Dryden turbulence of MIL-F-8785C at low altitude (h < 1000 ft),
///   light, moderate or severe (W20 = 15, 30, 45 kt): sigma_w = 0.1 W20,
///   sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, L_u = L_v =
///   h / (0.177 + 0.000823 h)^1.2, L_w = h (h in ft), taken through the frozen field at the
///   airspeed V into the time-domain spectra
///   Phi_u(w) = sigma_u^2 (2 L_u / (pi V)) / (1 + (L_u w / V)^2),
///   Phi_v(w) = sigma_v^2 (L_v / (pi V)) (1 + 3 (L_v w / V)^2) / (1 + (L_v w / V)^2)^2
///   (and w's as v's). Each vehicle has a realisation of its own (a conservative choice:
///   vehicles tens of metres apart in a field of hundreds of metres see much the same gust).
/// - The waves' drift on a ship: the mean second-order force plus its slow variation (the
///   wave groups), a first-order Gauss-Markov process with a non-zero mean (Fossen, section
///   10.2), in the earth frame. The force is given, not computed from a sea state: it needs
///   the hull's drift coefficients. Each ship has a realisation of its own.
/// Each random part is a sum of sinusoids (SpectralProcess): frequencies one per band of a
/// logarithmic grid (near its centre), amplitudes sqrt(2 Phi(w) dw), phases uniform, all
/// from the seed. Its
/// variance and autocorrelation are the spectrum's to within the grid's tails (tests).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"
#include "tfc/sim/random.hpp"

namespace tfc {

/// A stationary random process of a given one-sided spectrum as a sum of sinusoids.
class SpectralProcess {
 public:
  SpectralProcess() = default;
  /// `spectrum` Phi(w) [unit^2 s/rad] on [lowest, highest] rad/s in `components` bands.
  SpectralProcess(const std::function<double(double)>& spectrum, double lowest, double highest, int components,
                  sim::Random& random) {
    const double ratio = std::pow(highest / lowest, 1.0 / components);
    double w0 = lowest;
    for (int k = 0; k < components; ++k, w0 *= ratio) {
      // At the band's geometric centre, moved by up to a tenth of the band: a jitter that
      // keeps the sum from repeating, small enough to keep the quadrature of the spectrum.
      const double w1 = w0 * ratio, w = std::sqrt(w0 * w1) * (1 + 0.1 * (ratio - 1) * (random.uniform() - 0.5));
      terms_.push_back({std::sqrt(2 * spectrum(w) * (w1 - w0)), w, 2 * pi * random.uniform()});
    }
  }
  double operator()(double t) const {
    double s = 0;
    for (const auto& k : terms_) s += k.amplitude * std::cos(k.frequency * t + k.phase);
    return s;
  }
  /// The realisation's own autocorrelation at lag tau (its time average): sum a^2/2 cos(w tau).
  double autocorrelation(double tau) const {
    double s = 0;
    for (const auto& k : terms_) s += 0.5 * k.amplitude * k.amplitude * std::cos(k.frequency * tau);
    return s;
  }
  bool empty() const { return terms_.empty(); }

 private:
  struct Term {
    double amplitude, frequency, phase;
  };
  std::vector<Term> terms_;
};

enum class Turbulence { none, light, moderate, severe };

/// MIL-F-8785C's low-altitude Dryden turbulence at an altitude: intensities and scales [m/s, m].
struct DrydenParameters {
  double sigma_u = 0, sigma_v = 0, sigma_w = 0;
  double L_u = 0, L_v = 0, L_w = 0;

  static DrydenParameters at(Turbulence level, double altitude) {
    if (level == Turbulence::none) return {};
    constexpr double ft = 0.3048, knot = 0.514444;
    const double h = std::clamp(altitude / ft, 10.0, 1000.0);  // the low-altitude model's range
    const double W20 = (level == Turbulence::light ? 15 : level == Turbulence::moderate ? 30 : 45) * knot;
    const double a = 0.177 + 0.000823 * h;
    DrydenParameters p;
    p.sigma_w = 0.1 * W20;
    p.sigma_u = p.sigma_v = p.sigma_w / std::pow(a, 0.4);
    p.L_u = p.L_v = h / std::pow(a, 1.2) * ft;
    p.L_w = h * ft;
    return p;
  }
};

struct EnvironmentConfig {
  Point3 current;                      ///< the mean current [m/s] (horizontal; z is ignored)
  double current_variation = 0;        ///< sigma of each horizontal component's slow variation [m/s]
  double current_time_constant = 600;  ///< its Gauss-Markov time constant [s]
  Point3 wind;                         ///< the mean wind [m/s]
  Turbulence turbulence = Turbulence::none;
  double turbulence_altitude = 200;    ///< [m]: MIL-F-8785C's scales and intensities here
  double turbulence_airspeed = 25;     ///< [m/s]: the frozen field is flown through at this speed
  Point3 wave_drift;                     ///< the waves' mean drift force on a ship [N] (horizontal)
  double wave_drift_variation = 0;       ///< sigma of each component's slow variation [N]
  double wave_drift_time_constant = 100; ///< its Gauss-Markov time constant [s]
  std::uint64_t seed = 1;

  void check() const {
    const auto finite = [](const Point3& p, const char* name) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw InputError(ErrorCode::invalid_argument, detail::concat("environment: ", name, " must be finite"));
    };
    finite(current, "current");
    finite(wind, "wind");
    finite(wave_drift, "wave_drift");
    if (!(wave_drift_variation >= 0) || !std::isfinite(wave_drift_variation))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("environment: wave_drift_variation must be >= 0 N, got ", wave_drift_variation));
    if (!(wave_drift_time_constant > 0) || !std::isfinite(wave_drift_time_constant))
      throw InputError(ErrorCode::invalid_argument, detail::concat("environment: wave_drift_time_constant must be > 0 s, got ",
                                                                   wave_drift_time_constant));
    if (!(current_variation >= 0) || !std::isfinite(current_variation))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("environment: current_variation must be >= 0 m/s, got ", current_variation));
    if (!(current_time_constant > 0) || !std::isfinite(current_time_constant))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("environment: current_time_constant must be > 0 s, got ", current_time_constant));
    if (!(turbulence_altitude > 0) || !std::isfinite(turbulence_altitude))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("environment: turbulence_altitude must be > 0 m, got ", turbulence_altitude));
    if (!(turbulence_airspeed > 0) || !std::isfinite(turbulence_airspeed))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("environment: turbulence_airspeed must be > 0 m/s, got ", turbulence_airspeed));
  }
};

class Environment {
 public:
  static constexpr int components = 64;  ///< sinusoids per random component

  /// For vehicles 1..`vehicles` (each its own turbulence).
  Environment(EnvironmentConfig c, int vehicles) : c_(c) {
    c_.check();
    sim::Random random(c_.seed);
    if (c_.current_variation > 0) {
      const double s2 = c_.current_variation * c_.current_variation, T = c_.current_time_constant;
      const auto markov = [=](double w) { return s2 * 2 * T / pi / (1 + w * w * T * T); };
      for (auto* p : {&current_x_, &current_y_}) *p = SpectralProcess(markov, 0.01 / T, 100 / T, components, random);
    }
    if (c_.wave_drift_variation > 0) {
      const double s2 = c_.wave_drift_variation * c_.wave_drift_variation, T = c_.wave_drift_time_constant;
      const auto markov = [=](double w) { return s2 * 2 * T / pi / (1 + w * w * T * T); };
      drifts_.resize(std::size_t(vehicles) + 1);
      for (int i = 1; i <= vehicles; ++i)
        for (auto& d : drifts_[std::size_t(i)]) d = SpectralProcess(markov, 0.01 / T, 100 / T, components, random);
    }
    if (c_.turbulence != Turbulence::none) {
      const auto d = DrydenParameters::at(c_.turbulence, c_.turbulence_altitude);
      const double V = c_.turbulence_airspeed;
      const auto longitudinal = [=](double sigma, double L) {
        return [=](double w) { return sigma * sigma * 2 * L / (pi * V) / (1 + std::pow(L * w / V, 2)); };
      };
      const auto lateral = [=](double sigma, double L) {
        return [=](double w) {
          const double x = std::pow(L * w / V, 2);
          return sigma * sigma * L / (pi * V) * (1 + 3 * x) / ((1 + x) * (1 + x));
        };
      };
      gusts_.resize(std::size_t(vehicles) + 1);
      for (int i = 1; i <= vehicles; ++i) {
        auto& g = gusts_[std::size_t(i)];
        g[0] = SpectralProcess(longitudinal(d.sigma_u, d.L_u), 0.01 * V / d.L_u, 100 * V / d.L_u, components, random);
        g[1] = SpectralProcess(lateral(d.sigma_v, d.L_v), 0.01 * V / d.L_v, 100 * V / d.L_v, components, random);
        g[2] = SpectralProcess(lateral(d.sigma_w, d.L_w), 0.01 * V / d.L_w, 100 * V / d.L_w, components, random);
      }
    }
  }

  const EnvironmentConfig& config() const { return c_; }
  /// The current at time t [m/s] (horizontal).
  Point3 current(double t) const {
    Point3 c{c_.current.x, c_.current.y, 0.0};
    if (!current_x_.empty()) c = c + Point3{current_x_(t), current_y_(t), 0.0};
    return c;
  }
  /// The wind vehicle i meets at time t [m/s]: the mean, and its gusts along the mean
  /// wind's direction (u), across it (v) and vertical (w; east along u when the mean is calm).
  Point3 wind(double t, int vehicle) const {
    if (gusts_.empty()) return c_.wind;
    const auto& g = gusts_.at(std::size_t(vehicle));
    const double h = std::hypot(c_.wind.x, c_.wind.y);
    const double cx = h > 0 ? c_.wind.x / h : 1.0, cy = h > 0 ? c_.wind.y / h : 0.0;
    const double u = g[0](t), v = g[1](t), w = g[2](t);
    return c_.wind + Point3{u * cx - v * cy, u * cy + v * cx, w};
  }
  /// The waves' drift force on ship i at time t [N] (horizontal, earth frame).
  Point3 wave_drift(double t, int vehicle) const {
    Point3 f{c_.wave_drift.x, c_.wave_drift.y, 0.0};
    if (drifts_.empty()) return f;
    const auto& d = drifts_.at(std::size_t(vehicle));
    return f + Point3{d[0](t), d[1](t), 0.0};
  }
  /// A gust component's process (0: u, 1: v, 2: w) of vehicle i, for its statistics.
  const SpectralProcess& gust(int vehicle, int component) const {
    return gusts_.at(std::size_t(vehicle))[std::size_t(component)];
  }

 private:
  EnvironmentConfig c_;
  SpectralProcess current_x_, current_y_;
  std::vector<std::array<SpectralProcess, 3>> gusts_;
  std::vector<std::array<SpectralProcess, 2>> drifts_;
};

}  // namespace tfc
