// Experiment tables and run directories as rows: φ = M/(ρV), N_hydro, μ, n with h and h0 (D7).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <unistd.h>

#include "rodpull/analysis/law.hpp"
#include "rodpull/analysis/table.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull_test/scratch.hpp"

namespace rodpull::analysis {
namespace {

namespace fs = std::filesystem;

using rodpull::test::ScratchCleanup;

fs::path scratch(const std::string& name) {
  static const ScratchCleanup cleanup{rodpull::test::scratch_path("rodpull_test_table")};
  fs::create_directories(cleanup.dir);
  return cleanup.dir / name;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

TEST(Table, PhiFromMassAndVolumeAndDerivedQuantities) {
  const auto path = scratch("mass.csv");
  write(path,
        "# comment lines are skipped\n"
        "run,mass_kg,volume_m3,grain_diameter_m,rod_diameter_m,depth_m,displacement_m,force_N,note\n"
        "a,0.32,2.2e-4,4e-4,1.2e-3,0.045,0.004,0.1,\"kept, ignored\"\n");
  const auto rows = read_experiment_table(path.string(), 2500);
  ASSERT_EQ(rows.size(), 1u);
  const auto& r = rows[0];
  EXPECT_NEAR(r.phi, 0.32 / (2500 * 2.2e-4), 1e-15);
  EXPECT_DOUBLE_EQ(r.measured_depth_m, 0.045 - 0.004);
  const auto d = derive_rows(rows, 0.1, Material{2500, 9.8})[0];
  const double n_hydro = std::numbers::pi * 2500 * r.phi * 9.8 * 0.045 * 0.045 * 1.2e-3 / 2;
  EXPECT_NEAR(d.N_hydro_N, n_hydro, 1e-15);
  EXPECT_NEAR(d.mu_hydro, 0.1 / n_hydro, 1e-12);
  EXPECT_NEAR(d.size_ratio, 1.0 / 3.0, 1e-15);
  // n with h solves Eq. (6) at h = 41 mm; the h0 variant at 45 mm is smaller.
  const double A = 0.1 * std::numbers::pi * 2500 * r.phi * 9.8 * 0.041;
  EXPECT_NEAR(4e-4 * 4e-4 * d.n * d.n + 1.2e-3 * 4e-4 * d.n, 0.1 / A, 1e-12 * 0.1 / A);
  EXPECT_LT(d.n_h0, d.n);
  EXPECT_NEAR(d.A_Pa, A, 1e-9);
}

TEST(Table, DensityColumnAndPhiColumn) {
  const auto path = scratch("phi.csv");
  write(path,
        "phi,grain_diameter_m,rod_diameter_m,depth_m,force_N,density_kg_m3,measured_depth_m\n"
        "0.58,8e-4,8e-4,0.045,0.05,2600,0.042\n");
  const auto r = read_experiment_table(path.string(), 2500)[0];
  EXPECT_DOUBLE_EQ(r.phi, 0.58);
  EXPECT_DOUBLE_EQ(r.density_kg_m3, 2600);
  EXPECT_DOUBLE_EQ(r.measured_depth_m, 0.042);
}

TEST(Table, RunDirectoryFixture) {
  const auto dir = scratch("run_a");
  write(dir / "result.json", R"({"n_grains": 20000, "grain_diameter_m": 1.6e-3, "rod_diameter_m": 1.125e-3,
      "initial_depth_m": 0.035, "phi_global": 0.605, "force_mean_N": 0.012, "force_std_N": 0.001})");
  const auto rows = read_experiment_inputs({dir.string()}, 2500);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_DOUBLE_EQ(rows[0].phi, 0.605);
  EXPECT_DOUBLE_EQ(rows[0].grain_diameter_m, 1.6e-3);
  EXPECT_DOUBLE_EQ(rows[0].depth_m, 0.035);
  EXPECT_DOUBLE_EQ(rows[0].measured_depth_m, 0.035);
  EXPECT_DOUBLE_EQ(rows[0].force_N, 0.012);
  EXPECT_EQ(rows[0].source, dir.string());
  write(dir.parent_path() / "bad_run" / "result.json", R"({"phi_global": 0.6})");
  EXPECT_THROW(read_run_directory((dir.parent_path() / "bad_run").string(), 2500), InputError);
}

std::string refusal(const std::string& text) {
  const auto path = scratch("bad.csv");
  write(path, text);
  try {
    read_experiment_table(path.string(), 2500);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(Table, Refusals) {
  const std::string cols = "phi,grain_diameter_m,rod_diameter_m,depth_m,force_N\n";
  EXPECT_NE(
      refusal("phi,grain_diameter_m,rod_diameter_m,depth_m\n0.6,1e-3,1e-3,0.04\n").find("missing column 'force_N'"),
      std::string::npos);
  EXPECT_NE(refusal("grain_diameter_m,rod_diameter_m,depth_m,force_N\n1e-3,1e-3,0.04,0.1\n").find("'phi'"),
            std::string::npos);
  EXPECT_NE(refusal("mass_kg,grain_diameter_m,rod_diameter_m,depth_m,force_N\n0.3,1e-3,1e-3,0.04,0.1\n")
                .find("missing column 'volume_m3'"),
            std::string::npos);
  const std::string zero = refusal(cols + "0.6,1e-3,1e-3,0.04,0\n");
  EXPECT_NE(zero.find("force_N = 0 is out of range"), std::string::npos) << zero;
  EXPECT_NE(zero.find("bad.csv:2"), std::string::npos) << zero;
  EXPECT_NE(refusal(cols + "0.6,1e-3,1e-3,0.04,-0.1\n").find("force_N = -0.1"), std::string::npos);
  EXPECT_NE(refusal(cols + "1.3,1e-3,1e-3,0.04,0.1\n").find("phi = 1.3"), std::string::npos);
  EXPECT_NE(refusal(cols + "0.6,0,1e-3,0.04,0.1\n").find("grain_diameter_m = 0"), std::string::npos);
  EXPECT_NE(refusal(cols + "0.6,1e-3,1e-3,0.04,abc\n").find("'abc', which is not a number"), std::string::npos);
  EXPECT_NE(refusal(cols + "0.6,1e-3,1e-3,0.04\n").find("4 cells"), std::string::npos);
  EXPECT_NE(refusal(cols).find("no rows"), std::string::npos);
  EXPECT_THROW(read_experiment_inputs({"/nonexistent/table.csv"}, 2500), InputError);
}

}  // namespace
}  // namespace rodpull::analysis
