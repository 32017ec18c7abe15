// Output that scales: the samples streamed to CSV or HDF5 as the run goes, the columns of
// the chosen links only, the formation's metrics taken without keeping the samples, and
// their aggregate over the links.
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <tfc/io/hdf5_writer.hpp>
#include <tfc/io/run.hpp>

#include "test_helpers.hpp"

// A namespace of its own: the test programs compile their files as unity builds.
namespace tfc_test_output {

namespace {
namespace fs = std::filesystem;

struct Hdf5Table {
  std::vector<std::string> columns;
  std::size_t rows = 0;
  std::vector<double> values;  ///< row-major
};
/// Reads timeseries.h5 back through the C library.
Hdf5Table read_hdf5(const fs::path& path) {
  Hdf5Table t;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(file >= 0);
  const hid_t data = H5Dopen2(file, "timeseries", H5P_DEFAULT), names = H5Dopen2(file, "columns", H5P_DEFAULT);
  REQUIRE(data >= 0);
  REQUIRE(names >= 0);
  const hid_t space = H5Dget_space(data);
  hsize_t dims[2] = {0, 0};
  REQUIRE(H5Sget_simple_extent_ndims(space) == 2);
  H5Sget_simple_extent_dims(space, dims, nullptr);
  t.rows = dims[0];
  t.values.resize(dims[0] * dims[1]);
  if (!t.values.empty()) REQUIRE(H5Dread(data, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.values.data()) >= 0);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  std::vector<char*> text(dims[1]);
  REQUIRE(H5Dread(names, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()) >= 0);
  for (char* s : text) t.columns.emplace_back(s);
  const hid_t names_space = H5Dget_space(names);
  H5Dvlen_reclaim(type, names_space, H5P_DEFAULT, text.data());
  H5Sclose(names_space);
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(names);
  H5Dclose(data);
  H5Fclose(file);
  return t;
}

std::vector<std::string> csv_header(const fs::path& path) {
  std::ifstream in(path);
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream s(line);
  while (std::getline(s, cell, ',')) names.push_back(cell);
  return names;
}

nlohmann::json run(const std::string& name, const std::vector<std::string>& overrides, const fs::path& dir) {
  return tfc::io::run_scenario(tfc::io::read_scenario(tfc::paths::scenario(name), overrides), dir, false);
}
}  // namespace

TEST_CASE("HDF5 writer: the rows and the kept columns read back as written, across chunks") {
  for (const std::size_t width : {std::size_t(4), std::size_t(3000)}) {  // one chunk of rows; 64-row chunks
    INFO("width " << width);
    std::vector<std::string> columns;
    for (std::size_t c = 0; c < width; ++c) columns.push_back("c" + std::to_string(c));
    const std::vector<std::size_t> kept{0, 2, width - 1};
    const fs::path path = tfc_test::scratch_dir("hdf5") / "t.h5";
    {
      tfc::io::Hdf5Writer writer(path, columns, kept);
      std::vector<double> row(width);
      for (std::size_t r = 0; r < 200; ++r) {
        for (std::size_t c = 0; c < width; ++c) row[c] = double(r) * 1e4 + double(c) + 0.25;
        writer.write(row.data());
      }
      writer.close();
    }
    const auto t = read_hdf5(path);
    REQUIRE(t.columns == std::vector<std::string>{"c0", "c2", "c" + std::to_string(width - 1)});
    REQUIRE(t.rows == 200);
    for (std::size_t r = 0; r < 200; ++r)
      for (std::size_t k = 0; k < kept.size(); ++k) REQUIRE(t.values[r * 3 + k] == double(r) * 1e4 + double(kept[k]) + 0.25);
  }
  REQUIRE_TFC_ERROR(tfc::io::Hdf5Writer(tfc_test::scratch_dir("hdf5") / "no" / "such" / "t.h5", {"t"}),
                    tfc::ErrorCode::invalid_argument, "HDF5: cannot create");
}

TEST_CASE("formation output: the chosen links' columns, in CSV or HDF5, and the same metrics as every link") {
  const fs::path root = tfc_test::scratch_dir("links");
  const auto all = run("ch4_formation_lqr", {}, root / "all");
  const auto two = run("ch4_formation_lqr", {"output.links=[2]"}, root / "two");
  const auto header = csv_header(root / "two" / "timeseries.csv");
  CHECK(header == std::vector<std::string>{"t", "uv1_x_m", "uv1_y_m", "uv3_x_m", "uv3_y_m", "psi_deg", "wp_index",
                                           "link2_d_m", "link2_ref_m", "link2_setpoint_m", "link2_speed_m_s",
                                           "link2_force_n", "link2_dist_n", "link2_active"});
  CHECK(two["metrics"] == all["metrics"]);  // taken from every link, whatever is written

  const auto none = run("ch4_formation_lqr", {"output.links=\"none\"", "output.format=\"hdf5\""}, root / "none");
  CHECK_FALSE(fs::exists(root / "none" / "timeseries.csv"));
  const auto t = read_hdf5(root / "none" / "timeseries.h5");
  CHECK(t.columns == std::vector<std::string>{"t", "uv1_x_m", "uv1_y_m", "psi_deg", "wp_index"});
  CHECK(t.rows == 7001);  // 700 s every 0.1 s
  CHECK(t.values[(t.rows - 1) * 5] == Approx(700));
  CHECK(none["metrics"] == all["metrics"]);
}

TEST_CASE("formation metrics over the links: the largest value and the RMS of every link's") {
  const fs::path root = tfc_test::scratch_dir("aggregate");
  const auto s = run("ch4_formation_smc", {"formation.vehicles=6", "simulation.engine=\"exact\"",
                                           "output.link_metrics=\"aggregate\""}, root / "a");
  const auto& m = s["metrics"];
  CHECK_FALSE(m.contains("links"));
  const auto each = run("ch4_formation_smc", {"formation.vehicles=6", "simulation.engine=\"exact\""}, root / "b");
  const auto& links = each["metrics"]["links"];
  REQUIRE(links.size() == 5);
  const auto& a = m["links_aggregate"];
  CHECK(a["count"] == 5);
  CHECK(each["metrics"]["links_aggregate"] == a);
  for (const char* key : {"disturbance_error_rms_m", "force_total_variation_n"}) {
    INFO(key);
    double largest = 0, sum2 = 0;
    for (const auto& l : links) largest = std::max(largest, l[key].get<double>()), sum2 += std::pow(l[key].get<double>(), 2);
    CHECK(a[key]["max"].get<double>() == largest);
    CHECK(a[key]["rms"].get<double>() == Approx(std::sqrt(sum2 / 5)).epsilon(1e-12));
    CHECK(a[key]["max"].get<double>() >= a[key]["rms"].get<double>());
  }
  const auto& change = a["setpoint_changes"][1];
  double slowest = 0;
  for (const auto& l : links) slowest = std::max(slowest, l["setpoint_changes"][1]["settling_time_s"].get<double>());
  CHECK(change["settling_time_s"]["max"].get<double>() == slowest);
  CHECK(m["disturbance_error_rms_worst_m"] == a["disturbance_error_rms_m"]["max"]);
}

TEST_CASE("[output] errors name the file, the key and what is wrong", "[errors]") {
  const auto formation = tfc::paths::scenario("ch4_formation_lqr");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(formation, {"output.links=[4]"}), tfc::ErrorCode::scenario,
                    "key 'output.links': link 4 is not one of the formation's links 1 to 3");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(formation, {"output.links=\"some\""}), tfc::ErrorCode::scenario,
                    "'some' is not one of: all, none");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(formation, {"output.format=\"parquet\""}), tfc::ErrorCode::scenario,
                    "key 'output.format': 'parquet' is not one of: csv, hdf5");
  REQUIRE_TFC_ERROR(tfc::io::read_scenario(tfc::paths::scenario("ch3_heading_pd"), {"output.links=[1]"}),
                    tfc::ErrorCode::scenario, "key 'output.links': only a formation has links");
}

TEST_CASE("simulate: samples streamed without keeping the table") {
  auto scenario = tfc::io::read_scenario(tfc::paths::scenario("ch3_heading_pd"));
  auto options = scenario.simulation;
  options.keep_table = false;
  options.max_output_values = 10;  // does not apply to a table that is not kept
  std::size_t rows = 0, width = 0;
  double last = 0;
  options.on_sample = [&](const double* row, std::size_t size) { ++rows, width = size, last = row[0]; };
  tfc::HeadingAutopilot system(scenario.as<tfc::io::HeadingScenario>().autopilot);
  const auto result = tfc::sim::simulate(system, options);
  CHECK(result.table.rows() == 0);
  CHECK(result.table.columns().size() == width);
  CHECK(rows == std::size_t(scenario.simulation.t_end / scenario.simulation.output_interval + 1.5));
  CHECK(last == Approx(scenario.simulation.t_end));
}

}  // namespace tfc_test_output
