// Packing-fraction control: the bisection on mu_prep against an analytic phi(mu_prep) curve,
// and the target key's validation.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "rodpull/core/error.hpp"
#include "rodpull/scenario/packing_control.hpp"
#include "rodpull_test/cli.hpp"

namespace rodpull::scenario {
namespace {

// A smooth decreasing curve like the measured one (0.618 at 0.05, 0.573 at 1), and its inverse.
double curve(double mu) { return 0.618 - 0.045 * std::log(mu / kMuPrepMin) / std::log(kMuPrepMax / kMuPrepMin); }
double inverse(double phi) {
  return kMuPrepMin * std::exp((0.618 - phi) / 0.045 * std::log(kMuPrepMax / kMuPrepMin));
}

TEST(PackingControl, BisectionFindsTheFrictionOfAnAnalyticCurve) {
  for (double target : {0.58, 0.59, 0.6, 0.61}) {
    int calls = 0;
    const MuPrepSearch r = find_mu_prep(target, 1e-4, {}, [&](double mu) { ++calls; return curve(mu); });
    ASSERT_TRUE(r.reached) << target;
    EXPECT_NEAR(r.phi_core, target, 1e-4);
    EXPECT_NEAR(std::log(r.mu_prep), std::log(inverse(target)), 0.01) << target;
    EXPECT_EQ(static_cast<int>(r.evaluated.size()), calls);
    EXPECT_LE(calls, 12);
  }
}

TEST(PackingControl, BisectionEscapesAJumpAtTheTarget) {
  // The trend plus a jump of 0.008 right at the target's friction, and bed-to-bed scatter: a
  // plain bisection closes on the jump and never gets within the tolerance.
  const double target = 0.6, mu_jump = inverse(target);
  auto jagged = [&](double mu) {
    const double scatter = 0.003 * std::sin(977.0 * std::log(mu));
    return curve(mu) + (mu < mu_jump ? 0.004 : -0.004) + scatter;
  };
  const MuPrepSearch r = find_mu_prep(target, 0.0025, {}, jagged, 14);
  ASSERT_TRUE(r.reached);
  EXPECT_NEAR(jagged(r.mu_prep), target, 0.0025);
}

TEST(PackingControl, KnownBedsAreNotPreparedAgain) {
  const MuPrepSearch first = find_mu_prep(0.6, 1e-4, {}, curve);
  std::vector<PhiPoint> known = first.evaluated;
  int calls = 0;
  const MuPrepSearch again = find_mu_prep(0.6, 1e-4, known, [&](double mu) { ++calls; return curve(mu); });
  EXPECT_EQ(calls, 0);  // the answer is among the known beds
  EXPECT_EQ(again.mu_prep, first.mu_prep);
  // A second target starts from the tightest bracket the known beds give: fewer new beds.
  int fresh = 0, reuse = 0;
  find_mu_prep(0.605, 1e-4, {}, [&](double mu) { ++fresh; return curve(mu); });
  find_mu_prep(0.605, 1e-4, known, [&](double mu) { ++reuse; return curve(mu); });
  EXPECT_LT(reuse, fresh);
}

TEST(PackingControl, UnreachableTargetReportsTheRange) {
  const MuPrepSearch r = find_mu_prep(0.63, 1e-3, {}, curve);
  EXPECT_FALSE(r.reached);
  EXPECT_DOUBLE_EQ(r.phi_densest, curve(kMuPrepMin));
  EXPECT_DOUBLE_EQ(r.phi_loosest, curve(kMuPrepMax));
  EXPECT_EQ(r.evaluated.size(), 2u);  // only the two ends were prepared
}

TEST(PackingControl, TargetOutsideTheProtocolIsRejectedBeforeAnything) {
  const auto out = std::filesystem::temp_directory_path() / "rodpull_target_063";
  std::filesystem::remove_all(out);
  const auto o = test::run_cli("run --out " + out.string() + " --set preparation.target_phi_core=0.63");
  EXPECT_EQ(o.rc, 1);
  EXPECT_NE(o.output.find("key 'preparation.target_phi_core' = 0.63"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("allowed: 0 (no target) or [0.575, 0.615]"), std::string::npos) << o.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(PackingControl, CalibrationBedIsTheScenarioWhenItIsSmall) {
  const Scenario s = resolve(parse("", "test", {"container.diameter_m=0.012", "container.fill_height_m=0.02",
                                                 "rod.depth_m=0.008", "preparation.target_phi_core=0.6"}),
                             "test");
  const Scenario c = calibration_scenario(s, 0.3);
  EXPECT_EQ(c.container_radius, s.container_radius);
  EXPECT_EQ(c.fill_height, s.fill_height);
  EXPECT_EQ(c.values.real("preparation.mu_prep"), 0.3);
  // The default container (20 mm, 12.5 Dg) is calibrated in a 7.5 Dg one.
  const Scenario d = calibration_scenario(resolve(Values{}, "default"), 0.3);
  EXPECT_DOUBLE_EQ(2.0 * d.container_radius, 7.5 * d.grain_diameter);
  // The identity ignores what does not shape the bed.
  const Scenario w = resolve(parse("", "test", {"container.diameter_m=0.012", "container.fill_height_m=0.02",
                                                 "rod.depth_m=0.008", "withdrawal.speed_m_s=0.002",
                                                 "preparation.target_phi_core=0.61"}),
                             "test");
  EXPECT_EQ(calibration_identity(s), calibration_identity(w));
  const Scenario seed = resolve(parse("", "test", {"container.diameter_m=0.012", "container.fill_height_m=0.02",
                                                    "rod.depth_m=0.008", "simulation.seed=5"}),
                                "test");
  EXPECT_NE(calibration_identity(s), calibration_identity(seed));
}

}  // namespace
}  // namespace rodpull::scenario
