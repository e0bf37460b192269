#pragma once
/// \file The paper's Table 1 in SI (docs/scenario.md, the material.* keys).
/// The paper writes parameters in units of the length d = 1 mm, g and rho; these helpers turn
/// them into SI once so that nothing downstream ever sees reduced units.
#include <cmath>

namespace rodpull::paper {

inline constexpr double length_unit_m = 1.0e-3;  ///< d
inline constexpr double gravity_m_s2 = 9.8;      ///< g
inline constexpr double density_kg_m3 = 2500.0;  ///< rho
inline constexpr double mu_contact = 0.2;        ///< mu_c
inline constexpr double mu_wall = 0.2;           ///< container friction (not given; physics.md §6.1)

/// Kn = 2.0e6 rho d g [Pa] (Hertzian stiffness is a pressure, physics.md D3).
inline double k_n(double d = length_unit_m, double g = gravity_m_s2, double rho = density_kg_m3) {
  return 2.0e6 * rho * d * g;
}
/// Kt = 2.45e6 rho d g [Pa].
inline double k_t(double d = length_unit_m, double g = gravity_m_s2, double rho = density_kg_m3) {
  return 2.45e6 * rho * d * g;
}
/// gamma_n = gamma_t = 3200 sqrt(g)/d^{3/2} [1/(m s)]: the only reading with consistent units
/// (physics.md D2); the literal "g/d^{3/2}" has the wrong dimension.
inline double gamma(double d = length_unit_m, double g = gravity_m_s2) { return 3200.0 * std::sqrt(g / d) / d; }
/// Time unit tau = sqrt(d/g) [s].
inline double tau(double d = length_unit_m, double g = gravity_m_s2) { return std::sqrt(d / g); }
/// Time step dt = 1e-4 tau [s].
inline double time_step(double d = length_unit_m, double g = gravity_m_s2) { return 1.0e-4 * tau(d, g); }
/// Pull speed 1e-3 sqrt(g d) [m/s].
inline double pull_speed(double d = length_unit_m, double g = gravity_m_s2) { return 1.0e-3 * std::sqrt(g * d); }

}  // namespace rodpull::paper
