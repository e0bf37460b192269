// A grain on a vibrated floor (issue 29): the moving wall enters the law through its velocity in
// the relative velocity, so Newton's second law for a grain that follows the floor fixes the
// force the floor must exert, and Coulomb's law caps it once the grain slips.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

constexpr double kR = 0.8e-3;

/// A grain at rest on the floor at its static overlap, the floor shaken from step 0 with peak
/// acceleration gamma g at frequency f along `axis`.
Simulation grain_on_shaken_floor(double gamma, double f, VibrationAxis axis, double mu) {
  SimulationConfig cfg = bare_config();
  const double g = paper::gravity_m_s2;
  cfg.container.has_floor = true;
  cfg.container.wall.mu = mu;
  cfg.gravity = {0.0, 0.0, -g};
  const double w = 2.0 * std::numbers::pi * f;
  cfg.container.vibration = {gamma * g / (w * w), 1.0 / f, axis, 0, ~std::uint64_t{0}};
  const double delta = std::pow(sphere_mass(kR) * g / (paper::k_n() * std::sqrt(kR)), 2.0 / 3.0);
  ParticleStore p;
  p.add(0, Species::grain, kR, paper::density_kg_m3, {0.0, 0.0, kR - delta});
  Simulation sim(cfg, std::move(p));
  sim.setup();
  return sim;
}

/// The floor's acceleration along its axis at the present step: d^2/dt^2 of A (1 - cos w t).
double floor_acceleration(const Simulation& sim) {
  const Vibration& v = sim.config().container.vibration;
  const double w = 2.0 * std::numbers::pi / v.period;
  return v.amplitude * w * w * std::cos(v.phase_at(sim.step_count(), sim.config().dt));
}

// Gamma 0.5 at 100 Hz: the grain never leaves the floor and moves with it, so the floor pushes
// with m (g + a_floor(t)). The contact rings (~8 kHz) when the shaking starts with a jump in
// acceleration (the (1 - cos) form starts at rest but at full acceleration); its damping calms
// it within the first period, after which the force follows the law to 0.5 % of the weight
// (measured: 0.19 %).
TEST(ShakenFloor, VerticalGrainFollowsTheFloor) {
  const double gamma = 0.5, f = 100.0;
  Simulation sim = grain_on_shaken_floor(gamma, f, VibrationAxis::vertical, paper::mu_wall);
  const double m = sim.particles().mass[0], g = paper::gravity_m_s2;
  const auto period = static_cast<std::uint64_t>(std::llround(1.0 / (f * sim.config().dt)));
  double worst = 0.0, gap_worst = 0.0;
  for (std::uint64_t s = 0; s < 3 * period; ++s) {
    sim.step();
    if (s < period) continue;
    const double expected = m * (g + floor_acceleration(sim));
    worst = std::max(worst, std::fabs(sim.wall_force_floor()[0].z - expected) / (m * g));
    // Its bottom stays within the static overlap's swing of the moving floor.
    gap_worst = std::max(gap_worst, std::fabs(sim.particles().x[0].z - kR - sim.container_pose().floor_z));
  }
  EXPECT_LT(worst, 0.005);
  measured("vibration: floor force against m (g + a) [fraction of mg]", worst, 0.0, "");
  const Vibration& v = sim.config().container.vibration;
  EXPECT_GT(v.amplitude, 10.0 * gap_worst) << "the grain must ride the floor's " << v.amplitude << " m swing";
}

// Gamma 2 vertically: the floor pulls away faster than g, so the grain takes off once a period
// (a_floor < -g) and the floor then pushes nothing.
TEST(ShakenFloor, VerticalAboveOneGThrowsTheGrain) {
  Simulation sim = grain_on_shaken_floor(2.0, 100.0, VibrationAxis::vertical, paper::mu_wall);
  const auto period = static_cast<std::uint64_t>(std::llround(1.0 / (100.0 * sim.config().dt)));
  std::uint64_t airborne = 0;
  for (std::uint64_t s = 0; s < 3 * period; ++s) {
    sim.step();
    if (sim.wall_force_floor()[0].z == 0.0) ++airborne;
  }
  EXPECT_GT(airborne, period / 4) << "airborne steps";
}

// Horizontally, a grain that does not slip rolls: with friction F on the floor, m a = F and
// (2/5) m R^2 alpha = F R, and the contact point moves with the floor, so F = (2/7) m a_floor.
// At Gamma 0.2 that needs 0.057 of the weight, well below mu = 0.2. The tangential spring
// lets the contact creep a little: the law holds to 0.2 % of the weight after the first period
// (measured: 0.006 %).
TEST(ShakenFloor, HorizontalGrainRollsWithoutSlipping) {
  const double gamma = 0.2, f = 100.0;
  Simulation sim = grain_on_shaken_floor(gamma, f, VibrationAxis::horizontal, paper::mu_wall);
  const double m = sim.particles().mass[0], g = paper::gravity_m_s2;
  const auto period = static_cast<std::uint64_t>(std::llround(1.0 / (f * sim.config().dt)));
  double worst = 0.0, peak = 0.0;
  for (std::uint64_t s = 0; s < 3 * period; ++s) {
    sim.step();
    if (s < period) continue;
    const double fx = sim.wall_force_floor()[0].x;
    worst = std::max(worst, std::fabs(fx - 2.0 / 7.0 * m * floor_acceleration(sim)) / (m * g));
    peak = std::max(peak, std::fabs(fx));
  }
  EXPECT_LT(worst, 0.002);
  EXPECT_NEAR(peak, 2.0 / 7.0 * gamma * m * g, 0.02 * m * g);
  measured("vibration: rolling grain's friction against (2/7) m a [fraction of mg]", worst, 0.0, "");
}

// Gamma 2 horizontally: rolling would need (2/7) 2 = 0.57 of the weight, above mu = 0.2, so the
// grain slips and the friction stays at mu |F_n| (Coulomb), which it reaches every half period.
TEST(ShakenFloor, HorizontalAboveTheFrictionLimitSlides) {
  const double mu = paper::mu_wall;
  Simulation sim = grain_on_shaken_floor(2.0, 100.0, VibrationAxis::horizontal, mu);
  const double m = sim.particles().mass[0], g = paper::gravity_m_s2;
  const auto period = static_cast<std::uint64_t>(std::llround(1.0 / (100.0 * sim.config().dt)));
  double peak = 0.0, over = 0.0;
  for (std::uint64_t s = 0; s < 3 * period; ++s) {
    sim.step();
    const Vec3 fw = sim.wall_force_floor()[0];
    const double ft = std::hypot(fw.x, fw.y);
    peak = std::max(peak, ft);
    over = std::max(over, ft - mu * std::fabs(fw.z));
  }
  EXPECT_NEAR(peak, mu * m * g, 0.03 * mu * m * g);
  EXPECT_LE(over, 1e-12 * m * g) << "friction above the Coulomb limit";
}

}  // namespace
}  // namespace rodpull::test
