// The nonlinear Mariner against the known behaviour of SPEC section 7, the chapter 3
// designs on it, and the chattering-free sliding modes (boundary layer, super-twisting)
// against the relay.
#include <tfc/io/run.hpp>
#include <tfc/models/manoeuvring_ship.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_mariner {

namespace {

/// The Mariner with its rudder servo commanded to a fixed angle.
class FixedRudder final : public tfc::sim::HybridSystem {
 public:
  FixedRudder(tfc::MarinerNonlinear ship, double rudder) : ship_(ship), rudder_(rudder) {}
  std::size_t state_size() const override { return tfc::MarinerNonlinear::states(); }
  void initial_state(double* x) override { std::fill(x, x + state_size(), 0.0); }
  void derivatives(double, const double* x, double* dx) const override { ship_.derivatives(x, rudder_, dx); }
  std::vector<std::string> output_names() const override { return {"psi", "r", "x", "y", "speed", "delta"}; }
  void outputs(double, const double* x, double* out) const override {
    using M = tfc::MarinerNonlinear;
    const double values[] = {x[M::psi], x[M::r], x[M::x], x[M::y], ship_.speed(x), x[M::delta]};
    std::copy(std::begin(values), std::end(values), out);
  }

 private:
  tfc::MarinerNonlinear ship_;
  double rudder_;
};

tfc::sim::Recorder turn(const tfc::MarinerNonlinear& ship, double rudder_deg, double t_end) {
  FixedRudder system(ship, tfc::deg2rad(rudder_deg));
  tfc::sim::SimulationOptions o;
  o.t_end = t_end;
  o.output_interval = 0.5;
  o.solver.relative_tolerance = 1e-8;
  o.solver.absolute_tolerance = 1e-10;
  return tfc::sim::simulate(system, o).table;
}

nlohmann::json run(const std::string& name) {
  const auto scenario = tfc::io::read_scenario(tfc::paths::scenario(name));
  const auto dir = tfc_test::scratch_dir(name) / "out";
  const auto summary = tfc::io::run_scenario(scenario, dir, false);
  CHECK(std::filesystem::exists(dir / "timeseries.csv"));
  CHECK(std::filesystem::exists(dir / "summary.json"));
  return summary["metrics"];
}
double worst(const nlohmann::json& steps, const char* key) {
  double w = 0;
  for (const auto& s : steps) w = std::max(w, s[key].is_number() ? s[key].get<double>() : 1e9);
  return w;
}
}  // namespace

TEST_CASE("Mariner linearised at service speed: K = 0.185, T1 = 118.0, T2 = 7.76, T3 = 18.53") {
  const auto nomoto = tfc::MarinerNonlinear{}.linearised_nomoto();
  CHECK(nomoto.K == Approx(0.185).margin(0.0005));
  CHECK(nomoto.T1 == Approx(118.0).margin(0.05));
  CHECK(nomoto.T2 == Approx(7.76).margin(0.005));
  CHECK(nomoto.T3 == Approx(18.53).margin(0.005));
}

TEST_CASE("Mariner: an external force accelerates its 17 000 t and added mass as the prime system says") {
  const tfc::MarinerNonlinear ship{};
  const auto& k = ship.k;
  const double q = 0.5 * 1025 * std::pow(160.93, 3);  // rho/2 L^3: 2.136e9 kg
  CHECK(1e-5 * k.m * q == Approx(17045e3).epsilon(1e-3));  // the displacement, 17 045 t
  const auto surge = ship.force_accelerations(1e6, 0, 0);
  CHECK(surge[0] == Approx(1e6 / (q * 1e-5 * (k.m - k.Xudot))).epsilon(1e-12));
  CHECK(surge[1] == 0);
  CHECK(surge[2] == 0);
  // A sway force and a yaw moment through the sway-yaw mass block: M [v'; L r'] = [Fy; N/L] / q.
  const double Fy = 2e5, N = 3e7;
  const auto a = ship.force_accelerations(0, Fy, N);
  const double m = 1e-5 * k.m;
  const double m22 = m - 1e-5 * k.Yvdot, m23 = m * k.xG - 1e-5 * k.Yrdot, m32 = m * k.xG - 1e-5 * k.Nvdot,
               m33 = 1e-5 * (k.Iz - k.Nrdot), L = ship.length;
  CHECK(q * (m22 * a[1] + m23 * L * a[2]) == Approx(Fy).epsilon(1e-12));
  CHECK(q * (m32 * a[1] + m33 * L * a[2]) == Approx(N / L).epsilon(1e-12));
}

TEST_CASE("Mariner: the constant terms turn it at 0.17 deg/s with zero rudder") {
  const auto table = turn({}, 0, 3000);
  CHECK(tfc::rad2deg(table.column("r").back()) == Approx(0.17).margin(0.005));
}

TEST_CASE("Mariner without the constant terms: steady yaw-rate gain 0.185 (0.1 deg), 0.156 (1 deg), 0.078 (5 deg)") {
  tfc::MarinerNonlinear ship;
  ship.constant_terms = false;
  for (const auto& [rudder, gain] : {std::pair{0.1, 0.185}, {1.0, 0.156}, {5.0, 0.078}}) {
    const double plus = turn(ship, rudder, 3000).column("r").back(), minus = turn(ship, -rudder, 3000).column("r").back();
    INFO("rudder " << rudder << " deg: r = " << plus << ", " << minus);
    CHECK(plus / tfc::deg2rad(rudder) == Approx(gain).margin(0.001));
    CHECK(minus == Approx(-plus).epsilon(1e-9));  // symmetric without the constant terms
  }
}

TEST_CASE("Mariner 35 deg turning circle: tactical diameter about 1 km, speed down to about 6.0 m/s") {
  const auto table = turn({}, 35, 1500);
  const auto psi = table.column("psi"), y = table.column("y"), speed = table.column("speed"),
             delta = table.column("delta");
  double tactical = 0;
  for (std::size_t i = 0; i < psi.size() && tactical == 0; ++i)
    if (psi[i] >= tfc::pi) tactical = y[i];
  INFO("tactical diameter " << tactical << " m, final speed " << speed.back() << " m/s");
  CHECK(tactical == Approx(1030).margin(60));
  CHECK(speed.back() == Approx(6.0).margin(0.1));
  // The servo: 5 deg/s up to the command, never past 40 deg.
  CHECK(tfc::rad2deg(delta[2]) == Approx(5).margin(0.05));  // 1 s at the rate limit
  CHECK(tfc::rad2deg(delta.back()) == Approx(35).margin(1e-6));
}

TEST_CASE("Chapter 3 designs on the nonlinear Mariner: every scenario runs, the LQR servo still settles") {
  const auto lqr = run("mariner_heading_lqr");
  CHECK(worst(lqr["steps"], "settling_time_s") < 125);
  CHECK(worst(lqr["steps"], "overshoot_pct") < 5);
  CHECK(worst(lqr["steps"], "steady_state_error_deg") < 0.2);
  CHECK(lqr["max_abs_rudder_actual_deg"].get<double>() <= 40 + 1e-9);
  // The PD (I = 0) keeps the constant terms' bias as a steady error; the relay SMC,
  // behind a 5 deg/s servo, limit-cycles instead of sliding.
  CHECK(worst(run("mariner_heading_pd")["steps"], "steady_state_error_deg") > 0.5);
  const auto smc = run("mariner_heading_smc");
  CHECK(worst(smc["steps"], "steady_state_error_deg") > 0.5);
  for (const char* name : {"mariner_waypoint_smc", "mariner_waypoint_pd", "mariner_waypoint_lqr"})
    CHECK(run(name)["all_waypoints_reached"].get<bool>());
}

TEST_CASE("Boundary-layer and super-twisting SMC: rudder variation 10x below the relay's, settling within 20 %", "[long]") {
  const auto relay = run("ch3_heading_smc");
  const double relay_tv = relay["rudder_command_total_variation_deg"], relay_settling = worst(relay["steps"], "settling_time_s");
  CHECK(relay_tv == Approx(2 * 45 * relay["relay_switches"].get<double>()));
  for (const char* name : {"ch3_heading_smc_bl", "ch3_heading_smc_st"}) {
    const auto m = run(name);
    INFO(name << ": " << m.dump());
    CHECK(m["rudder_command_total_variation_deg"].get<double>() * 10 <= relay_tv);
    CHECK(worst(m["steps"], "settling_time_s") <= 1.2 * relay_settling);
    CHECK(worst(m["steps"], "overshoot_pct") < 2);
  }
  // On the nonlinear ship both still reach every setpoint.
  for (const char* name : {"mariner_heading_smc_bl", "mariner_heading_smc_st"}) {
    const auto m = run(name);
    INFO(name << ": " << m.dump());
    for (const auto& step : m["steps"]) CHECK(step["settling_time_s"].is_number());
    CHECK(worst(m["steps"], "steady_state_error_deg") < 0.2);
  }
}

TEST_CASE("SMC variant keys are checked") {
  const auto file = tfc::paths::scenario("ch3_heading_smc_bl");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(file, {"controller.variant=\"twisting\""}), tfc::ErrorCode::scenario,
                    "'twisting' is not one of: relay, boundary_layer, super_twisting");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(file, {"controller.layer_deg=0"}), tfc::ErrorCode::scenario,
                    "controller.layer_deg");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(file, {"controller.hysteresis_deg=0.1"}), tfc::ErrorCode::scenario,
                    "key 'controller.hysteresis_deg': unknown key");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(tfc::paths::scenario("mariner_heading_lqr"), {"ship.servo_rate_limit_deg_s=0"}),
                    tfc::ErrorCode::scenario, "ship.servo_rate_limit_deg_s");
}

TEST_CASE("Manoeuvres side by side: the Nomoto models hold for small rudder only") {
  const auto run_manoeuvre = [](const std::string& name) {
    const auto dir = tfc_test::scratch_dir(name) / "out";
    const auto summary = tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario(name)), dir, false);
    CHECK(std::filesystem::exists(dir / "timeseries.csv"));
    return summary["metrics"];
  };
  const auto small = run_manoeuvre("mariner_step_1deg")["ships"];
  CHECK(small["nomoto1"]["yaw_rate_gain_1_s"].get<double>() == Approx(0.185).margin(1e-4));
  CHECK(small["nomoto2"]["yaw_rate_gain_1_s"].get<double>() == Approx(0.185).margin(1e-4));
  CHECK(small["mariner"]["yaw_rate_gain_1_s"].get<double>() == Approx(0.156).margin(0.002));
  // The gain falls as the rudder grows: the linear models hold for small angles only.
  const double gain5 = run_manoeuvre("mariner_step_5deg")["ships"]["mariner"]["yaw_rate_gain_1_s"];
  const double gain20 = run_manoeuvre("mariner_step_20deg")["ships"]["mariner"]["yaw_rate_gain_1_s"];
  CHECK(gain5 == Approx(0.078).margin(0.002));
  CHECK(gain20 < 0.2 * 0.185);
  const auto circle = run_manoeuvre("mariner_turning_circle")["ships"];
  CHECK(circle["mariner"]["tactical_diameter_m"].get<double>() == Approx(1030).margin(60));
  // The linear models turn on a circle a third the size and keep their speed.
  CHECK(circle["nomoto1"]["tactical_diameter_m"].get<double>() < 0.5 * circle["mariner"]["tactical_diameter_m"].get<double>());
  CHECK(circle["nomoto1"]["final_speed_m_s"].get<double>() == Approx(7.7175));
  const auto zigzag = run_manoeuvre("mariner_zigzag_20");
  CHECK(zigzag["rudder_reversals"].get<long>() >= 3 * 3);
  for (const char* ship : {"nomoto1", "nomoto2", "mariner"}) {
    INFO(ship << ": " << zigzag["ships"][ship].dump());
    CHECK(zigzag["ships"][ship]["period_s"].is_number());
  }
  CHECK(zigzag["ships"]["mariner"]["first_overshoot_deg"].get<double>() ==
        Approx(7.2).margin(0.5));
  CHECK(zigzag["ships"]["nomoto1"]["first_overshoot_deg"].get<double>() >
        2 * zigzag["ships"]["mariner"]["first_overshoot_deg"].get<double>());
}

TEST_CASE("The manoeuvring ship (Norrbin's form, fitted) holds the Mariner's turning circle and zig-zags") {
  const auto ships = [](const std::string& name) {
    const auto dir = tfc_test::scratch_dir(name) / "out";
    return tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario(name)), dir, false)["metrics"]["ships"];
  };
  const auto near = [](const nlohmann::json& a, const nlohmann::json& b, const char* key, double margin) {
    INFO(key << ": norrbin " << a[key] << ", mariner " << b[key]);
    CHECK(a[key].get<double>() == Approx(b[key].get<double>()).margin(margin));
  };
  // 35 deg turning circle: tactical diameter 1040 m against 1029 m (+1.0 %), advance 614 m
  // against 570 m (+7.6 %; the fitted ship keeps its speed, the Mariner slows to 6.0 m/s).
  const auto circle = ships("mariner_turning_circle");
  near(circle["norrbin"], circle["mariner"], "tactical_diameter_m", 0.05 * 1029);
  near(circle["norrbin"], circle["mariner"], "advance_m", 0.12 * 570);
  // The steady turn rate r' = r L / U over the rudder angles, which n3' was fitted to:
  // within 7 % (measured -2.6 %, -6.7 %, -1.1 % at 1, 5 and 20 deg).
  for (const char* step : {"mariner_step_1deg", "mariner_step_5deg", "mariner_step_20deg"}) {
    INFO(step);
    const auto s = ships(step);
    const double fitted = s["norrbin"]["yaw_rate_gain_1_s"], ship = s["mariner"]["yaw_rate_gain_1_s"];
    // The Mariner's rate over its own speed, as r' = r L / U is what the fit holds.
    const double at_speed = 7.7175 / s["mariner"]["final_speed_m_s"].get<double>();
    CHECK(fitted == Approx(ship * at_speed).epsilon(0.08));
  }
  // 20/20 zig-zag: overshoots 7.7 and 7.8 deg against 7.2 and 6.8, period 205 s against
  // 203 s; the linear first-order model overshoots 20.3 and 41.1 deg.
  const auto z20 = ships("mariner_zigzag_20");
  near(z20["norrbin"], z20["mariner"], "first_overshoot_deg", 1.0);
  near(z20["norrbin"], z20["mariner"], "second_overshoot_deg", 1.5);
  near(z20["norrbin"], z20["mariner"], "period_s", 0.05 * 203);
  // 10/10 zig-zag: 5.6 and 6.7 deg against 4.1 and 5.3 (the first-order form has no T2
  // and T3, the sway lag that the second-order model's 5.0 deg shows), period 190.5 s
  // against 171 s.
  const auto z10 = ships("mariner_zigzag_10");
  near(z10["norrbin"], z10["mariner"], "first_overshoot_deg", 2.0);
  near(z10["norrbin"], z10["mariner"], "second_overshoot_deg", 2.0);
  near(z10["norrbin"], z10["mariner"], "period_s", 0.15 * 171);
  CHECK(z10["nomoto1"]["second_overshoot_deg"].get<double>() > 2 * z10["mariner"]["second_overshoot_deg"].get<double>());
}

TEST_CASE("The manoeuvring ship: constants that scale with speed, no steerage at rest, a rudder behind its servo") {
  const auto hull = tfc::ManoeuvringShip::mariner_form(2, 3);
  // K = K' U / L, T = T' L / U.
  const auto slow = hull.linear_at(1.5), fast = hull.linear_at(3);
  CHECK(slow.K == Approx(3.858 * 1.5 / 2));
  CHECK(slow.T == Approx(5.146 * 2 / 1.5));
  CHECK(fast.K == Approx(2 * slow.K));
  CHECK(fast.T == Approx(slow.T / 2));
  // The rudder's yaw acceleration goes as U^2: none at rest.
  CHECK(hull.yaw_acceleration(0.0, 0.0, 0.5) == 0);
  CHECK(hull.yaw_acceleration(3.0, 0.0, 0.5) == Approx(4 * hull.yaw_acceleration(1.5, 0.0, 0.5)));
  // Froude-scaled servo: 40 deg at 5 deg/s / sqrt(2 / 160.93) = 44.9 deg/s.
  CHECK(tfc::rad2deg(hull.rudder.rate_limit) == Approx(44.85).epsilon(1e-3));
  CHECK(hull.rudder.rate(0.0, 1.0) == Approx(hull.rudder.rate_limit));
  CHECK(hull.rudder.rate(tfc::deg2rad(40), 1.0) == 0);  // held at its limit
  // At full rudder and 1.5 m/s the steady turn: r' + n3' r'^3 = K' delta gives r' = 0.310,
  // a turning radius of L / r' = 6.4 m (3.2 ship lengths) at any speed, 13 deg/s here.
  std::vector<double> x{0, 0, 0, 0, 0, 1.5}, dx(6);
  double r = 0;
  for (int k = 0; k < 200000; ++k) {  // Euler to the steady turn, the rudder held
    x[2] = tfc::deg2rad(35);
    hull.derivatives(x.data(), tfc::deg2rad(35), 0.5, dx.data());
    x[1] += 1e-3 * dx[1];
    r = x[1];
  }
  CHECK(r * 2 / 1.5 == Approx(0.310).epsilon(0.01));
  auto bad = hull;
  bad.length = 0;
  CHECK_THROWS_WITH(bad.check(), Catch::Matchers::Contains("length, K', T'"));
}

}  // namespace tfc_test_mariner
