// Packing-fraction control: the bisection on mu_prep against an analytic phi(mu_prep) curve,
// and the target key's validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "rodpull/core/error.hpp"
#include "rodpull/scenario/packing_control.hpp"
#include "rodpull_test/cli.hpp"

namespace rodpull::scenario {
namespace {

// A smooth decreasing curve like the measured one (0.618 at 0.05, 0.573 at 1), and its inverse.
double curve(double mu) { return 0.618 - 0.045 * std::log(mu / kMuPrepMin) / std::log(kMuPrepMax / kMuPrepMin); }
double inverse(double phi) { return kMuPrepMin * std::exp((0.618 - phi) / 0.045 * std::log(kMuPrepMax / kMuPrepMin)); }

TEST(PackingControl, BisectionFindsTheFrictionOfAnAnalyticCurve) {
  for (double target : {0.58, 0.59, 0.6, 0.61}) {
    int calls = 0;
    const MuPrepSearch r = find_mu_prep(target, 1e-4, {}, [&](double mu) {
      ++calls;
      return curve(mu);
    });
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
  const MuPrepSearch again = find_mu_prep(0.6, 1e-4, known, [&](double mu) {
    ++calls;
    return curve(mu);
  });
  EXPECT_EQ(calls, 0);  // the answer is among the known beds
  EXPECT_EQ(again.mu_prep, first.mu_prep);
  // A second target starts from the tightest bracket the known beds give: fewer new beds.
  int fresh = 0, reuse = 0;
  find_mu_prep(0.605, 1e-4, {}, [&](double mu) {
    ++fresh;
    return curve(mu);
  });
  find_mu_prep(0.605, 1e-4, known, [&](double mu) {
    ++reuse;
    return curve(mu);
  });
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
  for (const char* target : {"0.57", "0.5"}) {
    const auto out = std::filesystem::temp_directory_path() / (std::string("rodpull_target_") + target);
    std::filesystem::remove_all(out);
    const auto o = test::run_cli("run --out " + out.string() + " --set preparation.target_phi_core=" + target);
    EXPECT_EQ(o.rc, 1);
    EXPECT_NE(o.output.find(std::string("key 'preparation.target_phi_core' = ") + target), std::string::npos)
        << o.output;
    EXPECT_NE(o.output.find("allowed: 0 (no target) or [0.575, 0.64]"), std::string::npos) << o.output;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

// A tap curve like the measured one: a fast rise from 0.618, levelling off at 0.630.
double tap_curve(std::uint64_t n) { return 0.618 + 0.012 * (1.0 - std::exp(-static_cast<double>(n) / 3.0)); }

TEST(PackingControl, TapScanStopsAtTheClosestOfTheFirstBedsWithinTheTolerance) {
  for (double target : {0.618, 0.622, 0.626, 0.629}) {
    std::vector<std::uint64_t> asked;
    const TapSearch r = find_taps(target, 0.0025, {}, [&](std::uint64_t n) {
      asked.push_back(n);
      return tap_curve(n);
    });
    ASSERT_TRUE(r.reached) << target;
    EXPECT_NEAR(r.phi_core, target, 0.0025);
    EXPECT_DOUBLE_EQ(r.phi_core, tap_curve(r.taps));
    // Counts asked in order 0, 1, 2, ... (one bed tapped further and further) ...
    for (std::size_t k = 0; k < asked.size(); ++k) EXPECT_EQ(asked[k], k);
    // ... up to one past the best: the next tap was farther from the target (or the scan ended).
    ASSERT_EQ(asked.size(), r.taps + 2) << target;
    EXPECT_GT(std::fabs(tap_curve(r.taps + 1) - target), std::fabs(r.phi_core - target) - 1e-15);
    // And the best is the closest of every count asked.
    for (std::uint64_t n : asked) EXPECT_LE(std::fabs(r.phi_core - target), std::fabs(tap_curve(n) - target));
  }
  // 0.629: first within 0.0025 at 4 taps (0.6268); the scan goes on while the beds get closer and
  // ends at 8 (0.6292).
  const TapSearch r = find_taps(0.629, 0.0025, {}, tap_curve);
  std::uint64_t first_inside = 0;
  while (std::fabs(tap_curve(first_inside) - 0.629) > 0.0025) ++first_inside;
  EXPECT_GT(r.taps, first_inside);
}

TEST(PackingControl, TapScanUsesKnownBedsAndReportsAnUnreachedTarget) {
  const TapSearch first = find_taps(0.627, 0.0025, {}, tap_curve);
  std::vector<TapPoint> known = first.evaluated;
  int calls = 0;
  const TapSearch again = find_taps(0.627, 0.0025, known, [&](std::uint64_t n) {
    ++calls;
    return tap_curve(n);
  });
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(again.taps, first.taps);
  // Above the plateau: every count up to kTapsMax is tried, the densest and the untapped bed reported.
  const TapSearch high = find_taps(0.636, 0.0025, {}, tap_curve);
  EXPECT_FALSE(high.reached);
  EXPECT_EQ(high.evaluated.size(), kTapsMax + 1);
  EXPECT_DOUBLE_EQ(high.phi_untapped, tap_curve(0));
  EXPECT_DOUBLE_EQ(high.phi_densest, tap_curve(kTapsMax));
  EXPECT_EQ(high.taps, kTapsMax);
}

TEST(PackingControl, DenseTargetsAreCalibratedWithTapsWhichTheCacheKeyNames) {
  EXPECT_EQ(knob_for_target(0.59), PackingKnob::friction);
  EXPECT_EQ(knob_for_target(kTargetPhiFrictionMax), PackingKnob::friction);
  EXPECT_EQ(knob_for_target(0.62), PackingKnob::taps);
  const std::vector<std::string> small = {"container.diameter_m=0.012", "container.fill_height_m=0.02",
                                          "rod.depth_m=0.008", "preparation.target_phi_core=0.63"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> o = small;
    o.insert(o.end(), extra.begin(), extra.end());
    return resolve(parse("", "test", o), "test");
  };
  const Scenario s = with({});
  const Scenario t = tap_calibration_scenario(s, 7);
  EXPECT_EQ(t.values.integer("preparation.taps"), 7);
  EXPECT_EQ(t.values.real("preparation.mu_prep"), kMuPrepMin);
  EXPECT_EQ(t.values.real("preparation.target_phi_core"), 0.0);
  EXPECT_EQ(t.container_radius, s.container_radius);
  const std::string tapped = calibration_identity(s, PackingKnob::taps);
  EXPECT_NE(tapped, calibration_identity(s, PackingKnob::friction));
  EXPECT_EQ(tapped.rfind("knob=preparation.taps\n", 0), 0u);
  // The knob's own key and mu_prep (fixed by the tap protocol) do not split the tap key ...
  EXPECT_EQ(tapped, calibration_identity(with({"preparation.taps=3", "preparation.mu_prep=0.4"}), PackingKnob::taps));
  // ... the tap settings do, and split the friction key too.
  for (const char* k : {"preparation.tap_amplitude=0.5", "preparation.tap_period_s=0.06", "preparation.tap_mu=0.1"}) {
    EXPECT_NE(tapped, calibration_identity(with({k}), PackingKnob::taps)) << k;
    EXPECT_NE(calibration_identity(s), calibration_identity(with({k}))) << k;
  }
  EXPECT_NE(calibration_identity(s), calibration_identity(with({"preparation.taps=3"})));
}

TEST(PackingControl, CalibrationBedIsTheScenarioWhenItIsSmall) {
  const Scenario s = resolve(parse("", "test",
                                   {"container.diameter_m=0.012", "container.fill_height_m=0.02", "rod.depth_m=0.008",
                                    "preparation.target_phi_core=0.6"}),
                             "test");
  const Scenario c = calibration_scenario(s, 0.3);
  EXPECT_EQ(c.container_radius, s.container_radius);
  EXPECT_EQ(c.fill_height, s.fill_height);
  EXPECT_EQ(c.values.real("preparation.mu_prep"), 0.3);
  // The default container (20 mm, 12.5 Dg) is calibrated in a 7.5 Dg one.
  const Scenario d = calibration_scenario(resolve(Values{}, "default"), 0.3);
  EXPECT_DOUBLE_EQ(2.0 * d.container_radius, 7.5 * d.grain_diameter);
  // The identity ignores what does not shape the bed.
  const Scenario w = resolve(parse("", "test",
                                   {"container.diameter_m=0.012", "container.fill_height_m=0.02", "rod.depth_m=0.008",
                                    "withdrawal.speed_m_s=0.002", "preparation.target_phi_core=0.61"}),
                             "test");
  EXPECT_EQ(calibration_identity(s), calibration_identity(w));
  const Scenario seed = resolve(
      parse("", "test",
            {"container.diameter_m=0.012", "container.fill_height_m=0.02", "rod.depth_m=0.008", "simulation.seed=5"}),
      "test");
  EXPECT_NE(calibration_identity(s), calibration_identity(seed));
  // The preparation gas splits the key when it flows, and leaves the keys of beds cached before
  // it existed as they were when it does not.
  const Scenario gas = resolve(parse("", "test",
                                     {"container.diameter_m=0.012", "container.fill_height_m=0.02", "rod.depth_m=0.008",
                                      "preparation.gas_velocity_over_umf=0.8"}),
                               "test");
  EXPECT_EQ(calibration_identity(s).find("gas_velocity_over_umf"), std::string::npos);
  EXPECT_EQ(bed_identity(s).find("gas_velocity_over_umf"), std::string::npos);
  EXPECT_NE(calibration_identity(gas).find("preparation.gas_velocity_over_umf=0.8"), std::string::npos);
  EXPECT_NE(bed_identity(gas), bed_identity(s));
}

// The feedback on the bed itself (run/packing_calibration.hpp): a bed that is denser than its
// calibration bed by a constant 0.017 and falls more steeply with the friction. Newton steps
// from the calibration curve's slope, then the secant of the bed's own points, reach each
// target within 0.0025 in at most 4 beds from the calibration's setting.
TEST(PackingControl, BedFeedbackCorrectsTheCalibrationBedsOffset) {
  auto bed = [](double mu) { return curve(mu) + 0.017 - 0.004 * std::log(mu / kMuPrepMin); };
  std::vector<std::pair<double, double>> cal;
  for (double mu : {0.05, 0.1, 0.2, 0.4, 1.0}) cal.emplace_back(mu, curve(mu));
  EXPECT_NEAR(curve_slope(cal, 0.2), -0.045 / std::log(kMuPrepMax / kMuPrepMin), 1e-9);
  for (double target : {0.59, 0.60, 0.61, 0.62, 0.63}) {
    double mu = std::clamp(inverse(target), kMuPrepMin, kMuPrepMax);  // the calibration's answer
    std::vector<BedPoint> beds;
    for (int k = 0; k < 6; ++k) {
      beds.push_back({mu, 0, bed(mu), 0.0});
      if (std::fabs(beds.back().phi_core - target) <= 0.0025) break;
      mu = next_mu_prep(beds, target, cal);
    }
    EXPECT_NEAR(beds.back().phi_core, target, 0.0025) << target;
    EXPECT_LE(beds.size(), 4u) << target;
  }
}

// Pooled adjacent violators, by hand: (0.1, 0.600) and (0.2, 0.610) violate the fall and pool to
// 0.605 at their mean log(mu); (0.4, 0.580) stays. Linear between, flat beyond, and inverted.
TEST(PackingControl, MonotoneCurvePoolsTheNoiseAndInvertsTheTrend) {
  const MonotoneCurve c({{0.4, 0.580}, {0.1, 0.600}, {0.2, 0.610}});
  ASSERT_TRUE(c.usable());
  const double x0 = 0.5 * (std::log(0.1) + std::log(0.2)), x1 = std::log(0.4);
  EXPECT_NEAR(c.phi_at(std::exp(x0)), 0.605, 1e-12);
  EXPECT_NEAR(c.phi_at(0.4), 0.580, 1e-12);
  EXPECT_NEAR(c.phi_at(0.05), 0.605, 1e-12);
  EXPECT_NEAR(c.phi_at(0.9), 0.580, 1e-12);
  EXPECT_NEAR(c.phi_at(std::exp(0.5 * (x0 + x1))), 0.5925, 1e-12);
  EXPECT_NEAR(c.log_mu_at(0.5925), 0.5 * (x0 + x1), 1e-12);
  EXPECT_NEAR(c.log_mu_at(0.575), x1 + 0.005 / -kDefaultSlope, 1e-12);
  EXPECT_NEAR(c.log_mu_at(0.608), x0 - 0.003 / -kDefaultSlope, 1e-12);
  EXPECT_FALSE(MonotoneCurve({{0.1, 0.60}, {0.2, 0.61}}).usable());  // one pooled point: no trend
}

// A bed denser than its calibration bed by 0.017, calibrated up to mu_prep 0.4 only: from the
// first bed, a target that the move puts beyond the loosest calibration bed is sought on the
// curve's end moved (kDefaultSlope beyond it); one within the curve's range by the local slope.
TEST(PackingControl, OneBedMovesTheCalibrationCurveByItsOffsetBeyondItsEnd) {
  std::vector<std::pair<double, double>> cal;
  for (double mu : {0.05, 0.1, 0.2, 0.4}) cal.emplace_back(mu, curve(mu));
  const double mu0 = inverse(0.60);
  const double beyond = next_mu_prep({{mu0, 0, curve(mu0) + 0.017, 0}}, 0.60, cal);
  EXPECT_NEAR(std::log(beyond), std::log(0.4) + (0.60 - 0.017 - curve(0.4)) / kDefaultSlope, 1e-12);
  const double mu1 = inverse(0.61);
  const double within = next_mu_prep({{mu1, 0, curve(mu1) + 0.017, 0}}, 0.61, cal);
  EXPECT_NEAR(std::log(within), std::log(mu1) - 0.017 / curve_slope(cal, mu1), 1e-12);
}

// The paper's bed at target 0.59 with the quasi-static relaxation (preparation.relax_block_steps
// 1000; measured, bench/README.md "Preparation"): eleven calibration beds, then the first bed at
// their setting 0.1769 came out at 0.6080. The local slope asked next for 0.264 (0.6003), then
// 0.449 (0.5938), then 0.617 (0.5916, within the tolerance). The moved curve asks at once for a
// friction beyond 0.6, where the beds at 0.617 and 1 (0.5909) are within the tolerance.
TEST(PackingControl, PaperBedAtTheLooseEndTakesOneStep) {
  const std::vector<std::pair<double, double>> cal{
      {0.05, 0.6109},    {1.0, 0.5722},     {0.25142, 0.5793}, {0.14520, 0.6028}, {0.19574, 0.5849}, {0.17972, 0.5807},
      {0.16154, 0.5987}, {0.17006, 0.5929}, {0.17229, 0.5975}, {0.17596, 0.5932}, {0.17692, 0.5880}};
  const double mu = next_mu_prep({{0.17692, 0, 0.6080, 0}}, 0.59, cal);
  EXPECT_GT(mu, 0.6);
  EXPECT_LE(mu, kMuPrepMax);
  // The local slope alone (the two closest beds' secant takes over from the second bed on).
  EXPECT_LT(std::exp(std::log(0.17692) + (0.59 - 0.6080) / curve_slope(cal, 0.17692)), 0.3);
}

// The paper's bed at target 0.59, default scenario (measured, bench/README.md, "Preparation"):
// calibration beds 0.05 -> 0.6109, 1 -> 0.5752, 0.28918 -> 0.5881; the first bed at 0.28918
// came out at 0.5994. Moved by +0.0113 the target stays inside the curve's range, and no other
// calibration bed lies within a factor 3: a step at kDefaultSlope, to 0.541, above
// kQuasiStaticFromMuPrep, so the second bed is relaxed quasi-statically.
TEST(PackingControl, SecondBedOfTheLooseTargetRelaxesQuasiStatically) {
  const std::vector<std::pair<double, double>> cal{{0.05, 0.6109}, {1.0, 0.5752}, {0.28918, 0.5881}};
  const double mu = next_mu_prep({{0.28918, 0, 0.5994, 0}}, 0.59, cal);
  EXPECT_NEAR(std::log(mu), std::log(0.28918) + (0.59 - 0.5994) / kDefaultSlope, 1e-12);
  EXPECT_GE(mu, kQuasiStaticFromMuPrep);

  const Scenario s = resolve(parse("", "test", {}), "test");
  const Scenario q = quasi_static_relaxation(s);
  EXPECT_FALSE(relaxes_quasi_statically(s));
  EXPECT_TRUE(relaxes_quasi_statically(q));
  EXPECT_EQ(q.values.integer("preparation.relax_block_steps"), static_cast<long long>(kQuasiStaticBlockSteps));
  EXPECT_EQ(q.values.integer("preparation.max_relax_blocks"), static_cast<long long>(kQuasiStaticMaxBlocks));
  EXPECT_NE(bed_identity(q), bed_identity(s));  // its beds are cached apart
  // A larger cap of the user's is kept.
  const Scenario more =
      quasi_static_relaxation(resolve(parse("", "test", {"preparation.max_relax_blocks=2000"}), "test"));
  EXPECT_EQ(more.values.integer("preparation.max_relax_blocks"), 2000);
}

TEST(PackingControl, BedFeedbackStaysInsideTheBracketAndTheRange) {
  // Two beds on either side of the target: the next friction lies between them; a bed far too
  // loose at the lowest friction cannot ask for less.
  const std::vector<std::pair<double, double>> cal;
  const double mu = next_mu_prep({{0.1, 0, 0.605, 0}, {0.2, 0, 0.595, 0}}, 0.6, cal);
  EXPECT_GT(mu, 0.1);
  EXPECT_LT(mu, 0.2);
  EXPECT_NEAR(std::log(mu), 0.5 * (std::log(0.1) + std::log(0.2)), 0.05);
  EXPECT_NEAR(next_mu_prep({{kMuPrepMin, 0, 0.60, 0}}, 0.63, cal), kMuPrepMin, 1e-12);
  EXPECT_NEAR(next_mu_prep({{kMuPrepMax, 0, 0.60, 0}}, 0.50, cal), kMuPrepMax, 1e-12);
  // No slope from the curve: the default one.
  EXPECT_EQ(curve_slope(cal, 0.2), kDefaultSlope);
  EXPECT_NEAR(std::log(next_mu_prep({{0.2, 0, 0.600, 0}}, 0.597, cal)), std::log(0.2) + 0.003 / 0.015, 1e-9);
}

// The paper's bed at target 0.59 (bench/results/d219e2e/prepare_paper.md): friction saturates near
// 0.597, so the search stops at the first bed of saturated friction instead of two more.
TEST(PackingControl, SaturatedFrictionStillTooDenseStopsTheSearch) {
  const std::vector<BedPoint> measured{{0.2892, 0, 0.5994, 0}, {0.5411, 0, 0.5968, 0}};
  EXPECT_FALSE(loosest_friction_too_dense(measured, 0.59, 0.003));  // 0.94 was still worth a bed
  std::vector<BedPoint> more = measured;
  more.push_back({0.9404, 0, 0.5973, 0});
  EXPECT_TRUE(loosest_friction_too_dense(more, 0.59, 0.003));
  EXPECT_FALSE(loosest_friction_too_dense(more, 0.595, 0.003));  // 0.5973 is within 0.003 of 0.595
  // The default bed at target 0.58 (measured: 0.2274 -> 0.5970, 0.8624 -> 0.5858, then 0.9853
  // -> 0.5818, within the tolerance): a bed at 0.92 still 0.0035 too dense, on a secant that
  // falls 0.036 per unit log(mu), is worth the last tenth of the range; at 0.5868 it is not.
  EXPECT_FALSE(loosest_friction_too_dense({{0.2274, 0, 0.5970, 0}, {0.8624, 0, 0.5858, 0}}, 0.58, 0.003));
  EXPECT_FALSE(loosest_friction_too_dense({{0.8624, 0, 0.5858, 0}, {0.92, 0, 0.5835, 0}}, 0.58, 0.003));
  EXPECT_TRUE(loosest_friction_too_dense({{0.8624, 0, 0.5858, 0}, {0.92, 0, 0.5868, 0}}, 0.58, 0.003));
  // A tapped bed is another protocol; one bed gives no secant; a bed loose enough says nothing.
  EXPECT_FALSE(loosest_friction_too_dense({{0.5, 3, 0.60, 0}, {0.95, 3, 0.60, 0}}, 0.59, 0.003));
  EXPECT_FALSE(loosest_friction_too_dense({{0.95, 0, 0.60, 0}}, 0.59, 0.003));
  EXPECT_FALSE(loosest_friction_too_dense({{0.5, 0, 0.60, 0}, {0.95, 0, 0.588, 0}}, 0.59, 0.003));
  // And next_mu_prep alone would have asked for a bed closer still to kMuPrepMax.
  EXPECT_GT(next_mu_prep(more, 0.59, {}), 0.9404);
}

// Replicas (the same scenario with another seed) share seed_sibling_identity; another geometry
// does not. With the first seed's beds at the paper's geometry (measured, docs/validation.md:
// mu_prep 0.05 -> 0.6272, 0.0807 -> 0.6226, 0.0923 -> 0.6191, 0.1056 -> 0.6174), the first
// setting for target 0.62 lands inside the tolerance of the second seed's measured curve
// (0.0817 -> 0.6219, 0.0826 -> 0.6211, 0.179 -> 0.6081, interpolated in log mu_prep), where the
// calibration bed's setting needed two and three beds.
TEST(PackingControl, ReplicasSteerTheFirstBed) {
  auto scenario_with = [](std::vector<std::string> o) { return resolve(parse("", "test", o), "test"); };
  const std::string a = bed_identity(scenario_with({"simulation.seed=4928459"}));
  const std::string b = bed_identity(scenario_with({"simulation.seed=20190213"}));
  const std::string c = bed_identity(scenario_with({"simulation.seed=4928459", "container.diameter_m=0.03"}));
  EXPECT_NE(a, b);
  EXPECT_EQ(seed_sibling_identity(a), seed_sibling_identity(b));
  EXPECT_NE(seed_sibling_identity(a), seed_sibling_identity(c));
  EXPECT_EQ(seed_sibling_identity(a).find("simulation.seed"), std::string::npos);
  EXPECT_EQ(seed_sibling_identity(seed_sibling_identity(a)), seed_sibling_identity(a));

  const std::vector<BedPoint> first_seed{
      {0.05, 0, 0.6272, 0}, {0.0807, 0, 0.6226, 0}, {0.0923, 0, 0.6191, 0}, {0.1056, 0, 0.6174, 0}};
  const std::vector<std::pair<double, double>> second_seed{{0.0817, 0.6219}, {0.0826, 0.6211}, {0.179, 0.6081}};
  auto second = [&](double mu) {
    for (std::size_t k = 0; k + 1 < second_seed.size(); ++k) {
      const auto [m0, p0] = second_seed[k];
      const auto [m1, p1] = second_seed[k + 1];
      if (mu >= m0 && mu <= m1) return p0 + (p1 - p0) * std::log(mu / m0) / std::log(m1 / m0);
    }
    return std::nan("");
  };
  const double mu = next_mu_prep(first_seed, 0.62, {});
  EXPECT_GT(mu, 0.0817);
  EXPECT_LT(mu, 0.179);
  EXPECT_NEAR(second(mu), 0.62, 0.003) << mu;
}

}  // namespace
}  // namespace rodpull::scenario
