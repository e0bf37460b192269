// Spec §5 T1 (static Hertz) for sphere-sphere, sphere-floor and sphere-cylinder contacts, and
// the static half of T11 (the equilibrium does not depend on the time step).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

TEST(StaticHertz, PairForceAtRestIsKnSqrtReffDelta32) {
  const ContactParams p = paper_law();
  const double ri = 0.8e-3, rj = 0.5e-3;
  for (double delta : {1e-8, 1e-7, 3e-6, 2e-5}) {
    const double r = ri + rj - delta;
    Vec3 shear{};
    const ContactForce cf =
        hertz_history({r, 0.0, 0.0}, r, delta, ri * rj / (ri + rj), {}, {}, 1e-6, shear, p, 1e-6, true);
    const double expected = p.k_n * std::sqrt(ri * rj / (ri + rj)) * std::pow(delta, 1.5);
    EXPECT_NEAR(cf.force.x, expected, 1e-12 * expected);
    measured("T1 pair force at delta " + label(delta) + " m", cf.force.x, expected, "N");
    EXPECT_EQ(cf.force.y, 0.0);
    EXPECT_EQ(cf.force.z, 0.0);
  }
}

// Settles one grain under gravity against a wall or a fixed sphere and returns the overlap.
double settled_overlap(SimulationConfig cfg, ParticleStore p, std::uint64_t steps,
                       const std::function<double(const Simulation&)>& overlap) {
  Simulation sim(std::move(cfg), std::move(p));
  sim.setup();
  sim.run(steps);
  return overlap(sim);
}

TEST(StaticHertz, SphereOnFloor) {
  const double d = paper::length_unit_m;
  const double R = 0.5 * d;
  for (double dt_scale : {1.0, 0.5}) {
    SimulationConfig cfg = bare_config(paper::time_step() * dt_scale);
    cfg.container.has_floor = true;
    cfg.gravity = {0.0, 0.0, -paper::gravity_m_s2};
    ParticleStore p;
    p.add(0, Species::grain, R, paper::density_kg_m3, {0.0, 0.0, R});
    const double delta = settled_overlap(cfg, p, static_cast<std::uint64_t>(30000 / dt_scale),
                                         [&](const Simulation& s) { return R - s.particles().x[0].z; });
    const double m = sphere_mass(R);
    const double expected = std::pow(m * paper::gravity_m_s2 / (paper::k_n() * std::sqrt(R)), 2.0 / 3.0);
    EXPECT_NEAR(expected / d, 5.16e-5, 0.005e-5);  // the spec's quoted value
    EXPECT_NEAR(delta, expected, 1e-4 * expected) << "dt scale " << dt_scale;
    measured("T1 sphere on floor overlap, dt x " + label(dt_scale), delta, expected, "m");
  }
}

TEST(StaticHertz, SphereAgainstCylinderWall) {
  const double R = 0.8e-3, Rc = 25.5e-3;
  SimulationConfig cfg = bare_config();
  cfg.container.radius = Rc;
  cfg.gravity = {paper::gravity_m_s2, 0.0, 0.0};  // presses the grain onto the side wall
  ParticleStore p;
  p.add(0, Species::grain, R, paper::density_kg_m3, {Rc - R, 0.0, 0.01});
  const double delta =
      settled_overlap(cfg, p, 40000, [&](const Simulation& s) { return s.particles().x[0].x + R - Rc; });
  const double r_eff = R * 2.0 * Rc / (2.0 * Rc - R);
  const double expected = std::pow(sphere_mass(R) * paper::gravity_m_s2 / (paper::k_n() * std::sqrt(r_eff)), 2.0 / 3.0);
  EXPECT_NEAR(delta, expected, 1e-4 * expected);
  measured("T1 sphere on cylinder wall overlap", delta, expected, "m");
  // The concave wall is stiffer than a plane: the overlap is measurably smaller.
  const double plane = std::pow(sphere_mass(R) * paper::gravity_m_s2 / (paper::k_n() * std::sqrt(R)), 2.0 / 3.0);
  EXPECT_LT(delta, plane * (1.0 - 0.005));
}

TEST(StaticHertz, GrainRestingOnKinematicSphere) {
  const double R = 0.8e-3, r = 0.125e-3;
  SimulationConfig cfg = bare_config();
  cfg.gravity = {0.0, 0.0, -paper::gravity_m_s2};
  ParticleStore p;
  p.add(0, Species::rod, r, paper::density_kg_m3, {0.0, 0.0, 0.0}, true);
  p.add(1, Species::grain, R, paper::density_kg_m3, {0.0, 0.0, R + r});
  const double delta = settled_overlap(cfg, p, 40000, [&](const Simulation& s) {
    for (std::size_t i = 0; i < s.particles().size(); ++i)
      if (s.particles().id[i] == 1) return R + r - s.particles().x[i].z;
    return 0.0;
  });
  const double expected =
      std::pow(sphere_mass(R) * paper::gravity_m_s2 / (paper::k_n() * std::sqrt(R * r / (R + r))), 2.0 / 3.0);
  EXPECT_NEAR(delta, expected, 1e-4 * expected);
  measured("T1 grain on kinematic rod sphere overlap", delta, expected, "m");
}

}  // namespace
}  // namespace rodpull::test
