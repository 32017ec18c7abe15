// The open law set: a law defined here, in the tests alone (no line under include/tfc names
// it), registered once by name, runs from scenario files in the heading autopilot, a
// formation link and the NXT follower. It is a lead-lag, K (s + z) / (s + p) followed by
// a roll-off of n first-order stages 1 / (tau s + 1), 1 + n states: with K = P + D N,
// z = P / (P / N + D), p = N it is the library's filtered PD, so each run must give back
// the PD's run. Three states in the autopilot and the NXT, six in a link (no fixed
// capacity: the link has nine, past the exact engine's registers).
#include <fstream>
#include <sstream>
#include <tfc/control/user_law.hpp>
#include <tfc/io/run.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_user_law {

/// x0' = -p x0 + e (the lead), x1' = (K (e + (z - p) x0) - x1) / tau and xk' = (x(k-1) - xk)
/// / tau (the roll-off's n stages), u = xn clipped to the actuator's bound.
struct LeadLag : tfc::ContinuousLaw {
  double K, z, p, tau;
  int stages = 1;
  double limit = 0;

  int states() const { return 1 + stages; }
  double lead(const tfc::LoopSignals& s, const double* x) const { return K * (s.error + (z - p) * x[0]); }
  double output(const tfc::LoopSignals&, const double* x) const {
    return limit > 0 ? std::clamp(x[stages], -limit, limit) : x[stages];
  }
  void derivatives(const tfc::LoopSignals& s, const double* x, double* dx) const {
    dx[0] = -p * x[0] + s.error;
    dx[1] = (lead(s, x) - x[1]) / tau;
    for (int k = 2; k <= stages; ++k) dx[k] = (x[k - 1] - x[k]) / tau;
  }
  /// Sampled (the NXT program): each first-order part advanced exactly over dt towards its
  /// input at the sample, as the library's PID advances its filter, so that any p dt and
  /// dt / tau is stable.
  void sample(const tfc::LoopSignals& s, double* x, double dt) const {
    const double decay = 1 - std::exp(-dt / tau);
    for (int k = stages; k >= 2; --k) x[k] += decay * (x[k - 1] - x[k]);
    x[1] += decay * (lead(s, x) - x[1]);
    x[0] += (1 - std::exp(-p * dt)) * (s.error / p - x[0]);
  }
  void rebase(double u, const tfc::LoopSignals& s, double* x) const {  // at rest at output u
    for (int k = 1; k <= stages; ++k) x[k] = u;
    x[0] = (u / K - s.error) / (z - p);
  }
  void set_limit(double bound) { limit = bound; }
  bool affine() const { return !(limit > 0); }
};

/// The PD (P, D, N) as the lead-lag, with a roll-off of `tau` s.
LeadLag as_lead_lag(double P, double D, double N, double tau) { return {{}, P + D * N, P / (P / N + D), N, tau}; }

void register_lead_lag() {
  tfc::register_law("lead_lag", [](const tfc::LawParameters& p) {
    LeadLag law{{}, p.number("gain"), p.number("zero"), p.number("pole"), p.number("rolloff_s", 0.01),
                int(p.number("stages", 1))};
    if (!(law.p > 0) || !(law.tau > 0) || law.z == law.p || law.stages < 1)
      throw tfc::InputError(tfc::ErrorCode::invalid_argument,
                            "lead_lag: needs pole > 0, rolloff_s > 0, zero != pole, stages >= 1");
    return tfc::UserLaw("lead_lag", law);
  });
}

/// The shipped scenario with its [controller] table replaced by `controller`.
std::string with_controller(const std::string& name, const std::string& controller) {
  std::ifstream in(tfc::paths::scenario(name));
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const auto start = s.find("[controller]");
  REQUIRE(start != std::string::npos);
  auto end = s.find("\n[", start + 1);
  if (end == std::string::npos) end = s.size();
  return s.substr(0, start) + "[controller]\n" + controller + "\n" + s.substr(end);
}

struct Run {
  nlohmann::json summary;
  std::map<std::string, std::vector<double>> columns;
};
Run run(const std::string& name, const std::string& text, const std::string& tag, const std::vector<std::string>& set = {}) {
  const auto dir = tfc_test::scratch_dir("user_law_" + tag);
  const auto file = dir / (name + ".toml");
  std::ofstream(file) << text;
  const auto scenario = tfc::io::read_scenario(file.string(), set);
  Run r;
  r.summary = tfc::io::run_scenario(scenario, dir / "out", false);
  r.columns = tfc_test::read_columns(dir / "out" / "timeseries.csv");
  return r;
}

/// The largest difference in `column` between two runs.
double gap(const Run& a, const Run& b, const std::string& column) {
  const auto &u = a.columns.at(column), &v = b.columns.at(column);
  REQUIRE(u.size() == v.size());
  double g = 0;
  for (std::size_t i = 0; i < u.size(); ++i) g = std::max(g, std::abs(u[i] - v[i]));
  return g;
}

TEST_CASE("user law: a lead-lag defined in the tests runs in the heading autopilot, a link and the NXT follower") {
  register_lead_lag();
  const auto lead_lag = [](double P, double D, double N, double tau, int stages) {
    const auto l = as_lead_lag(P, D, N, tau / stages);  // the roll-off's lag, tau, in all
    std::ostringstream s;
    s.precision(17);
    s << "type = \"lead_lag\"\ngain = " << l.K << "\nzero = " << l.z << "\npole = " << l.p << "\nrolloff_s = " << l.tau
      << "\nstages = " << stages;
    return s.str();
  };
  SECTION("heading autopilot: the chapter 3 PD") {
    const auto pd = run("ch3_heading_pd", with_controller("ch3_heading_pd", "type = \"pid\"\nP = 1.1\nI = 0\nD = 35\nN = 6.9"), "pd");
    const auto ll = run("ch3_heading_pd", with_controller("ch3_heading_pd", lead_lag(1.1, 35, 6.9, 1e-3, 2)), "heading");
    CHECK(gap(pd, ll, "psi_deg") < 0.005);  // 0.0008 deg: the roll-off's 1 ms, on steps of tens of degrees
    // The rudder too, but at the instants of the steps: the PD's output jumps there (its
    // e feeds through), the lead-lag's rises in its 1 ms roll-off.
    const auto &ref = pd.columns.at("psi_ref_deg"), &u = pd.columns.at("delta_deg"), &v = ll.columns.at("delta_deg");
    int steps = 0, apart = 0;
    for (std::size_t k = 1; k < ref.size(); ++k) {
      steps += ref[k] != ref[k - 1];
      apart += std::abs(u[k] - v[k]) > 2.0;
    }
    CHECK(steps > 0);
    CHECK(apart <= steps);
  }
  SECTION("formation link: the chapter 4 PD") {
    const auto pd = run("ch4_formation_pid", with_controller("ch4_formation_pid", "type = \"pid\"\nP = 0.5\nI = 0\nD = 5\nN = 10"), "pdf");
    const auto law = with_controller("ch4_formation_pid", lead_lag(0.5, 5, 10, 1e-3, 5));
    const auto ll = run("ch4_formation_pid", law, "link");
    CHECK(gap(pd, ll, "link1_d_m") < 0.03);  // 0.010 m, of setpoints of 26 to 40 m
    CHECK(ll.summary["metrics"]["links"][0]["setpoint_changes"].size() == 7);
    // Linear, so the exact engine runs its nine link states (at run-time size), as CVODE
    // on the whole does.
    CHECK(ll.summary["engine"] == "exact");
    const auto whole = run("ch4_formation_pid", law, "link_whole", {"simulation.engine=\"monolithic\""});
    CHECK(whole.summary["engine"] == "monolithic");
    CHECK(gap(whole, ll, "link1_d_m") < 1e-4);
  }
  SECTION("NXT follower: the chapter 5 PID without its integral") {
    const auto pd = run("ch5_nxt_pid_step", with_controller("ch5_nxt_pid_step", "type = \"pid\"\nP = 2\nI = 0\nD = 0.5\nN = 50"), "pdn");
    const auto ll = run("ch5_nxt_pid_step", with_controller("ch5_nxt_pid_step", lead_lag(2, 0.5, 50, 1e-3, 2)), "nxt");
    CHECK(gap(pd, ll, "distance_true_m") < 0.003);  // 0.0008 m: the sampled program, both laws advanced exactly
  }
  SECTION("its keys are checked as the library's are") {
    const auto dir = tfc_test::scratch_dir("user_law_errors");
    const auto file = dir / "bad.toml";
    std::ofstream(file) << with_controller("ch3_heading_pd", "type = \"lead_lag\"\ngain = 1\nzero = 1\npole = 2\nspeed = 3");
    CHECK_THROWS_WITH(tfc::io::read_scenario(file.string()),
                      Catch::Matchers::Contains("key 'controller.speed': unknown key (the law 'lead_lag' reads no such key)"));
    std::ofstream(file) << with_controller("ch3_heading_pd", "type = \"lead_lag\"\ngain = 1\nzero = 2\npole = 2");
    CHECK_THROWS_WITH(tfc::io::read_scenario(file.string()), Catch::Matchers::Contains("needs pole > 0, rolloff_s > 0, zero != pole"));
    std::ofstream(file) << with_controller("ch3_heading_pd", "type = \"lead_lead\"");
    CHECK_THROWS_WITH(tfc::io::read_scenario(file.string()),
                      Catch::Matchers::Contains("'lead_lead' is not one of: smc, pid, lqr, lead_lag"));
    REQUIRE_TFC_ERROR(tfc::register_law("pid", nullptr), tfc::ErrorCode::invalid_argument, "not a name a user's law can take");
  }
}

}  // namespace tfc_test_user_law
