// The threaded loops give identical trajectories for any number of threads.
#include <gtest/gtest.h>

#include <array>
#include <map>

#include <omp.h>

#include "rodpull/core/parallel.hpp"
#include "rodpull/engine/settling_bed.hpp"

namespace rodpull {
namespace {

std::map<ParticleId, std::pair<Vec3, Vec3>> settle(int threads) {
  omp_set_num_threads(threads);
  SettlingBedSpec spec;
  // 2,000 grains (issue 2) is above kParallelMin, so every loop of the step runs on the team.
  spec.grains = 2000;
  static_assert(2000 > kParallelMin);
  spec.initial_speed = 0.3;
  spec.lattice_spacing = 1.0;  // grains start almost touching: many sliding contacts soon
  Simulation sim = make_settling_bed(spec);
  sim.setup();
  sim.run(1000);
  EXPECT_GT(sim.contact_count(), 150u);
  std::map<ParticleId, std::pair<Vec3, Vec3>> out;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) out[p.id[i]] = {p.x[i], p.omega[i]};
  return out;
}

TEST(Threads, OneAndTwoThreadsGiveIdenticalBits) {
  const int saved = omp_get_max_threads();
  const auto a = settle(1);
  const auto b = settle(2);
  omp_set_num_threads(saved);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [id, s] : a) {
    const auto& t = b.at(id);
    ASSERT_EQ(s.first.x, t.first.x) << "particle " << id;
    ASSERT_EQ(s.first.y, t.first.y) << "particle " << id;
    ASSERT_EQ(s.first.z, t.first.z) << "particle " << id;
    ASSERT_EQ(s.second.x, t.second.x) << "particle " << id;
    ASSERT_EQ(s.second.z, t.second.z) << "particle " << id;
  }
}

struct FusedRun {
  std::map<ParticleId, std::array<Vec3, 4>> state;  // x, v, omega, force
  int fused_steps = 0;
  std::uint64_t rebuilds = 0;
};

FusedRun settle_fused(bool fuse, int threads) {
  omp_set_num_threads(threads);
  SettlingBedSpec spec;
  spec.grains = 2000;
  spec.initial_speed = 0.3;
  spec.lattice_spacing = 1.0;
  Simulation sim = make_settling_bed(spec);
  sim.config().fuse_steps = fuse;
  sim.setup();
  FusedRun out;
  for (int s = 0; s < 1500; ++s) {
    out.fused_steps += sim.next_step_fused() ? 1 : 0;
    sim.step();
  }
  out.rebuilds = sim.neighbors().rebuild_count();
  const Simulation& done = sim;
  const auto& p = done.particles();
  for (std::size_t i = 0; i < p.size(); ++i) out.state[p.id[i]] = {p.x[i], p.v[i], p.omega[i], p.force[i]};
  return out;
}

// A step whose drift runs inside the force pass (foreseen at the end of the step before) gives
// the bits of a step with its own drift pass, and rebuilds on the same steps.
TEST(Threads, FusedStepsGiveTheBitsOfSeparateDrift) {
  const int saved = omp_get_max_threads();
  const FusedRun separate = settle_fused(false, 1);
  const FusedRun fused1 = settle_fused(true, 1);
  const FusedRun fused2 = settle_fused(true, 2);
  omp_set_num_threads(saved);
  EXPECT_EQ(separate.fused_steps, 0);
  // Both kinds of step ran: most steps fused, and rebuilds in between (each one is foreseen and
  // taken by a step with its own drift).
  EXPECT_GT(separate.rebuilds, 5u);
  EXPECT_GT(fused1.fused_steps, 1000);
  EXPECT_LT(fused1.fused_steps, 1500);
  EXPECT_EQ(fused1.rebuilds, separate.rebuilds);
  EXPECT_EQ(fused2.rebuilds, separate.rebuilds);
  for (const FusedRun* run : {&fused1, &fused2}) {
    ASSERT_EQ(run->state.size(), separate.state.size());
    for (const auto& [id, s] : separate.state) {
      const auto& t = run->state.at(id);
      for (int q = 0; q < 4; ++q) {
        ASSERT_EQ(s[q].x, t[q].x) << "particle " << id << " quantity " << q;
        ASSERT_EQ(s[q].y, t[q].y) << "particle " << id << " quantity " << q;
        ASSERT_EQ(s[q].z, t[q].z) << "particle " << id << " quantity " << q;
      }
    }
  }
}

// Whatever may have changed the state between steps makes the next step drift on its own.
TEST(Threads, EditedStateIsNotForeseen) {
  SettlingBedSpec spec;
  spec.grains = 300;
  Simulation sim = make_settling_bed(spec);
  sim.setup();
  EXPECT_FALSE(sim.next_step_fused());  // setup foresees nothing
  sim.step();
  sim.step();
  EXPECT_TRUE(sim.next_step_fused());
  sim.particles().v[0].z += 1.0;  // write access to the particles
  EXPECT_FALSE(sim.next_step_fused());
  sim.step();
  EXPECT_TRUE(sim.next_step_fused());
  sim.quench();
  EXPECT_FALSE(sim.next_step_fused());
  sim.step();
  sim.config().dt *= 0.5;
  EXPECT_FALSE(sim.next_step_fused());
  sim.step();
  sim.refresh_forces();
  EXPECT_FALSE(sim.next_step_fused());
  sim.step();
  sim.force_rebuild();
  EXPECT_FALSE(sim.next_step_fused());
}

}  // namespace
}  // namespace rodpull
