// The columns of timeseries.csv are declared once (run/columns.hpp): the header, every row and
// the table of docs/outputs.md must all follow that one list.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "rodpull/analysis/csv.hpp"
#include "rodpull/run/columns.hpp"
#include "rodpull/run/experiment.hpp"
#include "rodpull/run/result_keys.hpp"
#include "rodpull/scenario/keys.hpp"

#include <nlohmann/json.hpp>

#include "rodpull_test/scratch.hpp"

namespace rodpull::test {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(TimeseriesColumns, HeaderAndRowFollowTheDeclaration) {
  scenario::Sample x;
  x.step = 123456789;
  x.time = 0.25;
  x.displacement = 1.5e-4;
  x.depth = 0.0348;
  x.force = 2.5e-3;
  x.rod.normal_N = 1.25e-2;
  x.rod.contacts = 321;
  x.rod.sliding = 17;
  x.kinetic_energy = 3e-9;
  x.commanded_force = 0.0;
  x.force_x = -1e-5;
  x.force_y = 2e-5;
  const double unit = 1.0e-5;
  const run::TimeseriesRow row{x, unit, 4e-3, {5e-3, 6e-3}};
  const auto names = analysis::split_csv_line(run::timeseries_header().substr(0, run::timeseries_header().size() - 1));
  const std::string line = run::timeseries_row(row);
  ASSERT_EQ(line.back(), '\n');
  const auto cells = analysis::split_csv_line(line.substr(0, line.size() - 1));
  const auto cols = run::timeseries_columns();
  ASSERT_EQ(names.size(), cols.size());
  ASSERT_EQ(cells.size(), cols.size());
  // Each cell reads back as its sample's value, by name (an independent map of what each means).
  const std::vector<std::pair<std::string, double>> expected{{"step", 123456789.0},
                                                             {"time_s", 0.25},
                                                             {"rod_displacement_m", 1.5e-4},
                                                             {"buried_depth_m", 0.0348},
                                                             {"force_N", 2.5e-3},
                                                             {"normal_force_N", 1.25e-2},
                                                             {"kinetic_energy_J", 3e-9},
                                                             {"commanded_force_N", 0.0},
                                                             {"force_x_N", -1e-5},
                                                             {"force_y_N", 2e-5},
                                                             {"rod_contacts", 321.0},
                                                             {"force_rho_g_d3", 2.5e-3 / unit},
                                                             {"N_jam_N", 4e-3},
                                                             {"N_jam_contact_point_N", 5e-3},
                                                             {"N_jam_lammps_N", 6e-3},
                                                             {"rod_sliding_contacts", 17.0}};
  for (const auto& [name, value] : expected) {
    const auto it = std::find(names.begin(), names.end(), name);
    ASSERT_NE(it, names.end()) << name;
    const std::string& cell = cells[static_cast<std::size_t>(it - names.begin())];
    EXPECT_NEAR(std::stod(cell), value, 1e-9 * std::fabs(value)) << name << " = " << cell;
  }
  // Counts are written as integers, the rest in exponent notation.
  for (std::size_t k = 0; k < cols.size(); ++k) {
    EXPECT_EQ(names[k], cols[k].name);
    const bool integer = cells[k].find_first_not_of("0123456789") == std::string::npos;
    EXPECT_EQ(integer, cols[k].kind == run::TimeseriesColumn::Kind::count) << cols[k].name << " = " << cells[k];
  }
}

// The docs are generated from the same declarations: a column or key added without its line in
// the docs (or a docs line edited by hand) fails here, with the table to paste.
TEST(TimeseriesColumns, DocsShowTheGeneratedTable) {
  const std::string docs = read_text(std::string(RODPULL_SOURCE_DIR) + "/docs/outputs.md");
  EXPECT_NE(docs.find(run::timeseries_columns_markdown()), std::string::npos)
      << "docs/outputs.md must hold `rodpull columns`:\n"
      << run::timeseries_columns_markdown();
}

TEST(ScenarioKeys, DocsShowTheGeneratedTable) {
  const std::string docs = read_text(std::string(RODPULL_SOURCE_DIR) + "/docs/scenario.md");
  EXPECT_NE(docs.find(scenario::markdown_reference()), std::string::npos)
      << "docs/scenario.md must hold `rodpull scenario --markdown`";
}

TEST(ResultKeys, DocsShowTheGeneratedTable) {
  const std::string docs = read_text(std::string(RODPULL_SOURCE_DIR) + "/docs/outputs.md");
  EXPECT_NE(docs.find(run::result_keys_markdown()), std::string::npos)
      << "docs/outputs.md must hold `rodpull columns --result`:\n"
      << run::result_keys_markdown();
}

// A withdrawal driven in-process through the run library (no CLI, no subprocess): its
// timeseries has the declared header, and its result.json exactly the declared keys.
TEST(ResultKeys, APullWritesExactlyTheDeclaredKeys) {
  const std::filesystem::path out = test::scratch_path("run_library_pull");
  std::filesystem::remove_all(out);
  const scenario::Scenario s = run::load_scenario(
      "", {"withdrawal.travel_m=2e-5", "output.sample_every=50", "measure.field_every=500", "output.dump_frames=2"});
  run::run_pull(s, std::string(RODPULL_SHARED_DIR) + "/peer/lammps/small_settled.data", {out.string(), false, 1});
  std::ifstream ts(out / "timeseries.csv");
  std::string header;
  std::getline(ts, header);
  EXPECT_EQ(header + "\n", run::timeseries_header());
  const auto result = nlohmann::json::parse(std::ifstream(out / "result.json"));
  std::set<std::string> written, declared;
  for (const auto& [key, value] : result.items()) written.insert(key);
  for (const std::string& k : run::result_key_names()) declared.insert(k);
  for (const std::string& k : written) EXPECT_TRUE(declared.contains(k)) << "written, not declared: " << k;
  for (const std::string& k : declared) EXPECT_TRUE(written.contains(k)) << "declared, not written: " << k;
}

}  // namespace
}  // namespace rodpull::test
