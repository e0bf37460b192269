// Neighbour search: the contact set equals an O(N^2) search on random polydisperse packings,
// before and after rebuilds and reorderings; history is carried by ids across rebuilds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <utility>

#include "rodpull/core/error.hpp"
#include "rodpull/core/rng.hpp"
#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

using IdPair = std::pair<ParticleId, ParticleId>;

IdPair ordered(ParticleId a, ParticleId b) { return a < b ? IdPair{a, b} : IdPair{b, a}; }

std::set<IdPair> brute_force_contacts(const ParticleStore& p) {
  std::set<IdPair> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.species[i] == Species::rod && p.species[j] == Species::rod) continue;
      const double rs = p.radius[i] + p.radius[j];
      if (norm2(p.x[i] - p.x[j]) < rs * rs) out.insert(ordered(p.id[i], p.id[j]));
    }
  return out;
}

std::set<IdPair> listed_contacts(const Simulation& sim) {
  std::set<IdPair> out;
  const auto& p = sim.particles();
  const auto& pl = sim.neighbors().pairs();
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const auto i = pl.first[k], j = pl.second[k];
    const double rs = p.radius[i] + p.radius[j];
    if (norm2(p.x[i] - p.x[j]) < rs * rs) out.insert(ordered(p.id[i], p.id[j]));
  }
  return out;
}

Simulation random_packing(std::uint64_t seed, std::size_t n) {
  Rng rng(seed);
  ParticleStore p;
  const double L = 12e-3;
  for (std::size_t i = 0; i < n; ++i) {
    const bool rod = i % 7 == 0;
    const double r = rod ? 0.125e-3 : rng.uniform(0.4e-3, 1.1e-3);
    p.add(static_cast<ParticleId>(i), rod ? Species::rod : Species::grain, r, 2500.0,
          {rng.uniform(0, L), rng.uniform(0, L), rng.uniform(0, 2 * L)});
  }
  SimulationConfig cfg = bare_config();
  cfg.skin = 0.15e-3;
  return Simulation(cfg, std::move(p));
}

TEST(NeighborList, ContactSetEqualsBruteForce) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Simulation sim = random_packing(seed, 1500);
    sim.setup();
    const auto expected = brute_force_contacts(sim.particles());
    ASSERT_GT(expected.size(), 500u);
    EXPECT_EQ(listed_contacts(sim), expected);

    // Move every particle by up to 0.6 skin: the list must be rebuilt and still be complete.
    Rng rng(seed + 100);
    for (auto& x : sim.particles().x)
      x += Vec3{rng.uniform(-0.35, 0.35), rng.uniform(-0.35, 0.35), rng.uniform(-0.35, 0.35)} * 0.15e-3;
    ASSERT_TRUE(sim.neighbors().needs_rebuild(sim.particles()));
    sim.setup();
    EXPECT_EQ(listed_contacts(sim), brute_force_contacts(sim.particles()));

    // Any reordering of the particles gives the same contact set.
    std::vector<std::uint32_t> perm(sim.particles().size());
    std::iota(perm.begin(), perm.end(), 0u);
    std::shuffle(perm.begin(), perm.end(), std::mt19937_64(seed));
    sim.reorder(perm);
    EXPECT_EQ(listed_contacts(sim), brute_force_contacts(sim.particles()));
  }
}

TEST(NeighborList, MotionWithinHalfSkinNeedsNoRebuildAndMissesNothing) {
  Simulation sim = random_packing(11, 1000);
  sim.setup();
  Rng rng(5);
  for (auto& x : sim.particles().x) {
    const Vec3 d{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    x += (0.49 * 0.15e-3 / std::max(norm(d), 1e-12)) * d;
  }
  EXPECT_FALSE(sim.neighbors().needs_rebuild(sim.particles()));
  EXPECT_EQ(listed_contacts(sim), brute_force_contacts(sim.particles()));
}

std::map<IdPair, Vec3> history_by_ids(const Simulation& sim) {
  std::map<IdPair, Vec3> out;
  const auto& p = sim.particles();
  const auto& pl = sim.neighbors().pairs();
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const Vec3 s = pl.shear[k];
    if (norm2(s) == 0.0) continue;
    const ParticleId a = p.id[pl.first[k]], b = p.id[pl.second[k]];
    out[ordered(a, b)] = a < b ? s : -s;
  }
  return out;
}

TEST(NeighborList, HistorySurvivesRebuildAndReorderBitForBit) {
  Simulation sim = colliding_cluster(6);
  for (int s = 0; s < 3000 && history_by_ids(sim).size() <= 100; ++s) sim.step();
  const auto before = history_by_ids(sim);
  ASSERT_GT(before.size(), 100u) << "needs many sliding contacts";
  std::vector<std::uint32_t> perm(sim.particles().size());
  std::iota(perm.rbegin(), perm.rend(), 0u);  // reverse order flips every pair orientation
  sim.reorder(perm);
  const auto after = history_by_ids(sim);
  ASSERT_EQ(after.size(), before.size());
  for (const auto& [key, s] : before) {
    const Vec3& t = after.at(key);
    EXPECT_EQ(s.x, t.x);
    EXPECT_EQ(s.y, t.y);
    EXPECT_EQ(s.z, t.z);
  }
}

TEST(NeighborList, FrequentRebuildsDoNotChangeTheTrajectory) {
  // The same cluster, once with a skin so large the list is never rebuilt, once rebuilding and
  // re-sorting every few steps: sliding contacts must carry their history through every rebuild.
  auto run = [](double skin, bool sort, std::size_t* sliding) {
    Simulation sim = colliding_cluster(6, skin, sort);
    *sliding = 0;
    for (int s = 0; s < 3000; ++s) {
      sim.step();
      *sliding = std::max(*sliding, history_by_ids(sim).size());
    }
    return sim;
  };
  std::size_t sliding_calm = 0, sliding_busy = 0;
  Simulation calm = run(12.0e-3, false, &sliding_calm);
  Simulation busy = run(0.004e-3, true, &sliding_busy);
  EXPECT_EQ(calm.neighbors().rebuild_count(), 0u);
  EXPECT_GT(busy.neighbors().rebuild_count(), 100u);
  EXPECT_GT(sliding_calm, 100u);
  EXPECT_EQ(sliding_calm, sliding_busy);
  std::map<ParticleId, Vec3> xa;
  for (std::size_t i = 0; i < calm.particles().size(); ++i) xa[calm.particles().id[i]] = calm.particles().x[i];
  double max_dev = 0.0;
  for (std::size_t i = 0; i < busy.particles().size(); ++i)
    max_dev = std::max(max_dev, norm(busy.particles().x[i] - xa.at(busy.particles().id[i])));
  // Only the order of summation differs between the two runs: rounding-level deviations.
  EXPECT_LT(max_dev, 1e-13);
}

}  // namespace
// A non-finite position (a run gone bad, or a state that slipped past validation) ends the
// neighbour search with an error naming the particle: it sent the grid's cell search into an
// endless loop before.
TEST(NeighborList, NonFinitePositionIsAnErrorNotAHang) {
  Simulation sim = random_packing(4, 200);
  sim.particles().x[17].y = std::numeric_limits<double>::infinity();
  NeighborList nl(1e-4);
  try {
    nl.build(sim.particles(), {});
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("particle id " + std::to_string(sim.particles().id[17])), std::string::npos)
        << e.what();
  }
  sim.particles().x[17].y = std::nan("");
  EXPECT_THROW(nl.spatial_order(sim.particles()), RunError);
}

}  // namespace rodpull::test
