// Bad scenarios are rejected before any computation: exit code 1, a message naming the key,
// the value and the allowed range, and no output directory left behind.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "rodpull_test/cli.hpp"
#include "rodpull_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;

using rodpull::test::run_cli;
using Outcome = rodpull::test::CliOutcome;

struct BadCase {
  const char* name;
  const char* toml;     // scenario file content (nullptr: no file)
  const char* extra;    // extra CLI arguments
  const char* expect1;  // substrings the message must contain
  const char* expect2;
};

const BadCase kCases[] = {
    {"wrong_type", "[container]\ndiameter_m = \"big\"\n", "", "container.diameter_m", "wrong type"},
    {"out_of_range", "[grains]\npolydispersity = 0.5\n", "", "grains.polydispersity", "[0, 0.3]"},
    {"unknown_key", "[container]\ndiamter_m = 0.02\n", "", "unknown key 'container.diamter_m'", "container.diameter_m"},
    {"wrong_section", "[grain]\ndiameter_m = 0.002\n", "", "unknown key 'grain.diameter_m'", "grains.diameter_m"},
    {"rod_wider", "[container]\ndiameter_m = 0.001\n", "", "wider than the container", "0.001"},
    {"fill_below_depth", "[rod]\ndepth_m = 0.05\n", "", "rod.depth_m", "below"},
    {"dt_unstable", "[simulation]\ntime_step_s = 1e-4\n", "", "simulation.time_step_s", "stability limit"},
    {"bad_choice", "[withdrawal]\nmode = \"fast\"\n", "", "withdrawal.mode", "one of:"},
    {"negative_density", "[material]\ndensity_kg_m3 = -1.0\n", "", "material.density_kg_m3", "(0, 100000]"},
    {"syntax", "[container\ndiameter_m = 0.02\n", "", "TOML syntax error", ":1:"},
    {"non_integer", "[rod]\nspheres_per_ring = 10.5\n", "", "rod.spheres_per_ring", "wrong type"},
    {"bool_as_number", "[material]\ndampflag = 1\n", "", "material.dampflag", "true or false"},
    {"travel_beyond_depth", "[withdrawal]\ntravel_m = 0.02\n", "", "withdrawal.travel_m", "buried depth"},
    {"own_mass_prep_step", "[rod]\nmass_rule = \"own_mass\"\n", "", "preparation.time_step_factor", "stability"},
    {"rod_gaps", "[rod]\nring_spacing_m = 0.002\n", "", "gaps of the rod", "rod.ring_spacing_m"},
    {"rod_sphere_too_big", "[rod]\nsphere_diameter_m = 0.001\n", "", "rod.sphere_diameter_m", "ring diameter"},
    {"kt_zero", "[material]\nkt_pa = 0.0\n", "", "material.kt_pa", "(0, 1e13]"},
    {"top_level_key", "seed = 3\n", "", "not inside a [section]", "simulation.seed"},
    {"set_malformed", nullptr, "--set simulation.seed", "--set", "KEY=VALUE"},
    {"set_not_number", nullptr, "--set simulation.seed=abc", "simulation.seed", "not a number"},
    {"negative_mu", "[material]\nmu = -0.1\n", "", "material.mu", "[0, 10000]"},
    {"gravity_huge", "[material]\ngravity_m_s2 = 200.0\n", "", "material.gravity_m_s2", "[0, 100]"},
    {"array_value", "[grains]\ndiameter_m = [0.001, 0.002]\n", "", "grains.diameter_m", "wrong type"},
    {"infinite", "[grains]\ndiameter_m = inf\n", "", "grains.diameter_m", "(0, 1]"},
    {"tap_period_short", "[preparation]\ntaps = 3\ntap_period_s = 0.01\n", "", "preparation.tap_period_s",
     "free flight"},
    {"tap_period_short_for_target", "[preparation]\ntarget_phi_core = 0.62\ntap_period_s = 0.02\n", "",
     "preparation.tap_period_s", "free flight"},
    {"tap_amplitude_zero", "[preparation]\ntap_amplitude = 0.0\n", "", "preparation.tap_amplitude", "(0, 10]"},
    {"target_too_dense", "[preparation]\ntarget_phi_core = 0.645\n", "", "preparation.target_phi_core", "[0, 0.64]"},
    {"target_too_loose", "[preparation]\ntarget_phi_core = 0.56\n", "", "preparation.target_phi_core", "[0.575, 0.64]"},
    // Checked before the run, no longer after it has written its files (issue 27, item 6).
    {"travel_too_short", "[withdrawal]\ntravel_m = 1e-7\n", "", "withdrawal.travel_m", "at least 6 samples"},
    {"duration_too_short", "[withdrawal]\nmode = \"force\"\nduration_s = 1e-5\n", "", "withdrawal.duration_s",
     "samples"},
    {"set_hexadecimal", nullptr, "--set simulation.seed=0x10", "simulation.seed", "not a number"},
    {"set_nan", nullptr, "--set grains.diameter_m=nan", "grains.diameter_m", "not a number"},
    {"bed_beyond_memory", "[container]\ndiameter_m = 10.0\nfill_height_m = 100.0\n", "", "container.diameter_m",
     "simulation.allow_exceeding_memory"},
    // Issue 28, item 5: millimetres typed for metres; a key of the same table suggested first.
    {"millimetres_out_of_range", "[grains]\ndiameter_m = 1.6\n", "", "grains.diameter_m", "1.6 mm is 0.0016 m"},
    {"key_without_its_unit", nullptr, "--set withdrawal.speed=1e-3", "unknown key 'withdrawal.speed'",
     "did you mean 'withdrawal.speed_m_s'"},
    // Issue 29: the container's vibration.
    {"vibration_without_frequency", "[vibration]\ngamma = 1.0\n", "", "vibration.frequency_hz", "(0, 1e5] Hz"},
    {"vibration_gamma_and_amplitude_disagree", "[vibration]\nfrequency_hz = 1000.0\ngamma = 1.0\namplitude_m = 0.01\n",
     "", "vibration.amplitude_m", "give one of them"},
    {"vibration_before_the_rest", "[vibration]\nfrequency_hz = 1000.0\ngamma = 1.0\nstart_s = -0.001\n", "",
     "vibration.start_s", "withdrawal.rest_steps"},
    {"vibration_too_fast", "[vibration]\nfrequency_hz = 100000.0\ngamma = 1.0\n", "", "vibration.frequency_hz",
     "steps a period"},
    {"gas_velocity_twice", "[gas]\nsuperficial_velocity_m_s = 0.5\nvelocity_over_umf = 0.5\n", "",
     "gas.velocity_over_umf", "give one of them"},
    {"gas_porosity_zero", "[gas]\nporosity = 0.0\n", "", "gas.porosity", "(0, 1]"},
    {"vibration_longer_than_the_window", "[vibration]\nfrequency_hz = 5.0\ngamma = 1.0\n", "",
     "output.steady_window_fraction", "one period"},
};

class BadScenario : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScenario, RejectedWithKeyValueRangeAndNothingWritten) {
  const BadCase& c = GetParam();
  const fs::path dir = rodpull::test::scratch_path("rodpull_bad_" + std::string(c.name));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string args = "run";
  if (c.toml != nullptr) {
    std::ofstream(dir / "s.toml") << c.toml;
    args += ' ';
    args += (dir / "s.toml").string();
  }
  args += " --out " + (dir / "out").string() + " " + c.extra;
  const Outcome o = run_cli(args);
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find(c.expect1), std::string::npos) << o.output;
  EXPECT_NE(o.output.find(c.expect2), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(dir / "out")) << "an output directory was left behind";
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Cases, BadScenario, ::testing::ValuesIn(kCases),
                         [](const auto& case_info) { return std::string(case_info.param.name); });

TEST(BadScenario, MissingFileAndBed) {
  const fs::path out = rodpull::test::scratch_path("rodpull_bad_missing_out");
  fs::remove_all(out);
  Outcome o = run_cli("run /nonexistent/s.toml --out " + out.string());
  EXPECT_EQ(o.rc, 1);
  EXPECT_NE(o.output.find("/nonexistent/s.toml"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("No such file or directory"), std::string::npos) << "the system's reason: " << o.output;
  o = run_cli("pull --bed /nonexistent/bed.h5 --out " + out.string());
  EXPECT_EQ(o.rc, 1);
  EXPECT_NE(o.output.find("/nonexistent/bed.h5"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("No such file or directory"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(out));
}

// Issue 28, item 5: input checked as a careful colleague would.
TEST(BadScenario, MillimetresInRangeGetAWarningThatNamesTheIntent) {
  // rod.depth_m = 15 is allowed (up to 100 m) but is the default's 15 mm typed in millimetres.
  const Outcome o = run_cli("check --set rod.depth_m=15 --set container.fill_height_m=40");
  EXPECT_NE(o.output.find("rodpull: warning: --set: key 'rod.depth_m' = 15 m"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("15 mm is 0.015 m"), std::string::npos) << o.output;
  // A metre-sized value that is no millimetre typo gets no warning.
  const Outcome fine = run_cli("check --set container.diameter_m=0.03");
  EXPECT_EQ(fine.rc, 0) << fine.output;
  EXPECT_EQ(fine.output.find("warning"), std::string::npos) << fine.output;
}

TEST(BadScenario, LawPredictChecksItsLengthsLikeTheScenarioKeys) {
  // The example: millimetres typed for metres (it answered 1.3e8 N with exit 0).
  const Outcome o = run_cli("law predict --phi 0.6 --grain-diameter 0.4 --rod-diameter 1.2 --depth 45");
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("rodpull: error: --rod-diameter = 1.2 m: out of range"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("1.2 mm is 0.0012 m"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("rodpull: warning: --grain-diameter = 0.4 m"), std::string::npos) << o.output;
  const Outcome d = run_cli(
      "law predict --phi 0.6 --grain-diameter 1.6e-3 --rod-diameter 1.125e-3 --depth 0.035 "
      "--density -5");
  EXPECT_EQ(d.rc, 1) << d.output;
  EXPECT_NE(d.output.find("rodpull: error: --density: -5 out of range; allowed: (0, 100000] kg/m^3"), std::string::npos)
      << d.output;
}

TEST(BadScenario, CommandLineErrorsCarryThePrefixAndSuggestTheSubcommand) {
  Outcome o = run_cli("rnu --out x");
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("rodpull: error: "), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("did you mean 'run'?"), std::string::npos) << o.output;
  o = run_cli("run --threads -3 --out x");
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_EQ(o.output.rfind("rodpull: error: ", 0), 0u) << o.output;
  o = run_cli("--quiet --verbose check");
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("rodpull: error: "), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists("x"));
}

TEST(BadScenario, ADirectoryIsNoScenarioFile) {
  const fs::path dir = rodpull::test::scratch_path("rodpull_bad_dir_scenario");
  fs::create_directories(dir);
  const Outcome o = run_cli("check " + dir.string());
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("a directory, not a scenario file"), std::string::npos) << o.output;
  fs::remove_all(dir);
}

// Output paths that cannot become a directory (issue 27, item 8): exit 1 with the reason, not
// exit 2 with a raw filesystem error.
TEST(BadScenario, BadOutputPathsAreBadInput) {
  const fs::path base = rodpull::test::scratch_path("rodpull_bad_out");
  fs::remove_all(base);
  fs::create_directories(base / "locked");
  fs::permissions(base / "locked", fs::perms::owner_read | fs::perms::owner_exec);
  fs::create_symlink(base / "nowhere", base / "dangling");
  std::ofstream(base / "file") << "x";
  const std::string long_name(300, 'a');
  const std::pair<std::string, const char*> cases[] = {
      {"''", "empty path"},
      {(base / "dangling").string(), "dangling symbolic link"},
      {(base / long_name).string(), "at most 255 bytes"},
      {(base / "file" / "sub").string(), "cannot create"},
  };
  for (const auto& [out, want] : cases) {
    const Outcome p = run_cli("prepare --out " + out);
    EXPECT_EQ(p.rc, 1) << out << "\n" << p.output;
    EXPECT_NE(p.output.find(want), std::string::npos) << out << "\n" << p.output;
  }
  fs::permissions(base / "locked", fs::perms::owner_all);
  fs::remove_all(base);
}

TEST(BadScenario, ExistingOutputIsNeverOverwritten) {
  const fs::path out = rodpull::test::scratch_path("rodpull_existing_out");
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "precious";
  const Outcome o = run_cli("run --out " + out.string());
  EXPECT_EQ(o.rc, 1);
  EXPECT_NE(o.output.find("exists"), std::string::npos) << o.output;
  std::ifstream in(out / "keep.txt");
  std::string s;
  in >> s;
  EXPECT_EQ(s, "precious");
  fs::remove_all(out);
}

}  // namespace
