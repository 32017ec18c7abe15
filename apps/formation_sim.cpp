// formation_sim: runs a scenario file and writes timeseries.csv, summary.json and,
// with --plot, PNG figures. All logic lives in the library (tfc/io).
// Exit status: 0 success, 1 usage, 2 invalid scenario (also found while the system is built
// or run: a law without hysteresis, an impossible LQR design, an engine that cannot run the
// system), 3 simulation failed, 4 output failed (the file named), 5 the run differs from its
// answer file (--answer).
#include <CLI/CLI.hpp>

#include <iostream>
#include <tfc/io/answer_file.hpp>
#include <tfc/io/progress.hpp>
#include <tfc/io/run.hpp>
#include <tfc/io/scenario_list.hpp>

#include "paths.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tfc formation simulator: runs a scenario and writes CSV, JSON and plots"};
  std::string scenario_file, out_dir, answer_file, write_answer,
      scenario_dir = tfc::io::default_scenario_dir(tfc::paths::scenario_dir).string();
  bool plot = false, list = false, dot = false;
  std::vector<std::string> overrides;
  app.add_option("--scenario", scenario_file, "scenario file (TOML)");
  app.add_option("--out", out_dir, "output folder (default out/<scenario name>)");
  app.add_flag("--plot", plot, "also draw PNG figures with gnuplot");
  app.add_option("--set", overrides, "override a scenario key: --set controller.lambda=5");
  app.add_flag("--list", list, "list the scenarios in the scenario folder");
  app.add_flag("--dot", dot, "print a formation scenario's parts as Graphviz text (dot -Tpng) and exit");
  app.add_option("--answer", answer_file, "compare the run's metrics with this answer file (exit 5 if they differ)");
  app.add_option("--write-answer", write_answer, "write the run's metrics as an answer file (tests/answers)");
  app.add_option("--scenario-dir", scenario_dir, "folder searched by --list")->capture_default_str();
  app.set_version_flag("--version", std::string("formation_sim (tfc) ") + TFC_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;  // --help and --version exit 0, usage errors 1
  }

  if (list) {
    try {
      for (const auto& entry : tfc::io::list_scenarios(scenario_dir))
        std::cout << entry.file << "  " << entry.description << "\n";
    } catch (const std::exception& e) {
      std::cerr << "formation_sim: --scenario-dir: " << e.what() << "\n";
      return 1;
    }
    return 0;
  }
  if (scenario_file.empty()) {
    std::cerr << "formation_sim: --scenario FILE is required (see --help, --list)\n";
    return 1;
  }
  tfc::io::Scenario scenario;
  try {
    scenario = tfc::io::read_scenario(scenario_file, overrides);
  } catch (const tfc::Error& e) {
    std::cerr << "formation_sim: invalid scenario: " << e.what() << "\n";
    return 2;
  }
  if (dot) {
    try {
      std::cout << tfc::io::scenario_dot(scenario);
    } catch (const tfc::Error& e) {  // another kind, or a start the formation refuses
      std::cerr << "formation_sim: invalid scenario: " << e.what() << "\n";
      return 2;
    }
    return 0;
  }
  if (out_dir.empty()) out_dir = "out/" + scenario.name;
  try {
    tfc::io::TerminalProgress progress(scenario.name);
    scenario.simulation.progress = progress.callback();
    const auto summary = tfc::io::run_scenario(scenario, out_dir, plot);
    for (const auto& warning : summary.value("warnings", nlohmann::json::array()))
      std::cerr << "formation_sim: warning: " << warning.get<std::string>() << "\n";
    std::cout << scenario.name << ": wrote " << out_dir << " (" << summary["solver"]["steps"] << " steps, "
              << summary["solver"]["switches"] << " switches, " << summary["solver"]["wall_time_s"] << " s)\n";
    if (!write_answer.empty()) tfc::io::write_answer_file(summary, write_answer);
    if (!answer_file.empty()) {
      const auto differences = tfc::io::compare_to_answer(summary, tfc::io::read_answer_file(answer_file));
      for (const auto& d : differences) std::cerr << "formation_sim: " << answer_file << ": " << d << "\n";
      if (!differences.empty()) {
        std::cerr << "formation_sim: the run differs from its answer file in " << differences.size()
                  << " values (regenerate with scripts/answers.sh if the change is intended)\n";
        return 5;
      }
      std::cout << scenario.name << ": agrees with " << answer_file << "\n";
    }
  } catch (const tfc::InputError& e) {  // raised while the system is built from the scenario
    std::cerr << "formation_sim: invalid scenario: " << e.what() << "\n";
    return 2;
  } catch (const tfc::ScenarioError& e) {  // a key the run refuses (an engine that cannot run the system)
    std::cerr << "formation_sim: invalid scenario: " << e.what() << "\n";
    return 2;
  } catch (const tfc::RiccatiError& e) {  // a design the scenario's weights make impossible
    std::cerr << "formation_sim: invalid scenario: " << e.what() << "\n";
    return 2;
  } catch (const tfc::SolverError& e) {
    std::cerr << "formation_sim: simulation failed: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {  // tfc::OutputError, or a failure of the file system
    std::cerr << "formation_sim: output failed: " << e.what() << "\n";
    return 4;
  }
  return 0;
}
