#pragma once
/// \file Is the steady window of a force record stationary? A drift test: the least-squares
/// slope of F(t) over the window, with a standard error corrected for the serial correlation of
/// the samples (neighbouring samples of a simulated F(t) are far from independent).
#include <cstddef>
#include <span>
#include <string>

namespace rodpull::analysis {

struct DriftTest {
  double slope_N_s = 0.0;         ///< b of F = a + b t over the window [N/s]
  double slope_stderr_N_s = 0.0;  ///< its standard error with n_eff samples [N/s]; NaN if n_eff < 5
  double drift_N = 0.0;           ///< b times the window's duration: the change across it [N]
  double relative_drift = 0.0;    ///< |drift_N| / |mean F|
  /// |mean F of the last third - mean F of the first third| / |mean F|: a change across the
  /// window that a slowly fluctuating record can hide from the t-test
  double relative_change = 0.0;
  double relative_limit = 0.0;     ///< the largest relative_change (and relative_drift) called stationary
  double t_statistic = 0.0;        ///< b / stderr; NaN if n_eff < 5
  double lag1_correlation = 0.0;   ///< rho of the residuals (clamped to [0, 0.99])
  double effective_samples = 0.0;  ///< n (1 - rho) / (1 + rho)
  std::size_t samples = 0;
  bool stationary = false;
  std::string verdict;  ///< "stationary", "drifting" or "too short"
  std::string basis;    ///< "t-test", "magnitude", "relative change" or "none": what decided
};

/// Fewer effective samples than this cannot support a t-test.
inline constexpr double kMinEffectiveSamples = 5.0;

/// Drift test of force over time, both of the steady window only. The residuals' lag-1
/// autocorrelation rho shrinks the sample count to n_eff = n (1 - rho)/(1 + rho) (AR(1)
/// approximation); the slope's standard error uses n_eff - 2 degrees of freedom.
/// - n_eff >= 5: "stationary" when |b| < threshold * stderr (basis "t-test");
/// - fewer effective samples (the record fluctuates slowly compared with the window, so noise and
///   drift cannot be told apart): "stationary" when the change across the window is below
///   `tolerance` of the mean force (basis "magnitude");
/// - fewer than 4 samples: "too short".
/// Beside either test, a window whose mean force changes between its first and last thirds, or
/// along its fitted line, by more than `relative_limit` of the mean is "drifting" (basis
/// "relative change"): a record whose force goes 6.2 -> 4.9 -> 7.8 mN may pass a t-test whose
/// few effective samples make the slope's error large, and it is still not a steady state.
DriftTest drift_test(std::span<const double> time_s, std::span<const double> force_N, double threshold = 3.0,
                     double tolerance = 0.05, double relative_limit = 0.10);

}  // namespace rodpull::analysis
