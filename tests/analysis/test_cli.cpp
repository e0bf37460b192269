// The analysis subcommands through the built binary: JSON keys of interface.md, the three
// commands of the README section, and every refusal's message and exit code 1.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "rodpull_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;

using rodpull::test::ScratchCleanup;

struct Result {
  int rc;
  std::string out;
};

Result run(const std::string& args) {
  const std::string cmd = std::string(RODPULL_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string example(const std::string& name) { return std::string(RODPULL_SOURCE_DIR) + "/examples/" + name; }

fs::path scratch() {
  static const ScratchCleanup cleanup{rodpull::test::scratch_path("rodpull_test_cli")};
  fs::create_directories(cleanup.dir);
  return cleanup.dir;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

/// Expects exit code 1 and every fragment in the message.
void expect_refusal(const std::string& args, std::initializer_list<const char*> fragments) {
  const Result r = run(args);
  EXPECT_EQ(r.rc, 1) << args << "\n" << r.out;
  for (const char* f : fragments) EXPECT_NE(r.out.find(f), std::string::npos) << args << "\n" << r.out;
}

TEST(Cli, SteadyJsonKeys) {
  const Result r = run("steady " + example("records/run01.csv") + " --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"force_mean_N", "force_std_N", "steady_start_s", "steady_end_s", "F_end_N", "sigma_end_N",
                        "yield_time_s", "yield_force_N", "displacement_mean_m"})
    EXPECT_TRUE(j.contains(k)) << k;
  // The record's comment line states its plateau 2.162778e-02 N (2 % noise).
  EXPECT_NEAR(j["force_mean_N"].get<double>(), 2.162778e-02, 0.01 * 2.162778e-02);
}

TEST(Cli, SteadyRefusals) {
  const std::string rec = example("records/run01.csv");
  expect_refusal("steady " + rec + " --force-column load_N", {"missing column 'load_N'", "run01.csv"});
  expect_refusal("steady " + rec + " --displacement-column dz", {"missing column 'dz'"});
  expect_refusal("steady " + rec + " --window 1e6", {"--window", "out of range"});
  expect_refusal("steady " + rec + " --window 0", {"--window", "> 0"});
  expect_refusal("steady /nonexistent/rec.csv", {"/nonexistent/rec.csv", "cannot open"});
  expect_refusal("steady", {"no RECORD.csv"});
  const auto d = scratch();
  write(d / "back.csv", "time_s,force_N\n0,1\n1,1\n0.5,1\n");
  expect_refusal("steady " + (d / "back.csv").string(), {"does not increase"});
  // A run log whose volume is in the wrong unit (phi = 1.3e5): refused before any record is read.
  write(d / "runs.csv",
        "record,mass_kg,volume_m3,grain_diameter_m,rod_diameter_m,depth_m\n"
        "records/run01.csv,0.32,1e-9,0.0004,0.0012,0.045\n");
  expect_refusal("steady --runs " + (d / "runs.csv").string(), {"phi = 1.28e+05", "packing fraction in (0, 1)"});
}

TEST(Cli, LawPredictJsonAndRefusals) {
  const Result r = run("law predict --phi 0.59 --grain-diameter 0.4e-3 --rod-diameter 1.2e-3 --depth 0.045 --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["n"].get<double>(), 62, 0.5);
  EXPECT_NEAR(j["jam_radius_m"].get<double>(), 62 * 0.4e-3, 0.5 * 0.4e-3);
  EXPECT_TRUE(j.contains("force_N"));
  EXPECT_TRUE(j.contains("A_Pa"));
  expect_refusal("law predict --phi 0.62 --grain-diameter 0.4e-3 --rod-diameter 1.2e-3 --depth 0.045",
                 {"--phi = 0.62", "phi_c = 0.62"});
  expect_refusal("law predict --phi 0.6 --phi-c 0.59 --grain-diameter 0.4e-3 --rod-diameter 1.2e-3 --depth 0.045",
                 {"phi_c = 0.59"});
  expect_refusal("law predict --phi 0.59 --grain-diameter -1 --rod-diameter 1.2e-3 --depth 0.045",
                 {"--grain-diameter = -1"});
  expect_refusal("law predict --phi 0.59 --rod-diameter 1.2e-3 --depth 0.045", {"--grain-diameter"});
  expect_refusal("law", {"subcommand"});
}

TEST(Cli, LawFitJsonOnExampleAndRunDirectory) {
  const Result r = run("law fit " + example("synthetic_experiment.csv") + " --json");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"alpha", "n0", "phi_c", "beta", "mu_star"}) {
    EXPECT_TRUE(j.contains(k)) << k;
    if (std::string(k) != "mu_star") {
      EXPECT_GT(j["stderr"][k].get<double>(), 0) << k;
    }
  }
  EXPECT_EQ(j["points"].get<int>(), 32);
  // A run directory is a row too.
  const auto d = scratch() / "sim_run";
  write(d / "result.json", R"({"phi_global": 0.59, "grain_diameter_m": 8e-4, "rod_diameter_m": 8e-4,
      "initial_depth_m": 0.045, "force_mean_N": 0.05})");
  const Result r2 = run("law fit " + example("synthetic_experiment.csv") + " " + d.string() + " --json");
  ASSERT_EQ(r2.rc, 0) << r2.out;
  EXPECT_EQ(nlohmann::json::parse(r2.out)["points"].get<int>(), 33);
  const Result joint = run("law fit " + example("synthetic_experiment.csv") + " --joint");
  EXPECT_EQ(joint.rc, 0) << joint.out;
  EXPECT_NE(joint.out.find("method joint"), std::string::npos) << joint.out;
}

TEST(Cli, LawFitRefusals) {
  const auto d = scratch();
  const std::string head = "phi,grain_diameter_m,rod_diameter_m,depth_m,force_N\n";
  std::string one_ratio = head, dense = head, few = head, zero = head;
  for (int k = 0; k < 8; ++k) {
    // Eq. (8) with the paper's parameters and a ±3 % alternating scatter.
    const double phi = 0.55 + 0.006 * k, dg = 4e-4, rod = 1.2e-3;
    const double n = 0.35 * std::pow(dg / rod, -0.56) * std::pow(0.62 - phi, -1.3);
    const double force = 0.1 * M_PI * 2500 * phi * 9.8 * 0.045 * n * dg * (rod + n * dg) * (k % 2 ? 1.03 : 0.97);
    one_ratio += fmt::format("{},{},{},0.045,{}\n", phi, dg, rod, force);
    dense += fmt::format("{},{},{},0.045,{}\n", phi + 0.08, k % 2 ? dg : 2 * dg, rod, force);
  }
  few += "0.56,4e-4,1.2e-3,0.045,0.03\n0.58,8e-4,8e-4,0.045,0.03\n";
  zero += "0.56,4e-4,1.2e-3,0.045,0.0\n";
  write(d / "one.csv", one_ratio);
  write(d / "dense.csv", dense);
  write(d / "few.csv", few);
  write(d / "zero.csv", zero);
  write(d / "nocol.csv", "phi,grain_diameter_m,rod_diameter_m,force_N\n0.56,4e-4,1.2e-3,0.03\n");
  expect_refusal("law fit " + (d / "one.csv").string(), {"1 size ratio", "--alpha"});
  EXPECT_EQ(run("law fit " + (d / "one.csv").string() + " --alpha 0.56").rc, 0);
  expect_refusal("law fit " + (d / "dense.csv").string(), {"at or above the initial phi_c = 0.62"});
  expect_refusal("law fit " + (d / "few.csv").string() + " --alpha 0.56", {"need at least 4"});
  expect_refusal("law fit " + (d / "zero.csv").string(), {"zero.csv:2", "force_N = 0 is out of range", "> 0"});
  expect_refusal("law fit " + (d / "nocol.csv").string(), {"missing column 'depth_m'"});
  expect_refusal("law fit " + example("synthetic_experiment.csv") + " --joint --alpha 0.5", {"excludes"});
  expect_refusal("law fit /nonexistent.csv", {"/nonexistent.csv"});
}

TEST(Cli, ThreeCommandsOnTheExampleRecordsAndReport) {
  const auto d = scratch() / "three";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string table = (d / "experiment.csv").string();
  const Result s = run("steady --runs " + example("runs.csv") + " --out " + table);
  ASSERT_EQ(s.rc, 0) << s.out;
  expect_refusal("steady --runs " + example("runs.csv") + " --out " + table, {"exists", "--force"});
  const Result f = run("law fit " + table + " --json");
  ASSERT_EQ(f.rc, 0) << f.out;
  EXPECT_EQ(nlohmann::json::parse(f.out)["points"].get<int>(), 12);
  const Result rep = run("report " + table);
  ASSERT_EQ(rep.rc, 0) << rep.out;
  for (const char* name :
       {"analysis.csv", "curves.csv", "fit.json", "fig4a_force.png", "fig4a_force.pdf", "fig4b_mu.png", "fig4b_mu.pdf",
        "fig8a_n.png", "fig8a_n.pdf", "fig8b_collapse.png", "fig8b_collapse.pdf", "index.html"})
    EXPECT_TRUE(fs::exists(d / "report" / name)) << name;
  // Drawn again: the report's own directory is replaced (derived output), the figures redrawn.
  std::ofstream(d / "report" / "fit.json") << "stale\n";
  ASSERT_EQ(run("report " + table).rc, 0);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(d / "report" / "fit.json"))["points"].get<int>(), 12);
  EXPECT_TRUE(fs::exists(d / "report" / "index.html"));
  // A directory that is not a report is never replaced without --force (then kept aside).
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine" / "notes.txt") << "mine\n";
  expect_refusal("report " + table + " --out " + (d / "mine").string(), {"exists", "--force"});
  EXPECT_TRUE(fs::exists(d / "mine" / "notes.txt"));
  EXPECT_EQ(run("report " + table + " --out " + (d / "mine").string() + " --force").rc, 0);
  bool kept = false;
  for (const auto& e : fs::directory_iterator(d))
    kept = kept || (e.path().filename().string().rfind("mine.replaced-", 0) == 0 && fs::exists(e.path() / "notes.txt"));
  EXPECT_TRUE(kept);
}

}  // namespace
