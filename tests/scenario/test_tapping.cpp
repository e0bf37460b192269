// Tapping (scenario/tapping.hpp): the tap impulse against its exact momentum and energy, the
// free flight of a tapped bed against v0^2 / 2g, and the phases of prepare_bed that the tap
// calibration branches off against prepare_bed itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "rodpull/scenario/prepare.hpp"
#include "rodpull/scenario/tapping.hpp"
#include "rodpull_test/fixtures.hpp"

namespace rodpull::scenario {
namespace {

double momentum_z(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  double pz = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.kinematic[i]) pz += p.mass[i] * p.v[i].z;
  return pz;
}

double centre_of_mass_z(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  double mz = 0.0, m = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.kinematic[i]) mz += p.mass[i] * p.x[i].z, m += p.mass[i];
  return mz / m;
}

TEST(Tapping, TapAddsTheSameUpwardVelocityToEveryGrainAndNoneToTheRod) {
  Simulation sim = test::colliding_cluster(3);
  sim.run(500);  // grains in contact, moving in every direction
  const std::size_t rod = sim.particles().add(1000, Species::rod, 0.1e-3, 2500.0, {0.0, 0.0, -5e-3}, true);
  const ParticleStore before = sim.particles();
  const double m = grain_mass(sim), pz = momentum_z(sim), ke = sim.kinetic_energy_translational();
  const double v0 = 0.125;
  tap(sim, v0);
  const ParticleStore& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double dz = i == rod ? 0.0 : v0;
    EXPECT_EQ(p.v[i].x, before.v[i].x);
    EXPECT_EQ(p.v[i].y, before.v[i].y);
    EXPECT_EQ(p.v[i].z, before.v[i].z + dz) << i;
    EXPECT_EQ(p.x[i].z, before.x[i].z);
    EXPECT_EQ(p.omega[i].z, before.omega[i].z);
  }
  // Momentum M v0 more; kinetic energy M v0^2/2 + v0 P_z more (|v + v0 e_z|^2 expanded).
  EXPECT_NEAR(momentum_z(sim), pz + m * v0, 1e-12 * m * v0);
  EXPECT_NEAR(sim.kinetic_energy_translational(), ke + 0.5 * m * v0 * v0 + v0 * pz, 1e-12 * (ke + m * v0 * v0));
}

TEST(Tapping, ABedAtRestFliesFreelyAndRisesByV0SquaredOver2g) {
  // A column of three grains at rest on the floor of a wide container: after the tap its centre
  // of mass flies freely, z0 + v0 t - g t^2 / 2, rises v0^2 / 2g and lands after 2 v0 / g.
  SimulationConfig cfg = test::bare_config();
  cfg.gravity = {0.0, 0.0, -9.8};
  cfg.container.radius = 10e-3;
  cfg.container.has_floor = true;
  ParticleStore p;
  const double r = 0.8e-3;
  for (int k = 0; k < 3; ++k) p.add(k, Species::grain, r, 2500.0, {0.0, 0.0, r + 2.0 * r * k});
  Simulation sim(cfg, std::move(p));
  sim.setup();
  for (int b = 0; b < 10; ++b) {
    sim.run(2000);
    sim.quench();
  }
  ASSERT_LT(sim.kinetic_energy_translational(), 1e-15);
  const double g = 9.8, v0 = std::sqrt(g * 2.0 * r);  // Gamma = 1
  const double rise = v0 * v0 / (2.0 * g);            // 0.8 mm
  const double z0 = centre_of_mass_z(sim);
  tap(sim, v0);
  double z_max = z0, worst = 0.0;
  const auto flight = static_cast<std::uint64_t>(2.0 * v0 / g / cfg.dt);
  for (std::uint64_t k = 1; k <= flight; ++k) {
    sim.step();
    const double t = static_cast<double>(k) * cfg.dt, z = centre_of_mass_z(sim);
    z_max = std::max(z_max, z);
    // Until just before the landing only gravity acts on the centre of mass (the grains' own
    // contacts are internal forces).
    if (k < flight * 49 / 50) worst = std::max(worst, std::fabs(z - (z0 + v0 * t - 0.5 * g * t * t)));
  }
  EXPECT_NEAR(z_max - z0, rise, 0.005 * rise);
  EXPECT_LT(worst, 0.005 * rise);
  // Landed: a few flights later the column rests where it started.
  for (int b = 0; b < 3; ++b) {
    sim.run(flight);
    sim.quench();
  }
  EXPECT_NEAR(centre_of_mass_z(sim), z0, 1e-3 * rise);
}

// A bed small enough for a fast test (about 120 grains, short phases): every phase of prepare_bed in play.
Scenario tiny_tapped_bed(long long taps) {
  Values v;
  v.set("container.diameter_m", 9e-3, "test");
  v.set("container.fill_height_m", 6e-3, "test");
  v.set("rod.depth_m", 3e-3, "test");
  v.set("rod.above_m", 2e-3, "test");
  v.set("preparation.max_sediment_steps", 20000LL, "test");  // not settled: bits are what matter here
  v.set("preparation.relax_block_steps", 2000LL, "test");
  v.set("preparation.max_relax_blocks", 2LL, "test");
  v.set("preparation.final_steps", 1000LL, "test");
  v.set("preparation.tap_period_s", 0.03, "test");
  v.set("preparation.taps", taps, "test");
  return resolve(v, "test");
}

TEST(Tapping, BranchingOffADepositedBedGivesTheBedsOfPrepare) {
  // The tap calibration taps one bed further and further and finishes copies of it; the bed it
  // measures for n taps must be, bit for bit, the one prepare_bed makes with n taps.
  const Scenario s = tiny_tapped_bed(2);
  PreparationReport direct_rep;
  const Simulation direct = prepare_bed(s, &direct_rep);
  EXPECT_EQ(direct_rep.taps, 2u);
  EXPECT_EQ(direct_rep.tap_steps, 2u * static_cast<std::uint64_t>(std::llround(0.03 / (5.0 * s.dt))));

  PreparationReport rep;
  Simulation bed = deposit_bed(s, &rep);
  tap_deposited_bed(s, bed, 1, &rep);
  Simulation after_one = bed;  // a branch the calibration would finish for 1 tap
  tap_deposited_bed(s, bed, 1, &rep);
  Simulation branch = bed;
  trim_bed(s, branch);
  relax_bed(s, branch, &rep);
  EXPECT_EQ(rep.taps, 2u);
  const ParticleStore& a = direct.particles();
  const ParticleStore& b = branch.particles();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id[i], b.id[i]);
    EXPECT_EQ(a.x[i].x, b.x[i].x);
    EXPECT_EQ(a.x[i].z, b.x[i].z);
    EXPECT_EQ(a.v[i].z, b.v[i].z);
  }
  // The taps did something: the one-tap branch differs.
  double moved = 0.0;
  for (std::size_t i = 0; i < after_one.particles().size(); ++i)
    moved = std::max(moved, std::fabs(after_one.particles().x[i].z - bed.particles().x[i].z));
  EXPECT_GT(moved, 1e-6);
}

TEST(Tapping, NoTapsByDefault) {
  EXPECT_EQ(Values{}.integer("preparation.taps"), 0);
  Simulation sim = test::colliding_cluster(2);
  const ParticleStore before = sim.particles();
  PreparationReport rep;
  tap_deposited_bed(tiny_tapped_bed(0), sim, 0, &rep);
  EXPECT_EQ(rep.taps, 0u);
  for (std::size_t i = 0; i < before.size(); ++i) EXPECT_EQ(sim.particles().v[i].z, before.v[i].z);
}

}  // namespace
}  // namespace rodpull::scenario
