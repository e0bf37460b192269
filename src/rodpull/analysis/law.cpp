#include "rodpull/analysis/law.hpp"

#include <cmath>
#include <numbers>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"

namespace rodpull::analysis {

void require_positive(double value, const char* what) {
  if (!std::isfinite(value) || value <= 0.0)
    throw InputError(fmt::format("{} = {} is out of range: it must be a finite number > 0", what, value));
}

namespace {
void require_packing(double phi) {
  if (!std::isfinite(phi) || phi <= 0.0 || phi >= 1.0)
    throw InputError(fmt::format("phi = {} is out of range: a packing fraction lies in (0, 1)", phi));
}
}  // namespace

double hydrostatic_normal_force(double phi, double depth_m, double rod_diameter_m, const Material& material) {
  return std::numbers::pi * material.density_kg_m3 * phi * material.gravity_m_s2 * depth_m * depth_m * rod_diameter_m /
         2.0;
}

double shell_pressure_scale(double phi, double depth_m, double mu_star, const Material& material) {
  return mu_star * std::numbers::pi * material.density_kg_m3 * phi * material.gravity_m_s2 * depth_m;
}

double jam_radius_from_force(double force_N, double phi, double grain_diameter_m, double rod_diameter_m, double depth_m,
                             double mu_star, const Material& material) {
  if (!std::isfinite(force_N) || force_N < 0.0)
    throw InputError(fmt::format("force_N = {} is out of range: the steady force must be >= 0", force_N));
  require_packing(phi);
  require_positive(grain_diameter_m, "grain_diameter_m");
  require_positive(rod_diameter_m, "rod_diameter_m");
  require_positive(depth_m, "depth_m");
  require_positive(mu_star, "mu_star");
  const double q = force_N / shell_pressure_scale(phi, depth_m, mu_star, material);  // ⟨F⟩/A [m²]
  const double D = rod_diameter_m;
  // Root of Dg² n² + D Dg n − q = 0: (−D + sqrt(D² + 4q)) / (2 Dg) = 2q / (Dg (D + sqrt(D² + 4q))),
  // the second form avoids the cancellation at small q.
  return 2.0 * q / (grain_diameter_m * (D + std::sqrt(D * D + 4.0 * q)));
}

double law_jam_radius(double phi, double grain_diameter_m, double rod_diameter_m, const LawParameters& law) {
  require_packing(phi);
  require_positive(grain_diameter_m, "grain_diameter_m");
  require_positive(rod_diameter_m, "rod_diameter_m");
  require_positive(law.n0, "n0");
  if (!(phi < law.phi_c))
    throw InputError(
        fmt::format("phi = {} is out of range: Eq. (7) holds only below the critical packing fraction, "
                    "phi < phi_c = {}",
                    phi, law.phi_c));
  return law.n0 * std::pow(grain_diameter_m / rod_diameter_m, -law.alpha) * std::pow(law.phi_c - phi, -law.beta);
}

double shell_force(double n, double phi, double grain_diameter_m, double rod_diameter_m, double depth_m, double mu_star,
                   const Material& material) {
  const double jammed_width = n * grain_diameter_m;  // n Dg [m]
  return shell_pressure_scale(phi, depth_m, mu_star, material) * jammed_width * (rod_diameter_m + jammed_width);
}

double law_force(double phi, double grain_diameter_m, double rod_diameter_m, double depth_m, const LawParameters& law,
                 const Material& material) {
  require_positive(depth_m, "depth_m");
  require_positive(law.mu_star, "mu_star");
  const double n = law_jam_radius(phi, grain_diameter_m, rod_diameter_m, law);
  return shell_force(n, phi, grain_diameter_m, rod_diameter_m, depth_m, law.mu_star, material);
}

}  // namespace rodpull::analysis
