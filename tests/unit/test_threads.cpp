// The threaded loops give identical trajectories for any number of threads.
#include <gtest/gtest.h>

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

// `threads` threads give the bits of one.
void expect_bits_of_one_thread(int threads) {
  const int saved = omp_get_max_threads();
  const auto a = settle(1);
  const auto b = settle(threads);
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

TEST(Threads, OneAndTwoThreadsGiveIdenticalBits) { expect_bits_of_one_thread(2); }

// Three threads: two halos, shared by all three after the barrier, so a thread's share spans
// the halos of two others.
TEST(Threads, ThreeThreadsGiveTheBitsOfOne) { expect_bits_of_one_thread(3); }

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
