#pragma once
/// \file
/// A fixed-wing aircraft as a point mass with gravity: the guidance model of Beard &
/// McLain, *Small Unmanned Aircraft* (ch. 9), driven by thrust T, load factor n = L / (m g)
/// and bank angle phi, with the air-relative speed V, flight-path angle gamma and heading
/// psi as states:
///   V'     = (T - D) / m - g sin(gamma)
///   gamma' = (g / V) (n cos(phi) - cos(gamma))
///   psi'   = g n sin(phi) / (V cos(gamma))
///   p'     = V (cos(gamma) cos(psi), cos(gamma) sin(psi), sin(gamma)) + wind.
/// Drag is the parabolic polar D = q S (C_Dp + k C_L^2), k = 1 / (pi e AR); lift is bounded
/// by C_L,max (stall) and the load factor by n_max; thrust by what the Aerosonde's motor
/// and propeller give at full throttle at that airspeed (Beard & McLain's propulsion model),
/// which sets the top level speed. Without commands the aircraft glides: no thrust, wings
/// level, its elevator (so its lift coefficient) where trim at its cruise speed put it,
/// until it reaches the ground.
/// The numbers are the Aerosonde's (mavsim, the book's companion code), but C_L,max, n_max
/// and the bank limit, which the book's guidance model leaves to the user (docs/future-work.md).
/// States [x, y, z, V, gamma, psi] (x east, y north, z up, psi counter-clockwise from east).

#include <algorithm>
#include <cmath>

#include "tfc/core/angles.hpp"
#include "tfc/core/error.hpp"

namespace tfc {

/// The Aerosonde's electric motor and propeller at full throttle (Beard & McLain, 2nd ed.,
/// section 4.3): the propeller's speed Omega from the balance of the motor's torque
/// K_Q ((V_in - K_V Omega) / R - i0) with the propeller's, then its thrust
/// rho (Omega / 2 pi)^2 D^4 C_T(J), both coefficients quadratic in the advance ratio
/// J = 2 pi V_a / (Omega D).
struct AircraftPropulsion {
  double battery_voltage = 44.4;  ///< V_in at full throttle [V]
  double diameter = 0.508;        ///< D [m]
  double KV = 0.0659;             ///< back-emf constant [V s/rad]
  double KQ = 0.0659;             ///< torque constant [N m/A]
  double resistance = 0.042;      ///< [ohm]
  double no_load_current = 1.5;   ///< i0 [A]
  double CQ2 = -0.01664, CQ1 = 0.004970, CQ0 = 0.005230;  ///< torque coefficient in J
  double CT2 = -0.1079, CT1 = -0.06044, CT0 = 0.09357;    ///< thrust coefficient in J

  /// The thrust at airspeed `Va` [m/s] in air of density `rho` [kg/m^3], >= 0 [N].
  double full_thrust(double Va, double rho) const {
    const double D = diameter, D3 = D * D * D, D4 = D3 * D;
    const double a = rho * D4 * D / (4 * pi * pi) * CQ0;
    const double b = rho * D4 / (2 * pi) * CQ1 * Va + KQ * KV / resistance;
    const double c = rho * D3 * CQ2 * Va * Va - KQ / resistance * battery_voltage + KQ * no_load_current;
    const double omega = (-b + std::sqrt(std::max(0.0, b * b - 4 * a * c))) / (2 * a);
    if (!(omega > 0)) return 0;
    const double J = 2 * pi * Va / (omega * D);
    return std::max(0.0, rho * omega * omega / (4 * pi * pi) * D4 * (CT2 * J * J + CT1 * J + CT0));
  }
};

struct PointMassAircraft {
  double mass = 11;                ///< [kg]
  double wing_area = 0.55;         ///< S [m^2]
  double span = 2.8956;            ///< b [m]
  double air_density = 1.2682;     ///< rho [kg/m^3]
  double gravity = 9.81;           ///< [m/s^2]
  double parasitic_drag = 0.0437;  ///< C_Dp
  double oswald = 0.9;             ///< e
  double lift_max = 1.4;           ///< C_L,max: the stall
  double load_factor_max = 3;      ///< n_max: the structure's
  double bank_limit = deg2rad(45); ///< |phi| [rad], < pi/2
  double speed_max = 35;           ///< V_ne [m/s]: never exceeded (the thrust sets the level top speed)
  double cruise_speed = 25;        ///< [m/s]: where its trim leaves the elevator of a lost aircraft
  AircraftPropulsion propulsion;

  static constexpr int states = 6;
  enum : int { px, py, pz, airspeed, gamma, psi };

  struct Command {
    double thrust = 0;       ///< [N]
    double load_factor = 0;  ///< n = L / (m g)
    double bank = 0;         ///< phi [rad], positive turns left (psi grows)
  };

  /// Throws InputError naming the first parameter out of range.
  void check() const {
    const auto positive = [](double v, const char* name) {
      if (!(v > 0) || !std::isfinite(v))
        throw InputError(ErrorCode::invalid_argument, detail::concat("aircraft: ", name, " must be > 0, got ", v));
    };
    positive(mass, "mass");
    positive(wing_area, "wing_area");
    positive(span, "span");
    positive(air_density, "air_density");
    positive(gravity, "gravity");
    positive(parasitic_drag, "parasitic_drag");
    positive(oswald, "oswald");
    positive(lift_max, "lift_max");
    positive(speed_max, "speed_max");
    positive(cruise_speed, "cruise_speed");
    if (!(load_factor_max > 1) || !std::isfinite(load_factor_max))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("aircraft: load_factor_max must be > 1 (level flight needs 1), got ", load_factor_max));
    if (!(bank_limit > 0 && bank_limit < pi / 2))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("aircraft: bank_limit must be in (0, pi/2) rad, got ", bank_limit));
    if (!(stall_speed() < speed_max))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("aircraft: the stall speed ", stall_speed(), " m/s is not below speed_max ", speed_max));
    if (!(propulsion.full_thrust(stall_speed(), air_density) > drag(stall_speed(), 1)))
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("aircraft: full thrust cannot hold level flight even at the stall speed ",
                                      stall_speed(), " m/s"));
  }

  double weight() const { return mass * gravity; }
  double induced_drag_factor() const { return wing_area / (pi * oswald * span * span); }  ///< k = 1 / (pi e AR)
  double dynamic_pressure(double V) const { return 0.5 * air_density * V * V; }
  /// The drag at airspeed V and load factor n [N].
  double drag(double V, double n) const {
    const double qS = dynamic_pressure(V) * wing_area, CL = qS > 0 ? n * weight() / qS : 0.0;
    return qS * (parasitic_drag + induced_drag_factor() * CL * CL);
  }
  /// The speed at which C_L,max holds the load factor n [m/s].
  double stall_speed(double n = 1) const {
    return std::sqrt(2 * n * weight() / (air_density * wing_area * lift_max));
  }
  /// The load factor the wing can give at V: the stall's or the structure's bound.
  double load_factor_available(double V) const {
    return std::min(load_factor_max, dynamic_pressure(V) * wing_area * lift_max / weight());
  }
  double thrust_available(double V) const { return propulsion.full_thrust(V, air_density); }
  /// The fastest level flight: full thrust against the drag, or V_ne [m/s].
  double level_top_speed() const {
    const auto excess = [&](double V) { return thrust_available(V) - drag(V, 1); };
    double lo = stall_speed(), hi = speed_max;
    if (excess(hi) >= 0) return hi;
    for (int k = 0; k < 60; ++k) (excess(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
    return lo;
  }
  /// The lift coefficient of level flight at V.
  double level_lift(double V) const { return weight() / (dynamic_pressure(V) * wing_area); }
  /// The best glide: C_L* = sqrt(C_Dp / k), where the lift-to-drag ratio is largest.
  double best_glide_lift() const { return std::sqrt(parasitic_drag / induced_drag_factor()); }
  double best_glide_ratio() const { return best_glide_lift() / (2 * parasitic_drag); }

  /// The command within the limits at airspeed V: thrust in [0, full], load factor in
  /// [0, available], bank within its limit.
  Command limited(const Command& c, double V) const {
    return {std::clamp(c.thrust, 0.0, thrust_available(V)), std::clamp(c.load_factor, 0.0, load_factor_available(V)),
            std::clamp(c.bank, -bank_limit, bank_limit)};
  }

  /// x' under the command `c` (taken as given: limit it first) in a wind [m/s].
  void derivatives(const double* x, const Command& c, const Point3& wind, double* dx) const {
    const double V = std::max(x[airspeed], 1e-3), g = x[gamma], h = x[psi];
    const double cg = std::cos(g), sg = std::sin(g);
    dx[px] = V * cg * std::cos(h) + wind.x;
    dx[py] = V * cg * std::sin(h) + wind.y;
    dx[pz] = V * sg + wind.z;
    dx[airspeed] = (c.thrust - drag(V, c.load_factor)) / mass - gravity * sg;
    dx[gamma] = gravity / V * (c.load_factor * std::cos(c.bank) - cg);
    dx[psi] = gravity * c.load_factor * std::sin(c.bank) / (V * std::max(cg, 1e-3));
  }
  /// x' without commands: it glides at level flight's lift coefficient at the cruise speed
  /// (the phugoid settles on the glide angle atan(D / L) at that coefficient), and once on
  /// the ground (z <= 0) it stays there.
  void glide(const double* x, const Point3& wind, double* dx) const {
    if (x[pz] <= 0) {
      std::fill(dx, dx + states, 0.0);
      return;
    }
    const double V = std::max(x[airspeed], 1e-3);
    derivatives(x, {0.0, dynamic_pressure(V) * wing_area * level_lift(cruise_speed) / weight(), 0.0}, wind, dx);
  }

  /// The direction of the air-relative velocity, and the normals lift acts along at zero
  /// bank (up, in the vertical plane) and at a bank of 90 degrees (to the left).
  struct Frame {
    Point3 along, up, left;
  };
  static Frame frame(double gamma_, double psi_) {
    const double cg = std::cos(gamma_), sg = std::sin(gamma_), ch = std::cos(psi_), sh = std::sin(psi_);
    return {{cg * ch, cg * sh, sg}, {-sg * ch, -sg * sh, cg}, {-sh, ch, 0.0}};
  }
};

}  // namespace tfc
