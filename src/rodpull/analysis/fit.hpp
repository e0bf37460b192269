#pragma once
/// \file Fits of the constitutive law, paper §4.2: α from the power law n ∝ (Dg/D)^-α across
/// size ratios, then n0, φc, β of Eq. (7) with α fixed; or all four jointly. Nonlinear least
/// squares by GSL's gsl_multifit_nlinear (trust region, Levenberg-Marquardt steps) on ln n.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "rodpull/analysis/law.hpp"

namespace rodpull::analysis {

/// One observation of the jammed radius: n (Eq. 6) at packing φ and size ratio Dg/D.
struct JamPoint {
  double phi = 0;
  double size_ratio = 0;  ///< Dg/D [-]
  double n = 0;           ///< jammed radius in grain diameters [-], > 0
  std::string source;     ///< for messages
};

struct FitOptions {
  std::optional<double> alpha;  ///< fix α to this value (no α stage)
  bool joint = false;           ///< fit α, n0, φc, β together
  LawParameters initial;        ///< starting point (and μ*, passed through)
};

struct FitResult {
  LawParameters law;      ///< fitted values (μ* is the imposed one)
  LawParameters stderr_;  ///< standard errors (mu_star 0: imposed; alpha 0 when fixed)
  std::string method;     ///< "two-stage", "joint" or "alpha-fixed"
  std::size_t points = 0;
  std::size_t size_ratios = 0;
  std::size_t dof = 0;              ///< residual degrees of freedom of the Eq. (7) fit
  double rms_log_residual = 0;      ///< sqrt(χ²/dof) of ln n in the Eq. (7) fit
  int alpha_stage_phi_degree = -1;  ///< degree of the φ polynomial in the α stage (-1: none)
};

/// Fits Eq. (7) to the points. Standard errors: covariance (JᵀJ)⁻¹ at the optimum scaled by the
/// residual variance χ²/(N − p); in the two-stage fit the uncertainty of α is propagated into
/// n0, φc, β (their sensitivity to α times var α). Throws InputError (with the reason and the
/// offending values) when the data cannot constrain the fit: fewer points than parameters + 1,
/// one size ratio with α free, every φ at or above the initial φc, non-positive n, a fit that
/// drives φc onto the largest φ, or a singular covariance.
FitResult fit_law(const std::vector<JamPoint>& points, const FitOptions& options);

/// Number of distinct size ratios (relative tolerance 1e-6).
std::size_t count_size_ratios(const std::vector<JamPoint>& points);

}  // namespace rodpull::analysis
