// The drift test of the steady window: white and strongly correlated noise without a trend are
// stationary (the serial-correlation correction keeps false alarms rare), a trend a few times
// the noise across the window is found, and the slope matches the least-squares line.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rodpull/analysis/stationarity.hpp"

namespace rodpull::analysis {
namespace {

struct Series {
  std::vector<double> t, f;
};

/// F = 100 + slope t + AR(1) noise of unit variance and lag-1 correlation rho, n samples over 1 s
/// (the mean large beside the noise, so that only the t-test decides).
Series ar1(std::size_t n, double rho, double slope, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  Series s;
  double e = z(gen);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(n - 1);
    s.t.push_back(t);
    s.f.push_back(100.0 + slope * t + e);
    e = rho * e + std::sqrt(1.0 - rho * rho) * z(gen);
  }
  return s;
}

TEST(Stationarity, ExactLineHasItsSlope) {
  Series s;
  for (int k = 0; k < 50; ++k) {
    s.t.push_back(0.1 * k);
    s.f.push_back(2.0 + 0.3 * s.t.back() + (k % 2 ? 1e-3 : -1e-3));
  }
  const DriftTest d = drift_test(s.t, s.f);
  EXPECT_NEAR(d.slope_N_s, 0.3, 1e-4);
  EXPECT_NEAR(d.drift_N, 0.3 * 4.9, 1e-3);
  EXPECT_EQ(d.verdict, "drifting");
}

TEST(Stationarity, FalseAlarmsAreRareForWhiteAndCorrelatedNoise) {
  for (double rho : {0.0, 0.9}) {
    int alarms = 0, naive_alarms = 0;
    for (unsigned seed = 1; seed <= 40; ++seed) {
      const Series s = ar1(400, rho, 0.0, seed);
      const DriftTest d = drift_test(s.t, s.f);
      ASSERT_EQ(d.basis, "t-test");
      alarms += d.stationary ? 0 : 1;
      // The uncorrected test (n independent samples) would call correlated noise a drift.
      naive_alarms += std::fabs(d.t_statistic * std::sqrt(400.0 / d.effective_samples)) >= 3.0 ? 1 : 0;
    }
    EXPECT_LE(alarms, 2) << "rho " << rho;  // 3-sigma test: ~0.3 % expected, 2 of 40 tolerated
    if (rho > 0) {
      EXPECT_GE(naive_alarms, 10) << "the correction must matter for correlated noise";
    }
  }
}

TEST(Stationarity, DriftOfSeveralSigmaAcrossTheWindowIsFound) {
  int found = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Series s = ar1(400, 0.5, 1.5, seed);  // drift 1.5 sigma across the window
    found += drift_test(s.t, s.f).stationary ? 0 : 1;
  }
  EXPECT_GE(found, 19);
}

TEST(Stationarity, SlowRecordsAreJudgedByTheSizeOfTheDrift) {
  const Series few = ar1(3, 0.0, 0.0, 3);
  EXPECT_EQ(drift_test(few.t, few.f).verdict, "too short");
  // 20 samples of a slow oscillation: the residuals are so correlated that fewer than 5
  // effective samples remain, and the t-test cannot tell noise from drift; the change across
  // the window relative to the mean decides.
  auto slow = [](double amplitude) {
    Series s;
    for (int k = 0; k < 20; ++k) {
      s.t.push_back(0.05 * k);
      s.f.push_back(1.0 + amplitude * std::sin(6.0 * s.t.back()));
    }
    return s;
  };
  const Series big = slow(0.5), small = slow(0.01);
  const DriftTest d = drift_test(big.t, big.f);
  EXPECT_LT(d.effective_samples, kMinEffectiveSamples);
  EXPECT_TRUE(std::isnan(d.t_statistic));
  EXPECT_EQ(d.basis, "magnitude");
  EXPECT_GT(d.relative_drift, 0.05);
  EXPECT_EQ(d.verdict, "drifting");
  const DriftTest e = drift_test(small.t, small.f);
  EXPECT_EQ(e.basis, "magnitude");
  EXPECT_LT(e.relative_drift, 0.05);
  EXPECT_EQ(e.verdict, "stationary");
}

TEST(Stationarity, ARelativeChangeAcrossTheWindowIsNotStationary) {
  // A slow record 6.2 -> 4.9 -> 7.8 (mN): few effective samples, and a t-test of its line could
  // pass, but the last third's mean is 25 % above the first third's.
  Series s;
  for (int k = 0; k < 60; ++k) {
    const double x = k / 59.0;
    s.t.push_back(x);
    s.f.push_back(x < 0.5 ? 6.2 - 2.6 * x : 4.9 + 5.8 * (x - 0.5));
  }
  const DriftTest d = drift_test(s.t, s.f, 3.0, 0.05, 0.10);
  double first = 0, last = 0, mean = 0;
  for (int k = 0; k < 20; ++k) first += s.f[k] / 20, last += s.f[59 - k] / 20;
  for (double v : s.f) mean += v / 60;
  EXPECT_NEAR(d.relative_change, std::fabs(last - first) / mean, 1e-12);
  EXPECT_GT(d.relative_change, 0.10);
  EXPECT_EQ(d.verdict, "drifting");
  EXPECT_FALSE(d.stationary);
  // The same shape 100 times smaller on a large mean passes the relative criterion.
  Series flat = s;
  for (double& v : flat.f) v = 100.0 + (v - 6.0) * 0.01;
  const DriftTest e = drift_test(flat.t, flat.f, 3.0, 0.05, 0.10);
  EXPECT_LT(e.relative_change, 0.001);
  EXPECT_NE(e.basis, "relative change");
}

}  // namespace
}  // namespace rodpull::analysis
