#pragma once
/// \file
/// Standard manoeuvres (rudder step, zig-zag, turning circle) run side by side on the
/// first-order Nomoto model, the second-order Nomoto model, the nonlinear Mariner and
/// the manoeuvring ship fitted to it (Norrbin's form, tfc/models/manoeuvring_ship.hpp),
/// to show where the linear models stop being trustworthy and how near the fitted one
/// stays. Each ship has its own rudder servo (the Mariner's: first order, angle and rate
/// limited) so that all see the same actuator; the Nomoto and Norrbin ships move at the
/// constant service speed. In a
/// zig-zag each ship reverses its own rudder when its heading passes +-trigger
/// (located roots).

#include <array>
#include <string>
#include <vector>

#include "tfc/models/manoeuvring_ship.hpp"
#include "tfc/models/mariner.hpp"
#include "tfc/models/nomoto.hpp"
#include "tfc/sim/hybrid_system.hpp"

namespace tfc {

enum class Manoeuvre { step, zigzag };

struct ManoeuvreConfig {
  Manoeuvre kind = Manoeuvre::step;
  double rudder = deg2rad(5);   ///< step / zig-zag rudder angle [rad] (Nomoto sign)
  double trigger = deg2rad(20); ///< zig-zag: heading at which the rudder reverses [rad]
  NomotoFirstOrder first_order = NomotoFirstOrder::mariner();
  NomotoSecondOrder second_order = NomotoSecondOrder::mariner();
  MarinerNonlinear mariner;
  ManoeuvringShip norrbin;  ///< the Mariner's form (its defaults)
};

class ManoeuvreTrial final : public sim::HybridSystem {
 public:
  static constexpr int ships = 4;
  static constexpr std::array<const char*, ships> names{"nomoto1", "nomoto2", "mariner", "norrbin"};
  static constexpr std::array<const char*, ships> titles{"Nomoto 1st order", "Nomoto 2nd order", "nonlinear Mariner",
                                                         "Norrbin, fitted"};

  explicit ManoeuvreTrial(ManoeuvreConfig config) : c_(std::move(config)) {}
  const ManoeuvreConfig& config() const { return c_; }

  // Layout: nomoto1 [psi, r, delta, x, y], nomoto2 [psi, r, x3, delta, x, y], mariner (7),
  // norrbin [psi, r, delta, x, y].
  static constexpr int offset(int ship) {
    return ship == 0 ? 0 : ship == 1 ? 5 : ship == 2 ? 11 : 11 + MarinerNonlinear::states();
  }
  static constexpr int rudder_index(int ship) {
    return offset(ship) + (ship == 0 || ship == 3 ? 2 : ship == 1 ? 3 : MarinerNonlinear::delta);
  }
  static constexpr int x_index(int ship) {
    return offset(ship) + (ship == 0 || ship == 3 ? 3 : ship == 1 ? 4 : MarinerNonlinear::x);
  }

  std::size_t state_size() const override { return 16 + MarinerNonlinear::states(); }
  void initial_state(double* x) override {
    std::fill(x, x + state_size(), 0.0);
    sign_.fill(1);
  }
  void derivatives(double, const double* x, double* dx) const override {
    const double U = c_.mariner.service_speed;
    for (int k = 0; k < ships; ++k) {
      const double* s = x + offset(k);
      double* ds = dx + offset(k);
      const double delta = x[rudder_index(k)], command = sign_[std::size_t(k)] * c_.rudder;
      if (k == 2) {
        c_.mariner.derivatives(s, command, ds);
        continue;
      }
      if (k == 0) c_.first_order.derivatives(s, delta, ds);
      else if (k == 1) c_.second_order.derivatives(s, delta, ds);
      else {
        ds[0] = s[1];
        ds[1] = c_.norrbin.yaw_acceleration(U, s[1], delta);
      }
      dx[rudder_index(k)] = c_.mariner.rudder_rate(delta, command);
      dx[x_index(k)] = U * std::cos(s[0]);
      dx[x_index(k) + 1] = U * std::sin(s[0]);
    }
  }

  int root_count() const override { return c_.kind == Manoeuvre::zigzag ? ships : 0; }
  void roots(double, const double* x, double* g) const override {
    for (int k = 0; k < ships; ++k) g[k] = x[offset(k)] - sign_[std::size_t(k)] * c_.trigger;  // psi past the trigger
  }
  int on_roots(double, double*, const int* crossed) override {
    int switches = 0;
    for (int k = 0; k < ships; ++k)
      if (crossed[k]) {
        sign_[std::size_t(k)] = -sign_[std::size_t(k)];
        ++switches;
      }
    return switches;
  }

  std::vector<std::string> output_names() const override {
    std::vector<std::string> out;
    for (const char* n : names)
      for (const char* s : {"_psi_deg", "_r_deg_s", "_rudder_deg", "_x_m", "_y_m", "_speed_m_s"})
        out.push_back(std::string(n) + s);
    return out;
  }
  void outputs(double, const double* x, double* out) const override {
    for (int k = 0; k < ships; ++k) {
      const double* s = x + offset(k);
      *out++ = rad2deg(s[0]);
      *out++ = rad2deg(s[1]);
      *out++ = rad2deg(x[rudder_index(k)]);
      *out++ = x[x_index(k)];
      *out++ = x[x_index(k) + 1];
      *out++ = k == 2 ? c_.mariner.speed(s) : c_.mariner.service_speed;
    }
  }

 private:
  ManoeuvreConfig c_;
  std::array<int, ships> sign_{1, 1, 1};
};

}  // namespace tfc
