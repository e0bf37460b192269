// export-lammps, import-lammps and pull --bed with a LAMMPS data file: what they refuse (exit 1,
// a message naming the key or file, nothing written) and what export writes. Runs no LAMMPS (the
// peer tier runs the exported decks).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "rodpull_test/cli.hpp"

namespace rodpull {
namespace {

namespace fs = std::filesystem;
using test::run_cli;

const std::string kSmall =
    " --set container.diameter_m=0.012 --set container.fill_height_m=0.02 --set rod.depth_m=0.008 "
    "--set rod.above_m=0.004";

fs::path fresh(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("rodpull_lmpcli_" + name);
  fs::remove_all(p);
  return p;
}

/// A scenario export: its poured grains (initial.data) also serve as a data-file bed below. One
/// directory per test: ctest runs the tests of a tier side by side.
fs::path exported_scenario(const std::string& name) {
  const fs::path out = fresh("scenario_" + name);
  const auto o = run_cli("export-lammps --out " + out.string() + kSmall);
  EXPECT_EQ(o.rc, 0) << o.output;
  return out;
}

TEST(LammpsCli, ScenarioExportWritesDeckDataScenarioAndManifest) {
  const fs::path out = exported_scenario("manifest");
  for (const char* f : {"in.rodpull", "initial.data", "scenario.toml", "export.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto m = nlohmann::json::parse(std::ifstream(out / "export.json"));
  EXPECT_EQ(m["variant"], "scenario");
  EXPECT_EQ(m["rod_mass_rule"], "infinite");
  // The scenario written re-parses.
  EXPECT_EQ(run_cli("check " + (out / "scenario.toml").string()).rc, 0);
  fs::remove_all(out);
}

TEST(LammpsCli, ForceControlledWithdrawalIsRefusedAndNothingWritten) {
  const fs::path out = fresh("force");
  const auto o = run_cli("export-lammps --out " + out.string() + kSmall + " --set withdrawal.mode=force");
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("withdrawal.mode"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("fix move"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(out));
}

// A vibration LAMMPS cannot express is refused with the keys and the reason, and nothing written:
// horizontal (fix wall/gran wiggles a zcylinder only along z), with the preparation (the walls
// would be defined anew), or starting after the withdrawal's first step (wiggle starts with its fix).
TEST(LammpsCli, VibrationLammpsCannotExpressIsRefusedAndNothingWritten) {
  const fs::path bed = exported_scenario("vibration") / "initial.data";
  const std::string shake = " --set vibration.frequency_hz=200 --set vibration.gamma=1";
  struct Case {
    std::string name, args, says;
  };
  const Case cases[] = {
      {"horizontal", " --bed " + bed.string() + shake + " --set vibration.direction=horizontal", "wiggle z"},
      {"prepare", shake, "export-lammps --bed"},
      {"late", " --bed " + bed.string() + shake + " --set vibration.start_s=1e-4", "whole withdrawal"},
  };
  for (const Case& c : cases) {
    const fs::path out = fresh("vibration_" + c.name);
    const auto o = run_cli("export-lammps --out " + out.string() + kSmall + c.args);
    EXPECT_EQ(o.rc, 1) << c.name << ": " << o.output;
    EXPECT_NE(o.output.find("vibration"), std::string::npos) << c.name << ": " << o.output;
    EXPECT_NE(o.output.find(c.says), std::string::npos) << c.name << ": " << o.output;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  // Gas (issue 29) likewise: not with the preparation.
  {
    const fs::path out = fresh("gas_prepare");
    const auto o = run_cli("export-lammps --out " + out.string() + kSmall + " --set gas.velocity_over_umf=0.5");
    EXPECT_EQ(o.rc, 1) << o.output;
    EXPECT_NE(o.output.find("gas.*"), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(out));
  }
  // Nor the preparation gas, which the deck's deposition lacks; a bed made with it exports.
  {
    const fs::path out = fresh("gas_preparation");
    const std::string gas = " --set preparation.gas_velocity_over_umf=0.8";
    const auto o = run_cli("export-lammps --out " + out.string() + kSmall + gas);
    EXPECT_EQ(o.rc, 1) << o.output;
    EXPECT_NE(o.output.find("'preparation.gas_velocity_over_umf' = 0.8"), std::string::npos) << o.output;
    EXPECT_NE(o.output.find("export-lammps --bed"), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(run_cli("export-lammps --out " + out.string() + kSmall + gas + " --bed " + bed.string()).rc, 0);
    fs::remove_all(out);
  }
  // A vertical vibration over the whole withdrawal is written as wiggle on both walls.
  const fs::path out = fresh("vibration_vertical");
  const auto o = run_cli("export-lammps --out " + out.string() + kSmall + " --bed " + bed.string() + shake);
  ASSERT_EQ(o.rc, 0) << o.output;
  std::ifstream deck(out / "in.rodpull");
  const std::string text{std::istreambuf_iterator<char>(deck), std::istreambuf_iterator<char>()};
  std::size_t wiggles = 0;
  for (std::size_t at = text.find(" wiggle z "); at != std::string::npos; at = text.find(" wiggle z ", at + 1))
    ++wiggles;
  EXPECT_EQ(wiggles, 2u) << text;
  fs::remove_all(out);
  fs::remove_all(bed.parent_path());
}

// `check --bed` prints the bed's packing and U_mf at its porosity, the model's and Ergun's; the
// latter's balance, 150 (1 - eps)/eps^3 Re + 1.75/eps^3 Re^2 = Ar, is solved here again from the
// printed porosity (the model's is checked in tests/physics/test_gas.cpp).
TEST(LammpsCli, CheckWithABedPrintsItsMinimumFluidizationVelocity) {
  const fs::path dir = exported_scenario("check_bed");
  const auto o = run_cli("check" + kSmall + " --bed " + (dir / "initial.data").string());
  ASSERT_EQ(o.rc, 0) << o.output;
  const auto at = o.output.find("at its porosity ");
  ASSERT_NE(at, std::string::npos) << o.output;
  const double eps = std::stod(o.output.substr(at + 16));
  const auto u_at = o.output.find("(Ergun's: ", at);
  ASSERT_NE(u_at, std::string::npos) << o.output;
  const double printed = std::stod(o.output.substr(u_at + 10));
  const double mu = 1.81e-5, rho_g = 1.204, d = 1.6e-3, ar = rho_g * (2500.0 - rho_g) * 9.8 * d * d * d / (mu * mu);
  const double a = 1.75 / (eps * eps * eps), b = 150.0 * (1.0 - eps) / (eps * eps * eps);
  const double re = (-b + std::sqrt(b * b + 4.0 * a * ar)) / (2.0 * a);
  EXPECT_GT(eps, 0.2);
  EXPECT_LT(eps, 1.0);
  EXPECT_NEAR(printed, re * mu / (rho_g * d), 1e-3 * printed) << o.output;
  fs::remove_all(dir);
}

TEST(LammpsCli, ExistingOutputDirectoryIsNeverTouched) {
  const fs::path out = fresh("existing");
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "mine";
  const auto o = run_cli("export-lammps --out " + out.string() + kSmall);
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_TRUE(fs::exists(out / "keep.txt"));
  EXPECT_FALSE(fs::exists(out / "in.rodpull"));
  fs::remove_all(out);
}

TEST(LammpsCli, DataFileBedMustFitTheScenario) {
  const fs::path src = exported_scenario("bed");
  const std::string bed = (src / "initial.data").string();
  // A narrower container than the bed's grains.
  fs::path out = fresh("narrow");
  auto o =
      run_cli("export-lammps --bed " + bed + " --out " + out.string() + kSmall + " --set container.diameter_m=0.0095");
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("container.diameter_m"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(out));
  o = run_cli("pull --bed " + bed + " --out " + out.string() + kSmall + " --set container.diameter_m=0.0095");
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_FALSE(fs::exists(out));
  // A rod depth that does not match the rod in the file.
  o = run_cli("pull --bed " + bed + " --out " + out.string() + kSmall + " --set rod.depth_m=0.009");
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("rod.depth_m"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(out));
  // The matching scenario is accepted.
  o = run_cli("export-lammps --bed " + bed + " --out " + out.string() + kSmall);
  EXPECT_EQ(o.rc, 0) << o.output;
  EXPECT_TRUE(fs::exists(out / "bed.data"));
  fs::remove_all(out);
  fs::remove_all(src);
}

TEST(LammpsCli, PrepareRelaxesADataFileBedWithoutDepositingIt) {
  const fs::path src = exported_scenario("relax");
  const fs::path out = fresh("relax");
  const auto o = run_cli("prepare --bed " + (src / "initial.data").string() + " --out " + out.string() + kSmall +
                         " --set preparation.relax_block_steps=200 --set preparation.max_relax_blocks=1 "
                         "--set preparation.final_steps=100 --threads 1");
  ASSERT_EQ(o.rc, 0) << o.output;
  EXPECT_TRUE(fs::exists(out / "bed.h5"));
  const auto p = nlohmann::json::parse(std::ifstream(out / "preparation.json"));
  EXPECT_EQ(p["sediment_steps"], 0);
  EXPECT_EQ(p["relax_blocks"], 1);
  const auto m = nlohmann::json::parse(std::ifstream(src / "export.json"));
  EXPECT_EQ(p["grains_kept"], m["grains"]);  // nothing trimmed
  EXPECT_EQ(p["rod_spheres"], m["rod_spheres"]);
  // A bed.h5 is already prepared: refused.
  const fs::path again = fresh("relax_again");
  EXPECT_EQ(run_cli("prepare --bed " + (out / "bed.h5").string() + " --out " + again.string() + kSmall).rc, 1);
  EXPECT_FALSE(fs::exists(again));
  fs::remove_all(out);
  fs::remove_all(src);
}

TEST(LammpsCli, ImportRefusesWhatIsNotAFinishedExport) {
  const fs::path out = fresh("import_out");
  auto o = run_cli("import-lammps " + fs::temp_directory_path().string() + " --out " + out.string());
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("export-lammps"), std::string::npos) << o.output;
  const fs::path src = exported_scenario("import");  // exported, never run
  std::ofstream(src / "log.lammps")
      << "LAMMPS (29 Sep 2021 - Update 2)\nERROR: Lost atoms: original 4348 current 4347\n";
  o = run_cli("import-lammps " + src.string() + " --out " + out.string());
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("did not finish"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("Lost atoms"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(out));
  // Issue 27: the scenario beside the run edited after the export is refused, naming the key
  // (it used to be read, interpreting the LAMMPS run with other parameters).
  std::string text;
  {
    std::ifstream in(src / "scenario.toml");
    text.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  const std::size_t at = text.find("density_kg_m3 = 2500");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, std::string("density_kg_m3 = 2500").size(), "density_kg_m3 = 2600");
  std::ofstream(src / "scenario.toml", std::ios::trunc) << text;
  o = run_cli("import-lammps " + src.string() + " --out " + out.string());
  EXPECT_EQ(o.rc, 1) << o.output;
  EXPECT_NE(o.output.find("differs from the scenario the deck was exported with"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("key 'material.density_kg_m3' = 2600, exported as 2500"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(src);
}

}  // namespace
}  // namespace rodpull
