// Gas flowing up through the bed (issue 29): the drag laws at their published reference points,
// and a grain settling against the flow at the terminal velocity where its weight and the drag
// balance.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

constexpr double kR = 0.8e-3;

/// Di Felice's correlation where its parts take round values: C_d = (0.63 + 4.8/sqrt(Re))^2 is
/// 29.4849 at Re = 1, and the voidage exponent chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2)
/// is 3.05 at its minimum, Re = 10^1.5. At porosity 1 the factor eps^(2 - chi) is 1.
TEST(GasDrag, DiFeliceAtItsReferencePoints) {
  GasFlow g;
  g.porosity = 1.0;
  g.viscosity = 1.0;
  g.density = 1.0;
  g.superficial_velocity = 1.0;
  // Re = rho eps |w| d / mu = 1 for a grain at rest in u = 1 m/s with d = 1 m.
  const Vec3 f = gas_drag(g, 0.5, {});
  EXPECT_NEAR(f.z, 29.4849 * std::numbers::pi / 8.0, 1e-12 * f.z);
  EXPECT_EQ(f.x, 0.0);
  // chi = 3.05 at Re = 10^1.5: F(eps) / F(1) = eps^(2 - 3.05) for the same slip (Re scales with eps,
  // so keep eps Re fixed by moving at rest in u = U / eps with d chosen for Re = 10^1.5).
  GasFlow h = g;
  h.porosity = 0.5;
  h.superficial_velocity = 0.5;  // u = 1 m/s
  const double d = std::pow(10.0, 1.5) / h.porosity;
  const double cd = std::pow(0.63 + 4.8 / std::sqrt(std::pow(10.0, 1.5)), 2.0);
  const double expected = cd * std::numbers::pi * d * d / 8.0 * std::pow(0.5, 2.0 - 3.05);
  EXPECT_NEAR(gas_drag(h, 0.5 * d, {}).z, expected, 1e-12 * expected);
  // Stokes: 3 pi mu d w, opposite to a sideways motion.
  h.law = DragLaw::stokes;
  EXPECT_NEAR(gas_drag(h, 0.5, {0.2, 0.0, 1.0}).x, -3.0 * std::numbers::pi * 0.2, 1e-15);
}

// Ergun's minimum fluidization velocity against the Wen and Yu form of the same balance
// (Re_mf = sqrt(33.7^2 + 0.0408 Ar) - 33.7 is Ergun with eps_mf = 0.38-0.42 averaged): for the
// paper's 1.6 mm glass grains in air both give ~0.9 m/s.
TEST(GasDrag, MinimumFluidizationVelocityOfThePapersGrains) {
  GasFlow air;
  const double d = 1.6e-3, rho = 2500.0, g = 9.8;
  const double ar = air.density * (rho - air.density) * g * d * d * d / (air.viscosity * air.viscosity);
  const double wen_yu = (std::sqrt(33.7 * 33.7 + 0.0408 * ar) - 33.7) * air.viscosity / (air.density * d);
  const double ergun = minimum_fluidization_velocity(air, d, rho, g);
  EXPECT_NEAR(ergun, wen_yu, 0.1 * wen_yu);
  measured("U_mf of 1.6 mm glass in air (Ergun, eps 0.4; reference Wen-Yu)", ergun, wen_yu, "m/s");
}

// The model's U_mf is where the drag law carries a grain at rest: for Stokes eps m g / (3 pi mu d)
// in closed form; for Di Felice the drag at that U equals the weight. Di Felice carries 0.39 of
// the weight at Ergun's U_mf (1.6 mm glass in air, eps 0.4), hence the model's U_mf.
TEST(GasDrag, FluidizationVelocityIsWhereTheDragCarriesAGrain) {
  const double d = 1.6e-3, rho = 2500.0, g = 9.8, weight = rho * std::numbers::pi * d * d * d / 6.0 * g;
  GasFlow air;
  air.law = DragLaw::stokes;
  const double stokes = fluidization_velocity(air, d, rho, g);
  EXPECT_NEAR(stokes, air.porosity * weight / (3.0 * std::numbers::pi * air.viscosity * d), 1e-12 * stokes);
  air.law = DragLaw::di_felice;
  GasFlow at = air;
  at.superficial_velocity = fluidization_velocity(air, d, rho, g);
  EXPECT_NEAR(gas_drag(at, 0.5 * d, {}).z, weight, 1e-12 * weight);
  at.superficial_velocity = minimum_fluidization_velocity(air, d, rho, g);
  EXPECT_NEAR(gas_drag(at, 0.5 * d, {}).z / weight, 0.39, 0.01);
}

/// One grain, no walls, falling against an upward flow until its weight and the drag balance.
double terminal_velocity_in_the_engine(const GasFlow& gas, std::uint64_t steps) {
  SimulationConfig cfg = bare_config();
  cfg.gravity = {0.0, 0.0, -paper::gravity_m_s2};
  cfg.gas = gas;
  ParticleStore p;
  p.add(0, Species::grain, kR, paper::density_kg_m3, {0.0, 0.0, 0.0});
  Simulation sim(cfg, std::move(p));
  sim.setup();
  // Most steps skip the pairs' results and carry the grain into the next step, as a withdrawal.
  for (std::uint64_t s = 0; s < steps; ++s) sim.step(s + 1 == steps ? PairResults::store : PairResults::skip);
  return sim.particles().v[0].z;
}

// Stokes: v_t = u - m g / (3 pi mu d), reached with time constant m / (3 pi mu d). A viscous gas
// (1 Pa s) makes that 0.36 ms, so 20 time constants (e^-20 of the start left) take 7,000 steps.
TEST(GasDrag, GrainSettlesAtTheStokesTerminalVelocity) {
  GasFlow gas;
  gas.law = DragLaw::stokes;
  gas.viscosity = 1.0;
  gas.porosity = 0.5;
  gas.superficial_velocity = 0.01;
  const double m = sphere_mass(kR), beta = 3.0 * std::numbers::pi * gas.viscosity * 2.0 * kR;
  const double v_t = gas.interstitial_velocity() - m * paper::gravity_m_s2 / beta;
  const auto steps = static_cast<std::uint64_t>(20.0 * m / beta / paper::time_step());
  const double v = terminal_velocity_in_the_engine(gas, steps);
  EXPECT_NEAR(v, v_t, 1e-7 * std::fabs(v_t));
  measured("gas: Stokes terminal velocity", v, v_t, "m/s");
}

// Di Felice: the terminal velocity is the root of m g = F_z(v), found here by bisection on the
// drag law alone; the engine must reach it by integrating the drag at its half-step velocities.
TEST(GasDrag, GrainSettlesWhereWeightAndDiFeliceDragBalance) {
  GasFlow gas;
  gas.viscosity = 0.5;
  gas.density = 800.0;
  gas.porosity = 0.45;
  gas.superficial_velocity = 0.002;
  const double m = sphere_mass(kR), weight = m * paper::gravity_m_s2;
  double lo = -1.0, hi = gas.interstitial_velocity();  // F_z(lo) > weight > F_z(hi) = 0
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (gas_drag(gas, kR, {0.0, 0.0, mid}).z > weight ? lo : hi) = mid;
  }
  const double v_t = 0.5 * (lo + hi);
  const double v = terminal_velocity_in_the_engine(gas, 20000);
  EXPECT_NEAR(v, v_t, 1e-9 * std::fabs(v_t));
  measured("gas: Di Felice terminal velocity", v, v_t, "m/s");
}

}  // namespace
}  // namespace rodpull::test
