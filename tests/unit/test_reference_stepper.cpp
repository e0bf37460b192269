// Simulation::step against the plain serial step (engine/reference_stepper.hpp): the whole step,
// with its pair list, vector lanes, fused passes, skipped results, wall candidates and threads,
// must do what the written-out physics does.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <map>

#include "rodpull/engine/reference_stepper.hpp"
#include "rodpull/geometry/rod.hpp"
#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

/// A cup of the given radius with a floor, under gravity, and a rod of the paper's spheres of
/// the given length on its axis (cfg set for them; the grains are the caller's).
ParticleStore cup_around_rod(SimulationConfig& cfg, double container_radius, double rod_length) {
  cfg = bare_config();
  cfg.gravity = {0.0, 0.0, -paper::gravity_m_s2};
  cfg.container.radius = container_radius;
  cfg.container.has_floor = true;
  cfg.container.floor_z = 0.0;
  cfg.skin = 0.1e-3;
  ParticleStore p;
  RodSpec rod;
  rod.bottom_z = 0.5e-3;
  rod.length = rod_length;
  ParticleId id = 0;
  for (const Vec3& c : rod_sphere_centres(rod))
    p.add(id++, Species::rod, 0.5 * rod.sphere_diameter, paper::density_kg_m3, c, true);
  return p;
}

/// Grains falling into a small cup around a short rod of the paper's spheres, with friction on
/// every contact: pairs, rod contacts, the side wall and the floor all act within the run.
ParticleStore cup_with_rod(SimulationConfig& cfg) {
  ParticleStore p = cup_around_rod(cfg, 3.2e-3, 5.0e-3);
  auto id = static_cast<ParticleId>(p.size());
  Rng rng(11);
  // Layers of grains, inner rings next to the rod (thrown at it) and outer rings next to the
  // wall (thrown at it), one kind a layer, 1.7 mm apart: no overlaps at the start.
  for (int layer = 0; layer < 4; ++layer) {
    const bool inner = layer % 2 == 0;
    const int count = inner ? 5 : 8;
    for (int k = 0; k < count; ++k) {
      const double angle = 2.0 * std::numbers::pi * (k + 0.3 * layer) / count;
      const Vec3 e{std::cos(angle), std::sin(angle), 0.0};
      const double rr = inner ? 1.42e-3 : 2.36e-3;
      const std::size_t q = p.add(id++, Species::grain, 0.8e-3 * rng.uniform(0.9, 1.0), paper::density_kg_m3,
                                  Vec3{rr * e.x, rr * e.y, 1.3e-3 + 1.7e-3 * layer});
      p.v[q] = (inner ? -0.2 : 0.2) * e +
               Vec3{rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), layer == 0 ? -0.15 : -0.05};
      p.omega[q] = {rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-30, 30)};
    }
  }
  return p;
}

/// A column of ~2,900 grains, 24 a layer, thrown at each other, at the wall, the floor and a
/// rod of 20 mm on the axis: taller than a thread's ring of pair sums (a chunk of 1,024
/// particles plus a cross-section; FusedForces), so that the ring wraps around several times
/// in a step.
ParticleStore column_with_rod(SimulationConfig& cfg) {
  ParticleStore p = cup_around_rod(cfg, 6.0e-3, 20.0e-3);
  auto id = static_cast<ParticleId>(p.size());
  Rng rng(23);
  constexpr double spacing = 1.7e-3;
  for (int layer = 0; layer < 120; ++layer) {
    for (int a = -3; a <= 3; ++a) {
      for (int b = -3; b <= 3; ++b) {
        const double x = spacing * (a + 0.25 * (layer % 2)), y = spacing * (b + 0.25 * (layer % 3));
        const double rr = std::hypot(x, y);
        if (rr < 1.4e-3 || rr > 5.1e-3) continue;  // clear of the rod and of the wall
        const std::size_t q = p.add(id++, Species::grain, 0.8e-3 * rng.uniform(0.9, 1.0), paper::density_kg_m3,
                                    Vec3{x, y, 1.0e-3 + spacing * layer});
        p.v[q] = {rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6) - (layer == 0 ? 0.6 : 0.0)};
        p.omega[q] = {rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-30, 30)};
      }
    }
  }
  return p;
}

struct Deviation {
  double x = 0.0, v = 0.0, f = 0.0, rod = 0.0;
};

Deviation compare(const Simulation& sim, const ReferenceStepper& ref) {
  std::map<ParticleId, std::size_t> at;
  const ParticleStore& a = sim.particles();
  const ParticleStore& b = ref.particles();
  for (std::size_t i = 0; i < b.size(); ++i) at[b.id[i]] = i;
  Deviation d;
  double fscale = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::size_t j = at.at(a.id[i]);
    d.x = std::max(d.x, norm(a.x[i] - b.x[j]));
    d.v = std::max(d.v, norm(a.v[i] - b.v[j]));
    d.f = std::max(d.f, norm(a.force[i] - b.force[j]));
    fscale = std::max(fscale, norm(b.force[j]));
  }
  d.f /= fscale;
  d.rod = norm(sim.kinematic_force() - ref.kinematic_force()) / std::max(norm(ref.kinematic_force()), 1e-30);
  return d;
}

/// Simulation and ReferenceStepper side by side for `steps` steps (the rod at rest, then pulled
/// up from the half), on 1 and 2 threads, with the container shaken as `shaking` says (or at
/// rest) and gas flowing through it as `gas` says (or none), on the bed that `bed` makes.
void expect_step_does_what_the_written_out_step_does(const Vibration& shaking, const GasFlow& gas = {},
                                                     ParticleStore (*bed)(SimulationConfig&) = cup_with_rod,
                                                     int steps = 8000) {
  for (const int threads : {1, 2}) {
    SimulationConfig cfg;
    const ParticleStore p = bed(cfg);
    cfg.container.vibration = shaking;
    cfg.gas = gas;
    omp_set_num_threads(threads);
    Simulation sim(cfg, p);
    ReferenceStepper ref(cfg, p);
    const double grain_weight = p.mass.back() * paper::gravity_m_s2;
    sim.setup();
    ref.setup();
    double moved = 0.0;
    bool rod = false, side = false, floor = false;  // what the run touched, at the compared steps
    Deviation worst;
    for (int k = 0; k < steps; ++k) {
      if (k == steps / 2) {
        sim.set_kinematic_velocity({0.0, 0.0, 0.05});
        ref.set_kinematic_velocity({0.0, 0.0, 0.05});
      }
      // Nobody reads the pairs' results in most steps: the engine skips them, and carries the
      // grains into the next step, as a withdrawal does.
      sim.step(k % 50 == 49 ? PairResults::store : PairResults::skip);
      ref.step();
      // The rod's force is kept by every step, skipped or not.
      rod = rod || norm(ref.kinematic_force()) > 0.0;
      // Relative to the force, or to a grain's weight where the rod is barely touched.
      ASSERT_LE(norm(sim.kinematic_force() - ref.kinematic_force()),
                1e-12 * std::max(norm(ref.kinematic_force()), grain_weight))
          << "rod force at step " << k + 1;
      if (k % 50 == 49) {
        const Deviation d = compare(sim, ref);
        worst = {std::max(worst.x, d.x), std::max(worst.v, d.v), std::max(worst.f, d.f), std::max(worst.rod, d.rod)};
        ASSERT_LT(d.x, 1e-14) << "step " << k + 1 << ", " << threads << " thread(s)";
        ASSERT_LT(d.v, 1e-12) << "step " << k + 1;
        ASSERT_LT(d.f, 1e-12) << "step " << k + 1;
        ASSERT_LT(d.rod, 1e-12) << "step " << k + 1;
        for (std::size_t i = 0; i < p.size(); ++i) {
          side = side || norm(sim.wall_force_side()[i]) > 0.0;
          floor = floor || norm(sim.wall_force_floor()[i]) > 0.0;
        }
      }
    }
    for (std::size_t i = 0; i < p.size(); ++i) moved = std::max(moved, norm(ref.particles().x[i] - p.x[i]));
    EXPECT_GT(moved, 3e-4) << "the grains must have moved";
    std::printf("reference stepper, %d thread(s): largest |dx| %.3g m, |dv| %.3g m/s, |dF|/max|F| %.3g, rod %.3g\n",
                threads, worst.x, worst.v, worst.f, worst.rod);
    EXPECT_TRUE(rod && side && floor) << "the run must touch the rod " << rod << ", the side wall " << side
                                      << " and the floor " << floor;
    omp_set_num_threads(1);
  }
}

// Grains thrown at the rod and at the wall, falling onto the floor, rolling and sliding on each
// other. Both follow the same equations in the same order of operations per contact but sum
// each particle's contacts in another order, so they may differ by rounding: measured, positions
// agree exactly, velocities to 4e-17 m/s and forces to 3e-15 of the largest, on 1 and 2 threads.
// A wrong sign of one partner's torque in the reference fails at step 343.
TEST(ReferenceStepper, SimulationStepDoesWhatTheWrittenOutStepDoes) {
  expect_step_does_what_the_written_out_step_does(Vibration{});
}

/// A shaking of the cup while the grains fall and the rod is pulled: 0.15 mm, one and a half
/// skins (so the wall candidates must allow for the excursion), at 500 Hz (Gamma 150: a test of
/// the bookkeeping, not of physics), for three periods from step 1,000, then at rest again.
Vibration cup_shaking(VibrationAxis axis) {
  Vibration v;
  v.amplitude = 0.15e-3;
  v.period = 1.0 / 500.0;
  v.axis = axis;
  v.first_step = 1000;
  v.end_step = v.first_step + static_cast<std::uint64_t>(std::llround(3.0 * v.period / paper::time_step()));
  return v;
}

// The walls move in the wall pass's vector lanes and in the scalar evaluation outside a step;
// the reference moves them in the plain law.
TEST(ReferenceStepper, ShakenContainerVertically) {
  expect_step_does_what_the_written_out_step_does(cup_shaking(VibrationAxis::vertical));
}

// Air blown up through the cup at 2 m/s, above the grains' U_mf (Di Felice at porosity 0.45: 1.87 m/s):
// the engine then finishes its grains in the scalar body, carried into the next step as usual.
TEST(ReferenceStepper, GasFlowingUpThroughTheCup) {
  GasFlow air;
  air.superficial_velocity = 2.0;
  air.porosity = 0.45;
  expect_step_does_what_the_written_out_step_does(Vibration{}, air);
}

TEST(ReferenceStepper, ShakenContainerHorizontally) {
  expect_step_does_what_the_written_out_step_does(cup_shaking(VibrationAxis::horizontal));
}

// Each thread forms its pair sums in a ring of rows a chunk and a cross-section long
// (FusedForces); a column of many chunks wraps it several times a step.
TEST(ReferenceStepper, ColumnLongerThanTheRingOfPairSums) {
  SimulationConfig cfg;
  const ParticleStore p = column_with_rod(cfg);
  Simulation sim(cfg, p);
  sim.setup();
  const PairList& pl = sim.neighbors().pairs();
  std::uint32_t reach = 0;
  for (std::size_t k = 0; k < pl.first.size(); ++k) reach = std::max(reach, pl.second[k] - pl.first[k]);
  // The ring's rows: the next power of two from a chunk of 1,024 plus the reach.
  ASSERT_GT(p.size(), std::bit_ceil(1024u + reach + 1u) + 512u)
      << "the column must be longer than the ring (reach " << reach << ")";
  expect_step_does_what_the_written_out_step_does(Vibration{}, GasFlow{}, column_with_rod, 800);
}

}  // namespace
}  // namespace rodpull::test
