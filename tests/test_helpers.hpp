#pragma once
// Shared test helpers: message matching for tfc errors, deterministic random systems,
// and a scratch folder of its own for every test (the scenarios: tfc::paths::scenario).
#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>
#include <tfc/core/error.hpp>

#include "paths.hpp"

namespace tfc_test {

/// A new empty folder under the system's temporary folder, unique to this call (mkdtemp),
/// so that `ctest -j`, or two builds at once, never share a path. Removed at the end
/// of the test program unless TFC_KEEP_SCRATCH is set.
inline std::filesystem::path scratch_dir(const std::string& name) {
  struct Registry {
    std::vector<std::filesystem::path> dirs;
    ~Registry() {
      if (std::getenv("TFC_KEEP_SCRATCH")) return;
      std::error_code ec;
      for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
    }
  };
  static Registry registry;
  std::string pattern = (std::filesystem::temp_directory_path() / ("tfc_" + name + "_XXXXXX")).string();
  if (!mkdtemp(pattern.data())) FAIL("cannot create a scratch folder " << pattern);
  registry.dirs.emplace_back(pattern);
  return pattern;
}

/// A run's timeseries.csv by column name.
inline std::map<std::string, std::vector<double>> read_columns(const std::filesystem::path& csv) {
  std::map<std::string, std::vector<double>> columns;
  std::ifstream in(csv);
  if (!in) FAIL("cannot read " << csv);
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::stringstream s(line); std::getline(s, cell, ',');) names.push_back(cell);
  while (std::getline(in, line)) {
    std::stringstream s(line);
    for (const auto& n : names) {
      std::getline(s, cell, ',');
      columns[n].push_back(std::stod(cell));
    }
  }
  return columns;
}

}  // namespace tfc_test

/// Asserts that `expr` throws a tfc::Error with `code` whose message contains `text`.
#define REQUIRE_TFC_ERROR(expr, code_, text)                                    \
  do {                                                                          \
    bool thrown_ = false;                                                       \
    try {                                                                       \
      (void)(expr);                                                             \
    } catch (const tfc::Error& e_) {                                            \
      thrown_ = true;                                                           \
      INFO("message: " << e_.what());                                           \
      CHECK(e_.code() == (code_));                                              \
      CHECK_THAT(std::string(e_.what()), Catch::Matchers::Contains(text));      \
    }                                                                           \
    CHECK(thrown_);                                                             \
  } while (false)

inline Eigen::MatrixXd random_matrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = normal(rng);
  return m;
}
