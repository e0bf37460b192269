// Spec §5 T5 (sliding to rolling on a plane) and T6 (incline threshold), on the floor wall.
#include <gtest/gtest.h>

#include <cmath>

#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

constexpr double kR = 0.8e-3;

// A grain resting on the floor at its static overlap under the normal gravity g_n, so that the
// normal contact starts balanced.
Simulation grain_on_floor(const Vec3& gravity, const Vec3& v0, double mu) {
  SimulationConfig cfg = bare_config();
  cfg.container.has_floor = true;
  cfg.container.wall.mu = mu;
  cfg.gravity = gravity;
  const double gn = -gravity.z;
  const double delta = std::pow(sphere_mass(kR) * gn / (paper::k_n() * std::sqrt(kR)), 2.0 / 3.0);
  ParticleStore p;
  p.add(0, Species::grain, kR, paper::density_kg_m3, {0.0, 0.0, kR - delta});
  p.v[0] = v0;
  Simulation sim(cfg, std::move(p));
  sim.setup();
  return sim;
}

TEST(SlidingToRolling, OnsetTimeAndFinalSpeed) {
  const double g = paper::gravity_m_s2, mu = 0.2, v0 = 0.1;
  Simulation sim = grain_on_floor({0.0, 0.0, -g}, {v0, 0.0, 0.0}, mu);
  const double t_star = 2.0 * v0 / (7.0 * mu * g);
  const auto slip = [&] { return sim.particles().v[0].x - kR * sim.particles().omega[0].y; };
  double t_roll = -1.0, prev_slip = slip(), prev_t = 0.0;
  const auto steps = static_cast<std::uint64_t>(2.5 * t_star / sim.config().dt);
  for (std::uint64_t s = 0; s < steps; ++s) {
    sim.step();
    const double sl = slip();
    if (t_roll < 0.0 && sl <= 0.0) t_roll = prev_t + (sim.time() - prev_t) * prev_slip / (prev_slip - sl);
    prev_slip = sl;
    prev_t = sim.time();
  }
  ASSERT_GT(t_roll, 0.0);
  EXPECT_NEAR(t_roll, t_star, 0.02 * t_star);
  measured("T5 onset of rolling", t_roll, t_star, "s");
  const double v_final = sim.particles().v[0].x;
  EXPECT_NEAR(v_final, 5.0 * v0 / 7.0, 0.02 * 5.0 * v0 / 7.0);
  measured("T5 final speed", v_final, 5.0 * v0 / 7.0, "m/s");
  const double ke0 = 0.5 * sphere_mass(kR) * v0 * v0;
  const double ke = sim.kinetic_energy_translational() + sim.kinetic_energy_rotational();
  EXPECT_NEAR(ke / ke0, 5.0 / 7.0, 0.02 * 5.0 / 7.0);
  measured("T5 kinetic energy kept", ke / ke0, 5.0 / 7.0);
  // Slip distance 12 v0^2/(49 mu g) is implied by the two above; the spin is about +y.
  EXPECT_GT(sim.particles().omega[0].y, 0.0);
}

// Acceleration along the incline measured over a fixed time from rest.
double incline_acceleration(double theta, double mu, double* spin_ratio) {
  const double g = paper::gravity_m_s2;
  Simulation sim = grain_on_floor({g * std::sin(theta), 0.0, -g * std::cos(theta)}, {}, mu);
  const double T = 0.02;
  sim.run(static_cast<std::uint64_t>(T / sim.config().dt));
  const double v = sim.particles().v[0].x;
  *spin_ratio = kR * sim.particles().omega[0].y / v;
  return v / sim.time();
}

TEST(Incline, RollsWithoutSlippingBelowThreshold) {
  const double g = paper::gravity_m_s2, mu = 0.2;
  const double theta = std::atan(0.5);  // tan(theta) = 0.5 <= 3.5 mu = 0.7
  double ratio = 0.0;
  const double a = incline_acceleration(theta, mu, &ratio);
  EXPECT_NEAR(a, 5.0 / 7.0 * g * std::sin(theta), 0.02 * 5.0 / 7.0 * g * std::sin(theta));
  EXPECT_NEAR(ratio, 1.0, 0.02);
  measured("T6 rolling acceleration, tan 0.5", a, 5.0 / 7.0 * g * std::sin(theta), "m/s^2");
  measured("T6 R omega / v when rolling", ratio, 1.0);
}

TEST(Incline, SlidesAboveThreshold) {
  const double g = paper::gravity_m_s2, mu = 0.2;
  const double theta = std::atan(1.0);  // tan(theta) = 1 > 0.7
  double ratio = 0.0;
  const double a = incline_acceleration(theta, mu, &ratio);
  const double expected = g * (std::sin(theta) - mu * std::cos(theta));
  EXPECT_NEAR(a, expected, 0.02 * expected);
  measured("T6 sliding acceleration, tan 1", a, expected, "m/s^2");
  // Spin grows at 5 mu g cos(theta)/(2R): R omega / v = (5 mu cos)/(2 (sin - mu cos)).
  const double expected_ratio = 2.5 * mu * std::cos(theta) / (std::sin(theta) - mu * std::cos(theta));
  EXPECT_NEAR(ratio, expected_ratio, 0.03 * expected_ratio);
  measured("T6 R omega / v when sliding", ratio, expected_ratio);
}

}  // namespace
}  // namespace rodpull::test
