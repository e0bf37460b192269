// Per-particle stress (paper Eq. 3, physics.md §2.2) on hand-built states of 1-4 spheres whose stress
// tensors follow from the Hertz law in closed form, and the virial sum identity on a cluster
// with many oblique, sliding contacts (physics.md T8: the total is the same for every split).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rodpull/measure/stress.hpp"
#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

using measure::StressOptions;
using measure::StressSplit;
using measure::Tensor3;

double volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

/// Static Hertz normal force Kn sqrt(R_eff delta) delta (physics.md T1).
double hertz(double r1, double r2, double overlap) {
  return paper::k_n() * std::sqrt(overlap * r1 * r2 / (r1 + r2)) * overlap;
}

Simulation at_rest(ParticleStore p, SimulationConfig cfg = bare_config()) {
  Simulation sim(cfg, std::move(p));
  sim.setup();  // forces at zero velocity: no damping, no history
  return sim;
}

void expect_tensor(const Tensor3& t, const std::array<double, 9>& want, double tol, const char* what) {
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(t.c[k], want[k], tol) << what << " component " << k / 3 << k % 3;
}

TEST(Stress, TwoEqualSpheresUnderCompression) {
  const double R = 0.8e-3, delta = 2e-6;
  ParticleStore p;
  p.add(0, Species::grain, R, paper::density_kg_m3, {0, 0, 0});
  p.add(1, Species::grain, R, paper::density_kg_m3, {2 * R - delta, 0, 0});
  const Simulation sim = at_rest(std::move(p));
  const double fn = hertz(R, R, delta);
  // sigma_xx = -(R - delta/2) fn / V on both spheres; every other component vanishes.
  const double sxx = -(R - 0.5 * delta) * fn / volume(R);
  for (StressSplit split : {StressSplit::contact_point, StressSplit::radical_plane, StressSplit::lammps}) {
    const auto s = measure::particle_stress(sim, {split, true, false});
    for (int i = 0; i < 2; ++i) {
      expect_tensor(s[i], {sxx, 0, 0, 0, 0, 0, 0, 0, 0}, 1e-9 * std::fabs(sxx), measure::split_name(split));
      EXPECT_NEAR(s[i].pressure(), -sxx / 3.0, 1e-9 * std::fabs(sxx));
      EXPECT_GT(s[i].pressure(), 0.0) << "compression is positive";
    }
  }
}

TEST(Stress, UnequalSpheresSplitTheVirialAsEachConventionSays) {
  // A grain against a rod-sized sphere: the three splits differ by the lever arms (physics.md §2.2).
  const double R1 = 0.8e-3, R2 = 0.125e-3, delta = 1e-6;
  const double r = R1 + R2 - delta;
  ParticleStore p;
  p.add(0, Species::grain, R1, paper::density_kg_m3, {0, 0, 0});
  p.add(1, Species::grain, R2, paper::density_kg_m3, {0, 0, r});
  const Simulation sim = at_rest(std::move(p));
  const double fn = hertz(R1, R2, delta);
  struct Case {
    StressSplit split;
    double a1, a2;
  };
  const double radical = (r * r + R1 * R1 - R2 * R2) / (2 * r);
  for (const Case& c :
       {Case{StressSplit::contact_point, R1 - delta / 2, R2 - delta / 2},
        Case{StressSplit::radical_plane, radical, r - radical}, Case{StressSplit::lammps, r / 2, r / 2}}) {
    const auto s = measure::particle_stress(sim, {c.split, true, false});
    EXPECT_NEAR(s[0](2, 2), -c.a1 * fn / volume(R1), 1e-9 * c.a1 * fn / volume(R1)) << measure::split_name(c.split);
    EXPECT_NEAR(s[1](2, 2), -c.a2 * fn / volume(R2), 1e-9 * c.a2 * fn / volume(R2)) << measure::split_name(c.split);
    // V_1 sigma_1 + V_2 sigma_2 = -r fn for every split.
    EXPECT_NEAR(volume(R1) * s[0](2, 2) + volume(R2) * s[1](2, 2), -r * fn, 1e-9 * r * fn);
  }
  // The small sphere's lever is R2 - delta/2 with Eq. (3) but r/2 in LAMMPS: (R1 + R2)/(2 R2) = 3.7x.
  const double ratio = measure::particle_pressure(sim, {StressSplit::lammps, true, false})[1] /
                       measure::particle_pressure(sim, {StressSplit::contact_point, true, false})[1];
  EXPECT_NEAR(ratio, (r / 2) / (R2 - delta / 2), 1e-9);
}

TEST(Stress, ChainOfThreeLoadsTheMiddleSphereTwice) {
  const double R = 0.8e-3, d1 = 1e-6, d2 = 3e-6;
  ParticleStore p;
  p.add(0, Species::grain, R, paper::density_kg_m3, {0, 0, 0});
  p.add(1, Species::grain, R, paper::density_kg_m3, {2 * R - d1, 0, 0});
  p.add(2, Species::grain, R, paper::density_kg_m3, {4 * R - d1 - d2, 0, 0});
  const Simulation sim = at_rest(std::move(p));
  const auto s = measure::particle_stress(sim);
  const double f1 = hertz(R, R, d1), f2 = hertz(R, R, d2), V = volume(R);
  EXPECT_NEAR(s[0](0, 0), -(R - d1 / 2) * f1 / V, 1e-9 * f1 * R / V);
  EXPECT_NEAR(s[1](0, 0), -((R - d1 / 2) * f1 + (R - d2 / 2) * f2) / V, 1e-9 * f2 * R / V);
  EXPECT_NEAR(s[2](0, 0), -(R - d2 / 2) * f2 / V, 1e-9 * f2 * R / V);
  EXPECT_NEAR(s[1](1, 1), 0.0, 1e-12 * f2 * R / V);
}

TEST(Stress, SphereOnThreeSpheresHasTheTetrahedralTensor) {
  // A sphere resting on three at polar angle theta (between the contact normal and -z) and
  // azimuths 0, 120, 240 degrees, all at the same overlap: sum_k n_k (x) n_k is
  // diag(1.5 sin^2, 1.5 sin^2, 3 cos^2), so sigma = -a fn diag(...) / V (off-diagonals vanish).
  const double R = 0.8e-3, delta = 2e-6, theta = 0.6;
  const double dist = 2 * R - delta;
  ParticleStore p;
  p.add(0, Species::grain, R, paper::density_kg_m3, {0, 0, 0});
  for (int k = 0; k < 3; ++k) {
    const double phi = 2.0 * std::numbers::pi * k / 3.0;
    p.add(static_cast<ParticleId>(k + 1), Species::grain, R, paper::density_kg_m3,
          {-dist * std::sin(theta) * std::cos(phi), -dist * std::sin(theta) * std::sin(phi), -dist * std::cos(theta)});
  }
  const Simulation sim = at_rest(std::move(p));
  const double fn = hertz(R, R, delta), a = R - delta / 2, V = volume(R);
  const double sh = std::sin(theta), ch = std::cos(theta);
  const auto s = measure::particle_stress(sim)[0];
  const double scale = a * fn / V;
  expect_tensor(s, {-1.5 * sh * sh * scale, 0, 0, 0, -1.5 * sh * sh * scale, 0, 0, 0, -3 * ch * ch * scale},
                1e-9 * scale, "top sphere");
  EXPECT_NEAR(s.pressure(), scale, 1e-9 * scale);  // tr(n (x) n) = 1 per contact
}

TEST(Stress, TangentialForceFillsTheComponentOfItsDirection) {
  // Two spheres along x with a stored tangential history along y: the force on 0 has
  // f_y = -sqrt(delta R_eff) Kt s_y (below the Coulomb cap), so sigma_0(y, x) = f_y r_x / V with
  // r_x = +a (the contact lies at +x from sphere 0), and sigma(x, y) = 0: component (a, b) is f_a r_b.
  const double R = 0.8e-3, delta = 3e-6, s_y = 1e-7;
  ParticleStore p;
  p.add(0, Species::grain, R, paper::density_kg_m3, {0, 0, 0});
  p.add(1, Species::grain, R, paper::density_kg_m3, {2 * R - delta, 0, 0});
  Simulation sim(bare_config(), std::move(p));
  sim.setup();
  auto& pl = sim.neighbors().pairs();
  ASSERT_EQ(pl.size(), 1u);
  // Orientation: the stored history is that of the pair's first partner.
  const double sign = sim.particles().id[pl.first[0]] == 0 ? 1.0 : -1.0;
  pl.shear[0] = {0, sign * s_y, 0};
  sim.refresh_forces();
  const double ft = -std::sqrt(delta * R / 2) * paper::k_t() * s_y;
  ASSERT_LT(std::fabs(ft), paper::mu_contact * hertz(R, R, delta)) << "the test needs a sticking contact";
  const std::size_t i0 = sim.particles().id[0] == 0 ? 0 : 1;
  const auto s = measure::particle_stress(sim)[i0];
  const double a = R - delta / 2, V = volume(R);
  EXPECT_NEAR(s(1, 0), ft * a / V, 1e-9 * std::fabs(ft) * a / V);
  EXPECT_NEAR(s(0, 1), 0.0, 1e-12 * std::fabs(ft) * a / V);
  EXPECT_NEAR(s(0, 0), -a * hertz(R, R, delta) / V, 1e-9 * a * hertz(R, R, delta) / V);
}

TEST(Stress, WallContactsEnterUnlessSwitchedOff) {
  // A sphere pressed into the floor by delta and touching the side wall by delta2.
  const double R = 0.8e-3, delta = 2e-6, delta2 = 1e-6, Rc = 5e-3;
  SimulationConfig cfg = bare_config();
  cfg.container.radius = Rc;
  cfg.container.has_floor = true;
  cfg.container.floor_z = 0.0;
  ParticleStore p;
  p.add(0, Species::grain, R, paper::density_kg_m3, {Rc - R + delta2, 0, R - delta});
  const Simulation sim = at_rest(std::move(p), cfg);
  const double f_floor = paper::k_n() * std::sqrt(delta * R) * delta;  // zplane: R_eff = R
  const double r_w = -2 * Rc;
  const double f_side = paper::k_n() * std::sqrt(delta2 * R * r_w / (r_w + R)) * delta2;  // zcylinder, inside
  const double V = volume(R);
  const auto s = measure::particle_stress(sim)[0];
  EXPECT_NEAR(s(2, 2), -(R - delta / 2) * f_floor / V, 1e-9 * R * f_floor / V);
  EXPECT_NEAR(s(0, 0), -(R - delta2 / 2) * f_side / V, 1e-9 * R * f_side / V);
  const auto off = measure::particle_stress(sim, {StressSplit::contact_point, false, false})[0];
  for (double c : off.c) EXPECT_EQ(c, 0.0);
}

TEST(Stress, KineticTermIsOptional) {
  ParticleStore p;
  const double R = 0.8e-3;
  p.add(0, Species::grain, R, paper::density_kg_m3, {0, 0, 0});
  p.v[0] = {0.1, -0.2, 0.05};
  const Simulation sim = at_rest(std::move(p));
  const double m = sim.particles().mass[0], V = volume(R);
  const auto s = measure::particle_stress(sim, {StressSplit::contact_point, true, true})[0];
  const double v[3] = {0.1, -0.2, 0.05};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(s(a, b), -m * v[a] * v[b] / V, 1e-12 * m / V);
  const Tensor3 without = measure::particle_stress(sim)[0];
  for (double c : without.c) EXPECT_EQ(c, 0.0);
}

TEST(Stress, VolumeWeightedSumIsThePairVirialForEverySplit) {
  // Spec T8: sum_i V_i sigma_i = sum_pairs f_ij (x) (x_j - x_i), whatever the contact point.
  Simulation sim = colliding_cluster(6);
  for (int k = 0; k < 3000 && sim.contact_count() <= 100; ++k) sim.step();
  const auto& p = sim.particles();
  const auto& pl = sim.neighbors().pairs();
  std::array<double, 9> want{};
  double scale = 0.0;
  std::size_t touching = 0;
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const Vec3 f = pl.force[k];
    if (norm(f) == 0.0) continue;
    ++touching;
    const Vec3 d = p.x[pl.second[k]] - p.x[pl.first[k]];
    const double fa[3] = {f.x, f.y, f.z}, db[3] = {d.x, d.y, d.z};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) want[3 * a + b] += fa[a] * db[b];
    scale += norm(f) * norm(d);
  }
  ASSERT_GT(touching, 100u);
  for (StressSplit split : {StressSplit::contact_point, StressSplit::radical_plane, StressSplit::lammps}) {
    const auto s = measure::particle_stress(sim, {split, true, false});
    std::array<double, 9> got{};
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int c = 0; c < 9; ++c) got[c] += measure::sphere_volume(p.radius[i]) * s[i].c[c];
    for (int c = 0; c < 9; ++c) EXPECT_NEAR(got[c], want[c], 1e-12 * scale) << measure::split_name(split) << " " << c;
  }
}

}  // namespace
}  // namespace rodpull::test
