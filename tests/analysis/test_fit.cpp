// Fits of Eq. (7) recover known parameters from noisy synthetic tables, and refuse data that
// cannot constrain them. The synthetic forces come from Eq. (8) written out here, not from the
// library; only Eq. (6) (tested to invert Eq. 8 exactly) turns them into n.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "rodpull/analysis/fit.hpp"
#include "rodpull/analysis/law.hpp"
#include "rodpull/core/error.hpp"

namespace rodpull::analysis {
namespace {

struct Truth {
  double n0 = 0.35, phi_c = 0.62, alpha = 0.56, beta = 1.3;
};

/// A table like the paper's: four size ratios, φ drawn uniformly in 0.55-0.605, h ≈ 41 mm,
/// steady forces from Eq. (8) with log-normal scatter.
std::vector<JamPoint> synthetic_points(std::uint64_t seed, const Truth& t, double noise, int per_ratio = 10) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  const double pairs[][2] = {{0.4e-3, 3.0e-3}, {0.4e-3, 1.2e-3}, {0.8e-3, 0.8e-3}, {0.8e-3, 0.3e-3}};
  const double rho = 2500, g = 9.8, mu_star = 0.1;
  std::vector<JamPoint> pts;
  for (const auto& p : pairs) {
    const double dg = p[0], d = p[1];
    for (int k = 0; k < per_ratio; ++k) {
      const double phi = 0.55 + 0.055 * u(rng);
      const double h = 0.045 - 0.004 * u(rng);
      const double n = t.n0 * std::pow(dg / d, -t.alpha) * std::pow(t.phi_c - phi, -t.beta);
      const double force = mu_star * std::numbers::pi * rho * phi * g * h *
                           (std::pow(d / 2 + n * dg, 2) - std::pow(d / 2, 2)) * std::exp(noise * gauss(rng));
      const double n_measured = jam_radius_from_force(force, phi, dg, d, h, mu_star, Material{rho, g});
      pts.push_back({phi, dg / d, n_measured, "synthetic"});
    }
  }
  return pts;
}

/// Over many seeds the errors, in units of the reported standard error, must look like a
/// unit normal: at least 80 % within 2 SE (95 % expected) and an rms pull in [0.5, 1.6]. One
/// seed at a time would fail by chance; this checks both the estimates and their errors.
void expect_calibrated(bool joint, std::optional<double> alpha_fixed) {
  const Truth truth;
  constexpr int kSeeds = 30;
  const double truths[4] = {truth.alpha, truth.n0, truth.phi_c, truth.beta};
  int within[4] = {0, 0, 0, 0};
  double pull2[4] = {0, 0, 0, 0};
  for (int s = 0; s < kSeeds; ++s) {
    FitOptions opt;
    opt.joint = joint;
    opt.alpha = alpha_fixed;
    const FitResult r = fit_law(synthetic_points(1000 + s, truth, 0.05), opt);
    const double est[4] = {r.law.alpha, r.law.n0, r.law.phi_c, r.law.beta};
    const double se[4] = {r.stderr_.alpha, r.stderr_.n0, r.stderr_.phi_c, r.stderr_.beta};
    for (int k = alpha_fixed ? 1 : 0; k < 4; ++k) {
      ASSERT_GT(se[k], 0);
      const double pull = (est[k] - truths[k]) / se[k];
      within[k] += std::fabs(pull) < 2;
      pull2[k] += pull * pull;
    }
  }
  const char* names[4] = {"alpha", "n0", "phi_c", "beta"};
  for (int k = alpha_fixed ? 1 : 0; k < 4; ++k) {
    EXPECT_GE(within[k], 0.8 * kSeeds) << names[k];
    const double rms = std::sqrt(pull2[k] / kSeeds);
    EXPECT_GT(rms, 0.5) << names[k];
    EXPECT_LT(rms, 1.6) << names[k];
  }
}

TEST(Fit, JointRecoversParametersWithinStandardErrors) { expect_calibrated(true, std::nullopt); }
TEST(Fit, TwoStageRecoversParametersWithinStandardErrors) { expect_calibrated(false, std::nullopt); }
TEST(Fit, AlphaFixedRecoversParametersWithinStandardErrors) { expect_calibrated(false, 0.56); }

TEST(Fit, NoiselessDataGiveTheTruth) {
  const Truth truth{0.5, 0.63, 0.4, 1.1};
  const auto pts = synthetic_points(3, truth, 0.0);
  for (bool joint : {false, true}) {
    FitOptions opt;
    opt.joint = joint;
    const FitResult r = fit_law(pts, opt);
    EXPECT_NEAR(r.law.alpha, truth.alpha, joint ? 1e-6 : 2e-3);  // the α stage's polynomial is approximate
    EXPECT_NEAR(r.law.n0, truth.n0, joint ? 1e-6 : 2e-2);
    EXPECT_NEAR(r.law.phi_c, truth.phi_c, joint ? 1e-7 : 1e-3);
    EXPECT_NEAR(r.law.beta, truth.beta, joint ? 1e-6 : 3e-2);
    EXPECT_EQ(r.method, joint ? "joint" : "two-stage");
  }
}

template <class F>
std::string refusal(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(Fit, Refusals) {
  const auto pts = synthetic_points(5, Truth{}, 0.05);
  // One size ratio with α free.
  std::vector<JamPoint> one(pts.begin(), pts.begin() + 10);
  EXPECT_NE(refusal([&] { fit_law(one, {}); }).find("size ratio"), std::string::npos);
  FitOptions fixed;
  fixed.alpha = 0.56;
  EXPECT_NO_THROW(fit_law(one, fixed));
  // Fewer points than parameters (+1 for the residual variance).
  std::vector<JamPoint> few = {pts[0], pts[10], pts[20]};
  EXPECT_NE(refusal([&] { fit_law(few, fixed); }).find("need at least 4"), std::string::npos);
  FitOptions joint;
  joint.joint = true;
  std::vector<JamPoint> four = {pts[0], pts[1], pts[10], pts[11]};
  EXPECT_NE(refusal([&] { fit_law(four, joint); }).find("need at least 5"), std::string::npos);
  // Every φ at or above the initial φc.
  std::vector<JamPoint> dense = pts;
  for (auto& p : dense) p.phi += 0.07;
  EXPECT_NE(refusal([&] { fit_law(dense, {}); }).find("at or above the initial phi_c = 0.62"), std::string::npos);
  // Non-positive n (from a non-positive force).
  std::vector<JamPoint> zero = pts;
  zero[3].n = 0;
  EXPECT_NE(refusal([&] { fit_law(zero, {}); }).find("n = 0"), std::string::npos);
  // --joint with --alpha.
  FitOptions both;
  both.joint = true;
  both.alpha = 0.5;
  EXPECT_THROW(fit_law(pts, both), InputError);
  // n independent of φ: no divergence to fit, φc runs onto the data.
  std::vector<JamPoint> flat = pts;
  for (auto& p : flat) p.n = 5.0 * std::pow(p.size_ratio, -0.5);
  flat[0].n *= 1.01;  // avoid an exact zero residual
  EXPECT_THROW(fit_law(flat, fixed), InputError);
}

TEST(Fit, CountsSizeRatios) { EXPECT_EQ(count_size_ratios(synthetic_points(1, Truth{}, 0.05)), 4u); }

}  // namespace
}  // namespace rodpull::analysis
