// Eqs. (5)-(8) of the solidified-cylinder model (docs/physics.md §3, decision D6).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "rodpull/analysis/law.hpp"
#include "rodpull/core/error.hpp"

namespace rodpull::analysis {
namespace {

TEST(Law, Eq6InvertsEq8ForRandomInputs) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  const Material m;
  for (int k = 0; k < 2000; ++k) {
    const double phi = 0.5 + 0.11 * u(rng);
    const double dg = 1e-4 * std::pow(10.0, 1.5 * u(rng));  // 0.1 .. 3 mm
    const double d = 1e-4 * std::pow(10.0, 1.6 * u(rng));
    const double h = 0.005 + 0.1 * u(rng);
    const double mu_star = 0.02 + 0.5 * u(rng);
    const double n = std::pow(10.0, -2.0 + 5.0 * u(rng));  // 0.01 .. 1000 grain diameters
    const double f = shell_force(n, phi, dg, d, h, mu_star, m);
    EXPECT_NEAR(jam_radius_from_force(f, phi, dg, d, h, mu_star, m), n, 1e-12 * n);
  }
}

TEST(Law, Eq8WrittenOutIndependently) {
  // ⟨F⟩ = μ* π ρ φ g h [(D/2 + nDg)² − (D/2)²]: the shell's mass times μ* g (D6).
  const Material m{2500, 9.8};
  const double phi = 0.58, dg = 0.6e-3, d = 2e-3, h = 0.041, n = 17.0;
  const double shell_mass = 2500 * phi * std::numbers::pi * h * (std::pow(d / 2 + n * dg, 2) - std::pow(d / 2, 2));
  EXPECT_NEAR(shell_force(n, phi, dg, d, h, 0.1, m), 0.1 * shell_mass * 9.8, 1e-15);
}

TEST(Law, SpecWorkedNumbers) {
  // Spec §3 table: Dg = 0.4 mm, D = 1.2 mm, h = 45 mm, μ* = 0.1; n ≈ 32, 62, 105 and
  // ⟨F⟩/N_hydro ≈ 0.66, 2.4, 6.7.
  const LawParameters law;
  const Material m;
  const double phis[] = {0.57, 0.59, 0.60}, ns[] = {32, 62, 105}, mus[] = {0.66, 2.4, 6.7};
  const double widths_mm[] = {12.7, 24.7, 42};
  for (int k = 0; k < 3; ++k) {
    const double n = law_jam_radius(phis[k], 0.4e-3, 1.2e-3, law);
    EXPECT_NEAR(n, ns[k], 0.5) << "phi " << phis[k];
    EXPECT_NEAR(n * 0.4, widths_mm[k], 0.05 * widths_mm[k]);
    const double f = law_force(phis[k], 0.4e-3, 1.2e-3, 0.045, law, m);
    const double mu = f / hydrostatic_normal_force(phis[k], 0.045, 1.2e-3, m);
    EXPECT_NEAR(mu, mus[k], 0.05 * mus[k]);
    // Going back through Eq. 6 from the predicted force gives Eq. 7's n.
    EXPECT_NEAR(jam_radius_from_force(f, phis[k], 0.4e-3, 1.2e-3, 0.045, 0.1, m), n, 1e-10 * n);
  }
}

TEST(Law, UnitsAndScales) {
  const Material m{2500, 9.8};
  // N_hydro = π ρ φ g h0² D / 2 by hand for φ = 0.6, h0 = 45 mm, D = 1.2 mm.
  EXPECT_NEAR(hydrostatic_normal_force(0.6, 0.045, 1.2e-3, m),
              std::numbers::pi * 1500 * 9.8 * 0.045 * 0.045 * 1.2e-3 / 2, 1e-15);
  // A = μ* π ρ φ g h is a pressure [Pa]: 0.1 π 1500 9.8 0.045 = 207.8 Pa.
  EXPECT_NEAR(shell_pressure_scale(0.6, 0.045, 0.1, m), 207.816, 1e-3);
  // n is dimensionless: scaling every length by s scales ⟨F⟩ at fixed n by s³ (h·width·width).
  const double f1 = shell_force(10, 0.6, 1e-3, 2e-3, 0.04, 0.1, m);
  const double f2 = shell_force(10, 0.6, 2e-3, 4e-3, 0.08, 0.1, m);
  EXPECT_NEAR(f2 / f1, 8.0, 1e-12);
  EXPECT_NEAR(jam_radius_from_force(f2, 0.6, 2e-3, 4e-3, 0.08, 0.1, m), 10.0, 1e-12);
}

TEST(Law, EdgeForceToZero) {
  const Material m;
  EXPECT_EQ(jam_radius_from_force(0.0, 0.6, 1e-3, 1e-3, 0.04, 0.1, m), 0.0);
  // Small forces: n ≈ ⟨F⟩/(A D Dg) without cancellation (relative precision kept).
  const double A = shell_pressure_scale(0.6, 0.04, 0.1, m);
  const double f = 1e-15;
  EXPECT_NEAR(jam_radius_from_force(f, 0.6, 1e-3, 1e-3, 0.04, 0.1, m), f / (A * 1e-3 * 1e-3), 1e-9 * f / (A * 1e-6));
  EXPECT_THROW(jam_radius_from_force(-1e-3, 0.6, 1e-3, 1e-3, 0.04, 0.1, m), InputError);
}

TEST(Law, EdgePhiToPhiC) {
  const LawParameters law;
  const Material m;
  // n (φc − φ)^β is constant as φ → φc: the divergence has exponent β exactly.
  const double ref = law_jam_radius(0.6, 1e-3, 1e-3, law) * std::pow(0.02, 1.3);
  for (double gap : {1e-2, 1e-4, 1e-8}) {
    const double phi = 0.62 - gap;
    const double n = law_jam_radius(phi, 1e-3, 1e-3, law);
    // (0.62 - phi) rather than gap: the representable φ, not the law, limits the precision.
    EXPECT_NEAR(n * std::pow(0.62 - phi, 1.3), ref, 1e-12 * ref);
  }
  EXPECT_THROW(law_jam_radius(0.62, 1e-3, 1e-3, law), InputError);
  EXPECT_THROW(law_force(0.63, 1e-3, 1e-3, 0.04, law, m), InputError);
  EXPECT_THROW(law_jam_radius(0.5, -1e-3, 1e-3, law), InputError);
  EXPECT_THROW(law_force(0.5, 1e-3, 1e-3, 0.0, law, m), InputError);
  EXPECT_THROW(law_jam_radius(1.2, 1e-3, 1e-3, law), InputError);
}

TEST(Law, RefusalMessagesNameTheValueAndRange) {
  const LawParameters law;
  try {
    (void)law_jam_radius(0.625, 1e-3, 1e-3, law);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("phi = 0.625"), std::string::npos) << w;
    EXPECT_NE(w.find("phi_c = 0.62"), std::string::npos) << w;
  }
}

}  // namespace
}  // namespace rodpull::analysis
