// The steady-force rule (paper §3.1 as interface.md states it) and the yield point, on
// synthetic creep-meter records with a known plateau after a transient.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "rodpull/analysis/steady.hpp"
#include "rodpull/core/error.hpp"

namespace rodpull::analysis {
namespace {

struct Truth {
  double plateau_N, yield_time_s, noise_N;
};

/// Force control at R = 1 mN/s until the yield, then slip at 8 μm/s while F relaxes to the
/// plateau with time constant tau; 10 samples/s.
ForceRecord creep_record(std::uint64_t seed, Truth& truth) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  truth.plateau_N = 0.02 + 0.3 * u(rng);
  const double f_yield = truth.plateau_N * (1.1 + 0.3 * u(rng));
  truth.yield_time_s = f_yield / 1e-3;
  truth.noise_N = 0.02 * truth.plateau_N;
  const double tau = 5 + 10 * u(rng);
  ForceRecord r;
  for (int k = 0;; ++k) {
    const double t = 0.1 * k;
    if (t > truth.yield_time_s + 150) break;
    const bool slipping = t >= truth.yield_time_s;
    const double f =
        slipping ? truth.plateau_N + (f_yield - truth.plateau_N) * std::exp(-(t - truth.yield_time_s) / tau) : 1e-3 * t;
    r.time_s.push_back(t);
    r.force_N.push_back(f + truth.noise_N * gauss(rng));
    r.displacement_m.push_back((slipping ? 8e-6 * (t - truth.yield_time_s) : 0.0) + 2e-9 * gauss(rng));
  }
  return r;
}

/// The rule written out the plain way, as a reviewer would check it by hand.
struct Plain {
  double f_end, sigma_end, mean, start;
};
Plain plain_rule(const ForceRecord& r, double window) {
  std::vector<double> last;
  for (std::size_t i = 0; i < r.time_s.size(); ++i)
    if (r.time_s[i] >= r.time_s.back() - window) last.push_back(r.force_N[i]);
  const double f_end = std::accumulate(last.begin(), last.end(), 0.0) / last.size();
  double ss = 0;
  for (double f : last) ss += (f - f_end) * (f - f_end);
  const double sigma = std::sqrt(ss / (last.size() - 1));
  std::vector<double> run;
  double start = r.time_s.back();
  for (auto i = static_cast<long>(r.time_s.size()) - 1; i >= 0; --i) {
    if (!(std::fabs(r.force_N[i] - f_end) < 3 * sigma)) break;
    run.push_back(r.force_N[i]);
    start = r.time_s[i];
  }
  return {f_end, sigma, std::accumulate(run.begin(), run.end(), 0.0) / run.size(), start};
}

TEST(Steady, MatchesPlainRuleAndRecoversPlateau) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    Truth truth{};
    const ForceRecord r = creep_record(seed, truth);
    const SteadyForce s = steady_force(r, 5.0);
    const Plain p = plain_rule(r, 5.0);
    EXPECT_NEAR(s.F_end_N, p.f_end, 1e-14);
    EXPECT_NEAR(s.sigma_end_N, p.sigma_end, 1e-14);
    EXPECT_NEAR(s.force_mean_N, p.mean, 1e-14);
    EXPECT_DOUBLE_EQ(s.steady_start_s, p.start);
    EXPECT_DOUBLE_EQ(s.steady_end_s, r.time_s.back());
    // The window starts after the yield and the mean sits on the plateau (5 σ/√N, plus the tail
    // of the transient admitted by the 3σ band).
    EXPECT_GT(s.steady_start_s, truth.yield_time_s);
    EXPECT_NEAR(s.force_mean_N, truth.plateau_N,
                5 * truth.noise_N / std::sqrt(double(s.sample_count)) + 0.5 * truth.noise_N);
    EXPECT_NEAR(s.force_std_N, truth.noise_N, 0.25 * truth.noise_N);
    EXPECT_EQ(s.sample_count, r.time_s.size() - s.first_index);
  }
}

TEST(Steady, YieldPointAtTheSlipOnset) {
  for (std::uint64_t seed = 11; seed <= 16; ++seed) {
    Truth truth{};
    const ForceRecord r = creep_record(seed, truth);
    const auto y = find_yield(r);
    ASSERT_TRUE(y.has_value());
    EXPECT_NEAR(y->time_s, truth.yield_time_s, 0.25);  // within a sample or two at 10 Hz
    EXPECT_NEAR(y->ramp_rate_N_s, 1e-3, 2e-5);
    EXPECT_NEAR(y->travel_m, 8e-6 * (r.time_s.back() - truth.yield_time_s), 1e-7);
  }
  ForceRecord no_z;
  no_z.time_s = {0, 1, 2};
  no_z.force_N = {1, 1, 1};
  EXPECT_FALSE(find_yield(no_z).has_value());
}

TEST(Steady, ConstantRecordIsSteadyThroughout) {
  ForceRecord r;
  for (int k = 0; k < 100; ++k) r.time_s.push_back(0.1 * k), r.force_N.push_back(0.25);
  const SteadyForce s = steady_force(r, 5.0);
  EXPECT_EQ(s.first_index, 0u);
  EXPECT_DOUBLE_EQ(s.force_mean_N, 0.25);
  EXPECT_DOUBLE_EQ(s.sigma_end_N, 0.0);
}

TEST(Steady, Refusals) {
  ForceRecord r;
  for (int k = 0; k < 30; ++k) r.time_s.push_back(0.1 * k), r.force_N.push_back(0.1 + 1e-3 * (k % 2));
  r.source = "rec.csv";
  EXPECT_THROW(steady_force(r, 0.0), InputError);
  EXPECT_THROW(steady_force(r, -1.0), InputError);
  try {
    (void)steady_force(r, 5.0);  // record lasts 2.9 s
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rec.csv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--window"), std::string::npos);
  }
  r.force_N.back() = 10.0;  // the last sample is an outlier of its own window
  EXPECT_THROW(steady_force(r, 2.0), InputError);
}

}  // namespace
}  // namespace rodpull::analysis

namespace rodpull::analysis {
namespace {

// F = F0 + a sin(2 pi t / T + p) sampled 37 times a period (incommensurate with T): over whole
// periods its mean is F0 to the trapezoids' error, O((dt/T)^2) of a, while a plain mean over a
// window a third of a period longer is off by a/(2 pi (n + 1/3)) (1.3 % of a for n = 12).
TEST(PeriodMean, WholePeriodsOfASinusoidAverageToItsOffset) {
  const double f0 = 0.01, a = 0.004, period = 0.02, phase = 0.7;
  ForceRecord r;
  const double dt = period / 37.3;
  for (double t = 0.0; t <= 0.3; t += dt) {
    r.time_s.push_back(t);
    r.force_N.push_back(f0 + a * std::sin(2.0 * M_PI * t / period + phase));
  }
  const double t0 = 0.3 - 12.3333 * period, t1 = r.time_s.back();
  const auto pm = period_mean(r, t0, t1, period);
  ASSERT_TRUE(pm.has_value());
  EXPECT_EQ(pm->periods, 12u);
  EXPECT_NEAR(pm->start_s, t1 - 12 * period, 1e-12);
  EXPECT_NEAR(pm->force_mean_N, f0, 2e-3 * a);
  double plain = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < r.time_s.size(); ++k)
    if (r.time_s[k] >= t0) plain += r.force_N[k], ++n;
  plain /= static_cast<double>(n);
  EXPECT_GT(std::fabs(plain - f0), 5.0 * std::fabs(pm->force_mean_N - f0)) << "the plain mean must be the worse";
  // No whole period in the window, or a window outside the record: none.
  EXPECT_FALSE(period_mean(r, t1 - 0.5 * period, t1, period).has_value());
  EXPECT_FALSE(period_mean(r, -1.0, t1, period).has_value());
}

}  // namespace
}  // namespace rodpull::analysis
