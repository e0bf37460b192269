#pragma once
/// \file Gas flowing up through the bed (issue 29: the apparatus' air fluidization, applied during
/// the withdrawal), one-way coupled: a uniform upward superficial velocity U, the gas moving
/// through the pores at u = U / eps, and on each grain a drag from its slip w = u e_z - v.
/// The gas feels nothing back: no pressure field, no change of the flow with the packing.
/// docs/perturbations.md states the model and its limits.
#include <cmath>
#include <numbers>

#include "rodpull/core/vec3.hpp"

namespace rodpull {

enum class DragLaw {
  /// Di Felice (1994): F = C_d rho_g (pi d^2 / 8) eps^2 |w| w eps^-chi, with
  /// C_d = (0.63 + 4.8 / sqrt(Re))^2, Re = rho_g eps |w| d / mu and
  /// chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2): the drag of a sphere among others at
  /// porosity eps, from creeping to inertial flow.
  di_felice,
  /// Stokes: F = 3 pi mu d w, a single sphere in creeping flow, linear in the slip.
  stokes,
};

struct GasFlow {
  double superficial_velocity = 0.0;  ///< U [m/s], upward; 0: no gas flow
  double viscosity = 1.81e-5;         ///< mu [Pa s] (air at 20 C)
  double density = 1.204;             ///< rho_g [kg/m^3] (air at 20 C)
  double porosity = 0.4;              ///< eps of the bed (bed average; the model's one number)
  DragLaw law = DragLaw::di_felice;

  [[nodiscard]] bool enabled() const { return superficial_velocity > 0.0; }
  bool operator==(const GasFlow&) const = default;
  /// The gas's velocity in the pores, u = U / eps [m/s].
  [[nodiscard]] double interstitial_velocity() const { return superficial_velocity / porosity; }
};

/// The gas's force on a grain of radius R moving at v [N].
inline Vec3 gas_drag(const GasFlow& g, double radius, const Vec3& v) {
  const Vec3 w{-v.x, -v.y, g.interstitial_velocity() - v.z};
  const double d = 2.0 * radius;
  if (g.law == DragLaw::stokes) return (3.0 * std::numbers::pi * g.viscosity * d) * w;
  const double slip = norm(w);
  if (slip == 0.0) return {};
  const double re = g.density * g.porosity * slip * d / g.viscosity;
  const double cd_root = 0.63 + 4.8 / std::sqrt(re);
  const double l = 1.5 - std::log10(re);
  const double chi = 3.7 - 0.65 * std::exp(-0.5 * l * l);
  const double coefficient = cd_root * cd_root * g.density * std::numbers::pi * d * d / 8.0 * g.porosity * g.porosity *
                             slip * std::pow(g.porosity, -chi);
  return coefficient * w;
}

/// The superficial velocity at which this drag law carries a grain of diameter d and density
/// rho_p at rest, its drag equal to its weight [m/s]: the bed's minimum fluidization velocity
/// in this model, where the drag is the gas's only force on the grains. Di Felice's
/// correlation, fitted on suspensions, carries less than Ergun's packed-bed pressure drop at
/// porosities near 0.4 (0.39 of the weight at Ergun's U_mf for 1.6 mm glass in air at 0.4), so
/// this U_mf is the one that says when the model's bed lifts.
inline double fluidization_velocity(GasFlow g, double d, double rho_p, double gravity) {
  const double weight = rho_p * std::numbers::pi * d * d * d / 6.0 * gravity;
  const auto drag = [&](double u) {
    g.superficial_velocity = u;
    return gas_drag(g, 0.5 * d, {}).z;
  };
  double lo = 0.0, hi = 1e-3;
  while (drag(hi) < weight && hi < 1e6) hi *= 2.0;
  for (int k = 0; k < 200 && hi - lo > 1e-15 * hi; ++k) (drag(0.5 * (lo + hi)) < weight ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

/// Minimum fluidization velocity U_mf [m/s] of a bed of spheres of diameter d and density
/// rho_p at porosity eps (Ergun): the U at which the pressure drop carries the bed's weight,
///   150 (1 - eps) / eps^3 Re + 1.75 / eps^3 Re^2 = Ar,   Re = rho_g U d / mu,
///   Ar = rho_g (rho_p - rho_g) g d^3 / mu^2.
inline double minimum_fluidization_velocity(const GasFlow& g, double d, double rho_p, double gravity) {
  const double eps3 = g.porosity * g.porosity * g.porosity;
  const double ar = g.density * (rho_p - g.density) * gravity * d * d * d / (g.viscosity * g.viscosity);
  const double a = 1.75 / eps3, b = 150.0 * (1.0 - g.porosity) / eps3;
  const double re = (-b + std::sqrt(b * b + 4.0 * a * ar)) / (2.0 * a);
  return re * g.viscosity / (g.density * d);
}

}  // namespace rodpull
