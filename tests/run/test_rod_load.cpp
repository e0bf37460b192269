// The grains' load on the rod (measure/rod_load.hpp), native and imported alike, against the
// Hertz law at rest: |F_n| = k_n sqrt(R_eff) delta^(3/2) for each grain-rod contact.
#include <gtest/gtest.h>

#include <cmath>

#include "rodpull/measure/rod_load.hpp"
#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

double hertz_at_rest(double ri, double rj, double delta) {
  return paper::k_n() * std::sqrt(ri * rj / (ri + rj)) * std::pow(delta, 1.5);
}

TEST(RodLoad, SumsTheNormalForcesOfGrainRodContactsOnly) {
  const double r = 0.125e-3, R = 0.8e-3;
  const double d1 = 2e-6, d2 = 5e-6;
  SimulationConfig cfg = bare_config();
  cfg.gravity = {};
  cfg.skin = 0.2e-3;
  ParticleStore p;
  p.add(0, Species::rod, r, paper::density_kg_m3, {0.0, 0.0, 0.0}, true);
  p.add(1, Species::rod, r, paper::density_kg_m3, {0.0, 0.0, 2 * r}, true);   // rod-rod: never a load
  p.add(2, Species::grain, R, paper::density_kg_m3, {R + r - d1, 0.0, 0.0});  // touches sphere 0
  // touches sphere 1 along a slanted normal, and grain 2 (a grain-grain contact: not the rod's)
  const Vec3 n{-0.6, 0.0, 0.8};
  p.add(3, Species::grain, R, paper::density_kg_m3, Vec3{0.0, 0.0, 2 * r} + (R + r - d2) * n);
  p.add(4, Species::grain, R, paper::density_kg_m3, {0.0, R + r + 0.1e-3, 0.0});  // listed, not touching
  Simulation sim(cfg, p);
  sim.setup();
  const measure::RodLoad load = measure::rod_load(sim);
  EXPECT_EQ(load.contacts, 2u);
  const double expected = hertz_at_rest(r, R, d1) + hertz_at_rest(r, R, d2);
  EXPECT_NEAR(load.normal_N, expected, 1e-10 * expected);
  EXPECT_EQ(load.mu, paper_law().mu);

  // The same forces as an imported frame's explicit contacts give the same load.
  std::vector<measure::PairForce> pairs;
  const auto& pl = sim.neighbors().pairs();
  for (std::size_t k = 0; k < pl.size(); ++k)
    if (pl.force[k].x != 0.0 || pl.force[k].y != 0.0 || pl.force[k].z != 0.0)
      pairs.push_back({pl.first[k], pl.second[k], pl.force[k]});
  const measure::RodLoad imported = measure::rod_load(sim.particles(), pairs, paper_law().mu);
  EXPECT_EQ(imported.contacts, load.contacts);
  EXPECT_DOUBLE_EQ(imported.normal_N, load.normal_N);
}

TEST(RodLoad, RefusesStalePairResults) {
  SimulationConfig cfg = bare_config();
  cfg.skin = 0.2e-3;
  ParticleStore p;
  p.add(0, Species::rod, 0.125e-3, paper::density_kg_m3, {0.0, 0.0, 0.0}, true);
  p.add(1, Species::grain, 0.8e-3, paper::density_kg_m3, {0.9e-3, 0.0, 0.0});
  Simulation sim(cfg, p);
  sim.setup();
  sim.step(PairResults::skip);
  EXPECT_THROW(measure::rod_load(sim), std::logic_error);
}

// A contact slides when its tangential force reaches mu |F_n|, whatever the direction.
TEST(RodLoad, CountsTheContactsAtTheCoulombLimitAsSliding) {
  const double mu = 0.5;
  const Vec3 del{1e-3, 0.0, 0.0};
  const Vec3 t = (1.0 / norm(Vec3{0.0, 0.3, -0.7})) * Vec3{0.0, 0.3, -0.7};
  measure::RodLoad load{mu};
  load.add(del, Vec3{2e-3, 0.0, 0.0} + (mu * 2e-3) * t);         // at the limit
  load.add(del, Vec3{-1e-3, 0.0, 0.0} + (0.9 * mu * 1e-3) * t);  // held by its spring
  load.add(del, Vec3{3e-3, 0.0, 0.0});                           // no tangential force
  EXPECT_EQ(load.contacts, 3u);
  EXPECT_EQ(load.sliding, 1u);
  EXPECT_DOUBLE_EQ(load.normal_N, 6e-3);
}

// A grain pressed on a rod sphere and moved along it: in the first step its tangential force is
// nearly all the dashpot's, sqrt(delta R_eff) m gamma_t v_t (the spring has stretched by dt v_t:
// 4 % of it here), against the cap mu k_n delta sqrt(delta R_eff): it slides from the first step
// when v_t > mu k_n delta / (m gamma_t) (m_eff = m, the rod is infinitely heavy), and not at half
// that. (At the setup evaluation the law has no history yet and zeroes a capped force, as LAMMPS.)
TEST(RodLoad, AGrainDraggedFasterThanTheDashpotLimitSlides) {
  const double r = 0.125e-3, R = 0.8e-3, delta = 2e-6;
  const ContactParams law = paper_law();
  const double v_limit = law.mu * law.k_n * delta / (sphere_mass(R) * law.gamma_t);
  for (const double factor : {0.5, 2.0}) {
    SimulationConfig cfg = bare_config();
    cfg.gravity = {};
    cfg.skin = 0.2e-3;
    ParticleStore p;
    p.add(0, Species::rod, r, paper::density_kg_m3, {0.0, 0.0, 0.0}, true);
    p.add(1, Species::grain, R, paper::density_kg_m3, {R + r - delta, 0.0, 0.0});
    p.v[1] = {0.0, 0.0, factor * v_limit};
    Simulation sim(cfg, p);
    sim.setup();
    sim.step();
    const measure::RodLoad load = measure::rod_load(sim);
    ASSERT_EQ(load.contacts, 1u);
    EXPECT_EQ(load.sliding, factor > 1.0 ? 1u : 0u) << "v_t = " << factor << " x the limit " << v_limit << " m/s";
  }
}

}  // namespace
}  // namespace rodpull::test
