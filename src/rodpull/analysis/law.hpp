#pragma once
/// \file The solidified-cylinder model and the constitutive law of Furuta et al. (2019),
/// paper Eqs. (5)-(8) in the forms of docs/physics.md §3 (decision D6: a jammed shell of
/// thickness n·Dg around the rod over the buried depth h). SI units throughout.

namespace rodpull::analysis {

/// Material constants that enter the hydrostatic load: grain material density ρ [kg/m³] and
/// gravity g [m/s²]. Defaults are the paper's (glass beads, Table 1).
struct Material {
  double density_kg_m3 = 2500.0;
  double gravity_m_s2 = 9.8;
};

/// Parameters of the constitutive law, Eqs. (7)-(8); defaults are the paper's fitted values.
struct LawParameters {
  double mu_star = 0.1;  ///< effective friction μ* = μ_jam κ (imposed, not fitted)
  double n0 = 0.35;      ///< prefactor of the divergence of n, Eq. (7)
  double phi_c = 0.62;   ///< critical (jamming) packing fraction, Eq. (7)
  double alpha = 0.56;   ///< size-ratio exponent: n ∝ (Dg/D)^-α
  double beta = 1.3;     ///< critical exponent of the divergence of n
};

/// Hydrostatic normal load on the rod, N_hydro = π ρ φ g h0² D / 2 [N] (paper §3.1).
/// \param phi packing fraction [-]; \param depth_m initial buried depth h0 [m];
/// \param rod_diameter_m D [m].
double hydrostatic_normal_force(double phi, double depth_m, double rod_diameter_m, const Material& material);

/// The pressure scale of Eq. (6), A = μ* π ρ φ g h [Pa], with h the buried depth [m].
double shell_pressure_scale(double phi, double depth_m, double mu_star, const Material& material);

/// Eq. (6): the jammed radius n (in grain diameters) that makes the solidified shell carry the
/// steady force, n = [−D + sqrt(D² + 4⟨F⟩/A)] / (2 Dg). Requires ⟨F⟩ ≥ 0 [N]; n → 0 as ⟨F⟩ → 0.
/// Written in a cancellation-free form so that small forces keep full relative precision.
double jam_radius_from_force(double force_N, double phi, double grain_diameter_m, double rod_diameter_m, double depth_m,
                             double mu_star, const Material& material);

/// Eq. (7): n = n0 (Dg/D)^-α (φc − φ)^-β. Throws InputError unless φ < φc.
double law_jam_radius(double phi, double grain_diameter_m, double rod_diameter_m, const LawParameters& law);

/// Eq. (8) (equivalently Eq. (5)): ⟨F⟩ = μ* π ρ φ g h · n Dg (D + n Dg) [N] for a shell of
/// n grain diameters; the inverse of jam_radius_from_force.
double shell_force(double n, double phi, double grain_diameter_m, double rod_diameter_m, double depth_m, double mu_star,
                   const Material& material);

/// Eq. (8) with n from Eq. (7): the steady withdrawal force predicted by the law [N].
double law_force(double phi, double grain_diameter_m, double rod_diameter_m, double depth_m, const LawParameters& law,
                 const Material& material);

/// Checks that a quantity is finite and strictly positive; throws InputError naming `what`.
void require_positive(double value, const char* what);

}  // namespace rodpull::analysis
