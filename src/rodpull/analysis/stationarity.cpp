#include "rodpull/analysis/stationarity.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gsl/gsl_fit.h>

namespace rodpull::analysis {

namespace {

/// The relative-change criterion on top of a verdict of the t-test or the magnitude test.
DriftTest& with_relative_change(DriftTest& d) {
  if (d.stationary && (d.relative_change > d.relative_limit || d.relative_drift > d.relative_limit)) {
    d.stationary = false;
    d.verdict = "drifting";
    d.basis = "relative change";
  }
  return d;
}

}  // namespace

DriftTest drift_test(std::span<const double> t, std::span<const double> f, double threshold, double tolerance,
                     double relative_limit) {
  DriftTest d;
  d.relative_limit = relative_limit;
  d.slope_stderr_N_s = d.t_statistic = std::nan("");
  const std::size_t n = std::min(t.size(), f.size());
  d.samples = n;
  d.verdict = "too short";
  d.basis = "none";
  if (n < 4) return d;
  double c0 = 0, c1 = 0, cov00 = 0, cov01 = 0, cov11 = 0, sumsq = 0;
  gsl_fit_linear(t.data(), 1, f.data(), 1, n, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  d.slope_N_s = c1;
  d.drift_N = c1 * (t[n - 1] - t[0]);
  double mean = 0;
  for (std::size_t k = 0; k < n; ++k) mean += f[k];
  mean /= static_cast<double>(n);
  d.relative_drift = mean != 0.0 ? std::fabs(d.drift_N / mean) : INFINITY;
  {
    const std::size_t third = std::max<std::size_t>(1, n / 3);
    double first = 0, last = 0;
    for (std::size_t k = 0; k < third; ++k) first += f[k], last += f[n - 1 - k];
    d.relative_change = mean != 0.0 ? std::fabs(last - first) / static_cast<double>(third) / std::fabs(mean) : INFINITY;
  }
  std::vector<double> res(n);
  for (std::size_t k = 0; k < n; ++k) res[k] = f[k] - (c0 + c1 * t[k]);
  double num = 0, den = 0;
  for (std::size_t k = 0; k < n; ++k) {
    den += res[k] * res[k];
    if (k + 1 < n) num += res[k] * res[k + 1];
  }
  const double rho = den > 0 ? std::clamp(num / den, 0.0, 0.99) : 0.0;
  d.lag1_correlation = rho;
  d.effective_samples = static_cast<double>(n) * (1.0 - rho) / (1.0 + rho);
  if (d.effective_samples < kMinEffectiveSamples) {
    d.basis = "magnitude";
    d.stationary = d.relative_drift < tolerance;
    d.verdict = d.stationary ? "stationary" : "drifting";
    return with_relative_change(d);
  }
  d.basis = "t-test";
  // Var(b) = s^2 / Sxx with s^2 from n_eff - 2 degrees of freedom; Sxx scales with the sample
  // count, so with n_eff samples it is (n_eff/n) of the full Sxx.
  double tm = 0;
  for (std::size_t k = 0; k < n; ++k) tm += t[k];
  tm /= static_cast<double>(n);
  double sxx = 0;
  for (std::size_t k = 0; k < n; ++k) sxx += (t[k] - tm) * (t[k] - tm);
  const double ne = d.effective_samples;
  const double s2 = sumsq / static_cast<double>(n) * ne / (ne - 2.0);
  d.slope_stderr_N_s = sxx > 0 ? std::sqrt(s2 / (sxx * ne / static_cast<double>(n))) : 0.0;
  d.t_statistic = d.slope_stderr_N_s > 0 ? d.slope_N_s / d.slope_stderr_N_s : (d.slope_N_s == 0 ? 0.0 : INFINITY);
  d.stationary = std::fabs(d.t_statistic) < threshold;
  d.verdict = d.stationary ? "stationary" : "drifting";
  return with_relative_change(d);
}

}  // namespace rodpull::analysis
