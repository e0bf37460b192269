// The threaded loops give identical trajectories for any number of threads.
#include <gtest/gtest.h>

#include <map>
#include <stdexcept>
#include <utility>

#include <omp.h>

#include "rodpull/core/parallel.hpp"
#include "rodpull/engine/settling_bed.hpp"

namespace rodpull {
namespace {

// Both ways of forming the pair sums (SimulationConfig::pair_sums_from): in the pair pass (the
// default), and gathered in the per-particle pass.
constexpr std::size_t kSumsInPass = 0, kSumsGathered = ~std::size_t{0};
static_assert(SimulationConfig{}.pair_sums_from == kSumsInPass);

Simulation settling_bed(std::size_t pair_sums_from) {
  SettlingBedSpec spec;
  // 2,000 grains (issue 2) is above kParallelMin, so every loop of the step runs on the team.
  spec.grains = 2000;
  static_assert(2000 > kParallelMin);
  spec.initial_speed = 0.3;
  spec.lattice_spacing = 1.0;  // grains start almost touching: many sliding contacts soon
  Simulation sim = make_settling_bed(spec);
  sim.config().pair_sums_from = pair_sums_from;
  sim.setup();
  return sim;
}

// run() skips the pairs' results but in its last step.
std::map<ParticleId, std::pair<Vec3, Vec3>> settle(int threads, std::size_t pair_sums_from) {
  omp_set_num_threads(threads);
  Simulation sim = settling_bed(pair_sums_from);
  sim.run(1000);
  EXPECT_GT(sim.contact_count(), 150u);
  std::map<ParticleId, std::pair<Vec3, Vec3>> out;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) out[p.id[i]] = {p.x[i], p.omega[i]};
  return out;
}

// `threads` threads give the bits of one, and the pair sums formed in the pair pass give the
// bits of those gathered.
void expect_bits_of_one_thread(int threads, std::size_t pair_sums_from) {
  const int saved = omp_get_max_threads();
  const auto a = settle(1, kSumsGathered);
  const auto b = settle(threads, pair_sums_from);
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

TEST(Threads, OneAndTwoThreadsGiveIdenticalBits) {
  expect_bits_of_one_thread(2, kSumsGathered);
  expect_bits_of_one_thread(2, kSumsInPass);
}
TEST(Threads, SumsInThePairPassGiveTheBitsOfTheGather) { expect_bits_of_one_thread(1, kSumsInPass); }

// Steps that skip the pairs' results (Simulation::step(PairResults::skip)) give the state of
// steps that store them, on one thread (every particle's sums formed in the pair pass) and on
// two (the halo's gathered from the stored results); the last step's stored results are alike.
// (With the sums gathered, the results are always stored.)
// Observers of a state whose pair results were skipped get an error, not stale forces.
// The skipping steps leave their grains in the next step (Simulation's ahead_), whose rod is
// placed by the motion of that step: here it changes between steps, as a force-controlled pull
// changes it, and the list is rebuilt on the way. Reading the particles then is an error too.
TEST(Threads, SkippingThePairsResultsChangesNothing) {
  const int saved = omp_get_max_threads();
  for (const int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    Simulation stored = settling_bed(kSumsInPass), skipped = settling_bed(kSumsInPass);
    for (int s = 0; s < 600; ++s) {
      if (s % 50 == 17) {
        const Vec3 pull{0.0, 0.0, s % 100 == 17 ? 0.05 : 0.0};
        stored.set_kinematic_velocity(pull);
        skipped.set_kinematic_velocity(pull);
      }
      stored.step(PairResults::store);
      skipped.step(PairResults::skip);
    }
    EXPECT_THROW((void)skipped.contact_count(), std::logic_error);
    EXPECT_FALSE(skipped.settled());
    EXPECT_THROW((void)std::as_const(skipped).particles(), std::logic_error);
    EXPECT_THROW((void)skipped.kinetic_energy_translational(), std::logic_error);
    EXPECT_THROW((void)skipped.wall_force_side(), std::logic_error);
    EXPECT_GE(skipped.neighbors().rebuild_count(), 2u);
    EXPECT_EQ(skipped.neighbors().rebuild_count(), stored.neighbors().rebuild_count());
    EXPECT_EQ(skipped.kinematic_force().z, stored.kinematic_force().z);
    // A change of the rod's motion just before the step that stores, which finds the rod placed
    // by the old one.
    skipped.set_kinematic_velocity({0.0, 0.0, 0.02});
    stored.set_kinematic_velocity({0.0, 0.0, 0.02});
    skipped.step(PairResults::store);
    stored.step(PairResults::store);
    ASSERT_TRUE(skipped.pair_results_current());
    ASSERT_TRUE(skipped.settled());
    // The walls' forces kept per particle (not by the skipping steps), as the stores' steps kept them.
    std::size_t at_walls = 0;
    for (std::size_t i = 0; i < stored.wall_force_side().size(); ++i) {
      for (const auto& [u, w] : {std::pair{stored.wall_force_side()[i], skipped.wall_force_side()[i]},
                                 {stored.wall_force_floor()[i], skipped.wall_force_floor()[i]}}) {
        ASSERT_EQ(u.x, w.x) << threads << " threads, wall force of particle " << i;
        ASSERT_EQ(u.z, w.z) << threads << " threads, wall force of particle " << i;
        at_walls += u.z != 0.0;
      }
    }
    EXPECT_GT(at_walls, 5u);
    const auto& a = stored.particles();
    const auto& b = skipped.particles();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a.id[i], b.id[i]);
      for (const auto& [u, w] : {std::pair{a.x[i], b.x[i]},
                                 {a.v[i], b.v[i]},
                                 {a.omega[i], b.omega[i]},
                                 {a.force[i], b.force[i]},
                                 {a.torque[i], b.torque[i]}}) {
        ASSERT_EQ(u.x, w.x) << threads << " threads, particle " << a.id[i];
        ASSERT_EQ(u.y, w.y) << threads << " threads, particle " << a.id[i];
        ASSERT_EQ(u.z, w.z) << threads << " threads, particle " << a.id[i];
      }
    }
    const PairList& pa = stored.neighbors().pairs();
    const PairList& pb = skipped.neighbors().pairs();
    ASSERT_EQ(pa.size(), pb.size());
    std::size_t touching = 0;
    for (std::size_t k = 0; k < pa.size(); ++k) {
      ASSERT_EQ(pa.force[k].x, pb.force[k].x) << "pair " << k;
      ASSERT_EQ(pa.force[k].z, pb.force[k].z) << "pair " << k;
      ASSERT_EQ(pa.n_cross_ft[k].y, pb.n_cross_ft[k].y) << "pair " << k;
      touching += pa.force[k].z != 0.0;
    }
    EXPECT_GT(touching, 150u);
    EXPECT_EQ(stored.contact_count(), skipped.contact_count());
  }
  omp_set_num_threads(saved);
}

// The sums gathered from a step on (pair_sums_from raised) while the grains are left in the next
// step, and formed in the pass again later: the bits of steps that store. A changed time step
// after a step that left the grains ahead is an error, and the step is not counted.
TEST(Threads, ChangingHowTheSumsAreFormedWhileAheadChangesNothing) {
  const int saved = omp_get_max_threads();
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Simulation stored = settling_bed(kSumsInPass), skipped = settling_bed(kSumsInPass);
    for (int s = 0; s < 300; ++s) {
      if (s == 120 || s == 200) {
        const std::size_t from = s == 120 ? kSumsGathered : kSumsInPass;
        stored.config().pair_sums_from = from;
        skipped.config().pair_sums_from = from;
      }
      stored.step(PairResults::store);
      skipped.step(PairResults::skip);
    }
    ASSERT_FALSE(skipped.settled());
    const std::uint64_t count = skipped.step_count();
    const double dt = skipped.config().dt;
    skipped.config().dt = 0.5 * dt;
    EXPECT_THROW(skipped.step(PairResults::store), std::logic_error);
    EXPECT_EQ(skipped.step_count(), count);
    skipped.config().dt = dt;
    skipped.step(PairResults::store);
    stored.step(PairResults::store);
    const auto& a = stored.particles();
    const auto& b = skipped.particles();
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a.id[i], b.id[i]);
      for (const auto& [u, w] : {std::pair{a.x[i], b.x[i]}, {a.v[i], b.v[i]}, {a.omega[i], b.omega[i]}}) {
        ASSERT_EQ(u.x, w.x) << threads << " threads, particle " << a.id[i];
        ASSERT_EQ(u.z, w.z) << threads << " threads, particle " << a.id[i];
      }
    }
  }
  omp_set_num_threads(saved);
}

// Three threads: two halos, shared by all three after the barrier, so a thread's share spans
// the halos of two others.
TEST(Threads, ThreeThreadsGiveTheBitsOfOne) {
  expect_bits_of_one_thread(3, kSumsGathered);
  expect_bits_of_one_thread(3, kSumsInPass);
}

// After each barrier every thread sees what every other wrote before it: each round, each
// thread writes its slot, passes the barrier, and checks all slots (a broken barrier lets a
// thread read a slot of the round before). Plain writes, as the force passes make.
TEST(Threads, SpinBarrierMakesEveryWriteBeforeItVisibleAfterIt) {
  constexpr int kThreads = 3;
  constexpr std::uint64_t kRounds = 5000;
  SpinBarrier barrier;
  std::vector<std::uint64_t> slot(kThreads * 8, 0);  // a cache line apart
  int errors = 0;
  for (int region = 0; region < 2; ++region) {  // the round numbers go on across regions
    const std::uint64_t first = barrier.open(kThreads);
#pragma omp parallel num_threads(kThreads) reduction(+ : errors)
    {
      const auto nt = static_cast<std::size_t>(omp_get_num_threads());
      const auto me = static_cast<std::size_t>(omp_get_thread_num());
      for (std::uint64_t r = 0; r < kRounds; ++r) {
        slot[8 * me] = first + r;
        barrier.wait(me, nt, first + 2 * r);
        for (std::size_t u = 0; u < nt; ++u) errors += slot[8 * u] != first + r;
        // A second barrier before the next write, so no slot moves on while another thread reads it.
        barrier.wait(me, nt, first + 2 * r + 1);
      }
    }
    barrier.close(first + 2 * kRounds - 1);
  }
  EXPECT_EQ(errors, 0);
}

}  // namespace
}  // namespace rodpull
