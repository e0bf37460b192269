#pragma once
/// \file Is the steady window of a force record stationary? A drift test: the least-squares
/// slope of F(t) over the window, with a standard error corrected for the serial correlation of
/// the samples (neighbouring samples of a simulated F(t) are far from independent).
#include <cstddef>
#include <span>
#include <string>

namespace rodpull::analysis {

struct DriftTest {
  double slope_N_s = 0.0;          ///< b of F = a + b t over the window [N/s]
  double slope_stderr_N_s = 0.0;   ///< its standard error with n_eff samples [N/s]; NaN if too short
  double drift_N = 0.0;            ///< b times the window's duration: the change across it [N]
  double t_statistic = 0.0;        ///< b / stderr; NaN if too short
  double lag1_correlation = 0.0;   ///< rho of the residuals (clamped to [0, 0.99])
  double effective_samples = 0.0;  ///< n (1 - rho) / (1 + rho)
  std::size_t samples = 0;
  bool stationary = false;         ///< |t| < threshold and enough effective samples
  std::string verdict;             ///< "stationary", "drifting" or "too short"
};

/// Fewer effective samples than this cannot support a verdict ("too short").
inline constexpr double kMinEffectiveSamples = 5.0;

/// Drift test of force over time, both of the steady window only. The residuals' lag-1
/// autocorrelation rho shrinks the sample count to n_eff = n (1 - rho)/(1 + rho) (AR(1)
/// approximation); the slope's standard error uses n_eff - 2 degrees of freedom. The window is
/// "stationary" when |b| < threshold * stderr.
DriftTest drift_test(std::span<const double> time_s, std::span<const double> force_N, double threshold = 3.0);

}  // namespace rodpull::analysis
