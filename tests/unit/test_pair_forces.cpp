// The vectorised pair pass (engine/pair_forces) gives, pair by pair, the same bits as the scalar
// call hertz_history on which the physics tests and the LAMMPS comparison rest: contacts in
// sticking and sliding (Coulomb-capped) states, a capped contact without history, pairs out of
// contact, and the setup evaluation that neither accumulates nor projects history. Both run the
// law's one body (hertz_lane); what this checks is the pass around it: the staging of the rows
// into lanes, the selects of lanes out of contact, the stored and summed results, each
// instruction set's clone (AVX-512, AVX2, baseline).
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <random>
#include <vector>

#include "rodpull/engine/pair_forces.hpp"
#include "rodpull/geometry/container.hpp"
#include "rodpull_test/fixtures.hpp"

namespace rodpull {
namespace {

struct Ensemble {
  std::vector<std::uint32_t> first, second;
  std::vector<double> r_eff, m_eff, radius;
  std::vector<Vec3> x, v, omega, shear;
};

// Pair k joins particles 2k and 2k+1, with overlaps from -20 % to +2 % of the radius sum.
Ensemble make_ensemble(std::size_t npairs, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Ensemble e;
  for (std::size_t k = 0; k < npairs; ++k) {
    const double ri = 0.8e-3 * (1.0 + 0.1 * u(rng)), rj = 0.8e-3 * (1.0 + 0.1 * u(rng));
    const double sum = ri + rj;
    const double gap = k % 7 == 0 ? 0.2 * sum * (0.5 + 0.5 * u(rng)) : -0.01 * sum * (1.0 + u(rng));
    Vec3 n{u(rng), u(rng), u(rng)};
    n = (1.0 / norm(n)) * n;
    const Vec3 xi{u(rng) * 1e-2, u(rng) * 1e-2, u(rng) * 1e-2};
    e.x.push_back(xi);
    e.x.push_back(xi - (sum + gap) * n);
    e.radius.push_back(ri);
    e.radius.push_back(rj);
    // Every sixth pair slides fast: its damping alone can exceed the Coulomb cap.
    const double vs = k % 6 == 0 ? 1.0 : 1e-2;
    for (int s = 0; s < 2; ++s) {
      e.v.push_back({vs * u(rng), vs * u(rng), vs * u(rng)});
      e.omega.push_back({10.0 * u(rng), 10.0 * u(rng), 10.0 * u(rng)});
    }
    e.first.push_back(static_cast<std::uint32_t>(2 * k));
    e.second.push_back(static_cast<std::uint32_t>(2 * k + 1));
    e.r_eff.push_back(ri * rj / sum);
    const double mi = test::sphere_mass(ri), mj = test::sphere_mass(rj);
    e.m_eff.push_back(k % 5 == 0 ? mi : effective_mass(mi, mj, false, false));
    // No history, a small one (sticking) and a large one (the Coulomb cap rescales it).
    const double scale = k % 3 == 0 ? 0.0 : (k % 3 == 1 ? 1e-9 : 1e-5);
    e.shear.push_back({scale * u(rng), scale * u(rng), scale * u(rng)});
  }
  return e;
}

using PairPassFn = void (*)(const PairPass&, std::size_t, std::size_t, bool);

void expect_same_as_scalar(bool update, PairPassFn evaluate, bool prefetch = false) {
  const Ensemble e = make_ensemble(1000, update ? 7u : 11u);
  const ContactParams law = test::paper_law();
  const double dt = paper::time_step();
  std::vector<Vec3> shear = e.shear, force(e.first.size()), ncf(e.first.size());
  PackedParticles packed;
  packed.resize(e.x.size());
  for (std::size_t i = 0; i < e.x.size(); ++i) packed.set(i, e.x[i], e.radius[i], e.v[i], e.omega[i], 1.0);
  const PairPass pass{e.first.data(),
                      e.second.data(),
                      e.m_eff.data(),
                      packed.position_radius.data(),
                      packed.velocity.data(),
                      packed.spin.data(),
                      shear.data(),
                      force.data(),
                      ncf.data(),
                      law,
                      dt,
                      prefetch};
  // Two calls, split off the 64-pair block size and the 8-pair vector, as threads split the list.
  evaluate(pass, 0, 333, update);
  evaluate(pass, 333, e.first.size(), update);

  int touching = 0, capped = 0, capped_without_history = 0;
  for (std::size_t k = 0; k < e.first.size(); ++k) {
    const std::uint32_t i = e.first[k], j = e.second[k];
    Vec3 s = e.shear[k];
    Vec3 f{}, t{};
    const Vec3 del = e.x[i] - e.x[j];
    const double r = norm(del), radsum = e.radius[i] + e.radius[j];
    if (norm2(del) < radsum * radsum) {
      ++touching;
      const Vec3 w = e.radius[i] * e.omega[i] + e.radius[j] * e.omega[j];
      const ContactForce cf =
          hertz_history(del, r, radsum - r, e.r_eff[k], e.v[i] - e.v[j], w, e.m_eff[k], s, law, dt, update);
      f = cf.force;
      t = cf.n_cross_ft;
      const double fn = std::fabs(dot(cf.force, del)) / r;
      const double ft = norm(cf.force - (dot(cf.force, del) / (r * r)) * del);
      if (ft >= law.mu * fn * (1.0 - 1e-9) && ft > 0.0) ++capped;
      if (norm(e.shear[k]) == 0.0 && !update && ft == 0.0) ++capped_without_history;
    } else {
      s = {};
    }
    for (int c = 0; c < 3; ++c) {
      const auto get = [c](const Vec3& a) { return c == 0 ? a.x : (c == 1 ? a.y : a.z); };
      ASSERT_EQ(get(force[k]), get(f)) << "pair " << k << " force component " << c;
      ASSERT_EQ(get(ncf[k]), get(t)) << "pair " << k << " n x Ft component " << c;
      ASSERT_EQ(get(shear[k]), get(s)) << "pair " << k << " history component " << c;
    }
  }
  // The ensemble exercises every branch of the scalar law.
  EXPECT_GT(touching, 500);
  EXPECT_LT(touching, 1000);
  EXPECT_GT(capped, 50);
  if (!update) {
    EXPECT_GT(capped_without_history, 10);
  }
}

// evaluate_pairs takes the AVX-512 body where the CPU has one; the portable body is what every
// other CPU runs.
TEST(PairForces, SteppingPassHasTheBitsOfTheScalarLaw) { expect_same_as_scalar(true, evaluate_pairs); }
TEST(PairForces, SetupPassHasTheBitsOfTheScalarLaw) { expect_same_as_scalar(false, evaluate_pairs); }
TEST(PairForces, PortableSteppingPassHasTheBitsOfTheScalarLaw) { expect_same_as_scalar(true, evaluate_pairs_portable); }
TEST(PairForces, PortableSetupPassHasTheBitsOfTheScalarLaw) { expect_same_as_scalar(false, evaluate_pairs_portable); }
// The per-particle sums the pass forms (PairPass::sums) are those of a gather over the stored
// results (second-partner pairs, then first-partner pairs, each in pair order), bit for bit; a
// pass that does not store the results stores only those of the pairs with a partner outside
// the sums' window, and leaves the others as they were.
void expect_sums_of_the_gather(PairPassFn evaluate) {
  // A jittered lattice of grains in near contact: each has partners on both sides.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr int kSide = 8;
  const double spacing = 1.5e-3;
  std::vector<Vec3> x, v, omega;
  std::vector<double> radius;
  for (int iz = 0; iz < kSide; ++iz)
    for (int iy = 0; iy < kSide; ++iy)
      for (int ix = 0; ix < kSide; ++ix) {
        x.push_back({spacing * ix + 1e-4 * u(rng), spacing * iy + 1e-4 * u(rng), spacing * iz + 1e-4 * u(rng)});
        radius.push_back(0.8e-3 * (1.0 + 0.05 * u(rng)));
        v.push_back({1e-2 * u(rng), 1e-2 * u(rng), 1e-2 * u(rng)});
        omega.push_back({10.0 * u(rng), 10.0 * u(rng), 10.0 * u(rng)});
      }
  const std::size_t n = x.size();
  std::vector<std::uint32_t> first, second;
  std::vector<double> m_eff;
  std::vector<Vec3> shear0;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j)
      if (norm(x[i] - x[j]) < radius[i] + radius[j] + 0.3e-3) {
        first.push_back(i);
        second.push_back(j);
        m_eff.push_back(effective_mass(test::sphere_mass(radius[i]), test::sphere_mass(radius[j]), false, false));
        shear0.push_back({1e-7 * u(rng), 1e-7 * u(rng), 1e-7 * u(rng)});
      }
  const std::size_t npairs = first.size();
  PackedParticles packed;
  packed.resize(n);
  for (std::size_t i = 0; i < n; ++i) packed.set(i, x[i], radius[i], v[i], omega[i], 1.0);
  const auto run = [&](std::vector<Vec3>& shear, std::vector<Vec3>& force, std::vector<Vec3>& ncf, PairSums* sums,
                       std::size_t lo, std::size_t hi) {
    PairPass pass{first.data(),
                  second.data(),
                  m_eff.data(),
                  packed.position_radius.data(),
                  packed.velocity.data(),
                  packed.spin.data(),
                  shear.data(),
                  force.data(),
                  ncf.data(),
                  test::paper_law(),
                  paper::time_step(),
                  false};
    pass.sums.rows = sums;
    pass.sum_lo = lo;
    pass.sum_hi = hi;
    pass.store_results = false;
    // Split off the block size, as threads split the list.
    evaluate(pass, 0, 333, true);
    evaluate(pass, 333, npairs, true);
  };
  std::vector<Vec3> shear_ref = shear0, force_ref(npairs), ncf_ref(npairs);
  run(shear_ref, force_ref, ncf_ref, nullptr, 0, 0);
  const Vec3 stale{12345.0, -1.0, 0.5};
  std::vector<Vec3> shear = shear0, force(npairs, stale), ncf(npairs, stale);
  std::vector<PairSums> sums(n);
  const std::size_t lo = 37, hi = 470;
  run(shear, force, ncf, sums.data(), lo, hi);

  std::size_t touching = 0, stored = 0;
  for (std::size_t k = 0; k < npairs; ++k) {
    touching += force_ref[k].x != 0.0;
    ASSERT_EQ(shear[k].x, shear_ref[k].x);
    ASSERT_EQ(shear[k].z, shear_ref[k].z);
    const bool kept = first[k] < lo || second[k] >= hi;
    stored += kept;
    const Vec3 f = kept ? force_ref[k] : stale, t = kept ? ncf_ref[k] : stale;
    ASSERT_EQ(force[k].x, f.x) << "pair " << k;
    ASSERT_EQ(force[k].y, f.y) << "pair " << k;
    ASSERT_EQ(ncf[k].z, t.z) << "pair " << k;
  }
  EXPECT_GT(touching, 600u);
  EXPECT_GT(stored, 100u);
  EXPECT_LT(stored, npairs / 2);
  int several = 0;
  for (std::uint32_t p = 0; p < n; ++p) {
    Vec3 f{}, t{};
    int partners = 0;
    for (std::size_t k = 0; k < npairs; ++k)
      if (second[k] == p) {
        f -= force_ref[k];
        t += ncf_ref[k];
        ++partners;
      }
    for (std::size_t k = 0; k < npairs; ++k)
      if (first[k] == p) {
        f += force_ref[k];
        t += ncf_ref[k];
        ++partners;
      }
    if (p < lo || p >= hi) f = t = {};
    several += partners >= 4;
    for (const auto& [got, want] : {std::pair{sums[p].force, f}, {sums[p].n_cross_ft, t}}) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(got.x), std::bit_cast<std::uint64_t>(want.x)) << "particle " << p;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(got.y), std::bit_cast<std::uint64_t>(want.y)) << "particle " << p;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(got.z), std::bit_cast<std::uint64_t>(want.z)) << "particle " << p;
    }
  }
  EXPECT_GT(several, 300);
}

TEST(PairForces, PassSumsAreTheGathersSums) { expect_sums_of_the_gather(evaluate_pairs); }
TEST(PairForces, PortablePassSumsAreTheGathersSums) { expect_sums_of_the_gather(evaluate_pairs_portable); }

// A large bed's pass asks for the rows ahead; the requests must change nothing.
TEST(PairForces, PrefetchingPassHasTheBitsOfTheScalarLaw) {
  expect_same_as_scalar(true, evaluate_pairs, true);
  expect_same_as_scalar(true, evaluate_pairs_portable, true);
}

// The wall pass against the scalar wall_force of cylinder_contact and floor_contact: grains
// pressed on the wall (sticking and sliding), just off it, outside the cylinder or below the
// floor, on the axis, and exactly at the wall (r = 0, no contact).
void expect_walls_as_scalar(WallKind wall, bool update) {
  std::mt19937_64 rng(wall == WallKind::cylinder ? 3u : 5u);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double cyl_radius = 25.5e-3, floor_z = 1.0e-3;
  const double where = wall == WallKind::cylinder ? cyl_radius : floor_z;
  const std::size_t n = 700;
  std::vector<Vec3> x(n), v(n), omega(n), shear(n);
  std::vector<double> radius(n), mass(n);
  std::vector<std::uint32_t> index;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = 0.8e-3 * (1.0 + 0.1 * u(rng));
    radius[i] = r;
    mass[i] = test::sphere_mass(r);
    // Gap to the wall from 0.6 R to 1.4 R, a few outside, one on the axis, one at the wall.
    double gap = r * (1.0 + 0.4 * u(rng));
    if (i % 50 == 3) gap = -0.5 * r * (1.0 + u(rng));
    if (i == 10) gap = 0.0;
    if (i == 11) gap = r;
    const double phi = 3.14159 * u(rng);
    if (wall == WallKind::cylinder) {
      const double rho = i == 12 ? 0.0 : cyl_radius - gap;
      x[i] = {rho * std::cos(phi), rho * std::sin(phi), 0.01 * u(rng)};
    } else {
      x[i] = {0.01 * u(rng), 0.01 * u(rng), floor_z + gap};
    }
    const double vs = i % 6 == 0 ? 1.0 : 1e-2;
    v[i] = {vs * u(rng), vs * u(rng), vs * u(rng)};
    omega[i] = {10.0 * u(rng), 10.0 * u(rng), 10.0 * u(rng)};
    const double scale = i % 3 == 0 ? 0.0 : (i % 3 == 1 ? 1e-9 : 1e-5);
    shear[i] = {scale * u(rng), scale * u(rng), scale * u(rng)};
    // Every particle but every seventh is a candidate, in ascending order as the engine's lists.
    if (i % 7 != 0) index.push_back(static_cast<std::uint32_t>(i));
  }
  const ContactParams law = test::paper_law();
  const double dt = paper::time_step();
  // The pass keeps each candidate's history in the candidates' order.
  std::vector<Vec3> shear_out(index.size()), force(index.size()), ncf(index.size());
  for (std::size_t c = 0; c < index.size(); ++c) shear_out[c] = shear[index[c]];
  PackedParticles packed;
  packed.resize(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) packed.set(i, x[i], radius[i], v[i], omega[i], mass[i]);
  const WallPass pass{index.data(),
                      packed.position_radius.data(),
                      packed.velocity.data(),
                      packed.spin.data(),
                      shear_out.data(),
                      force.data(),
                      ncf.data(),
                      law,
                      dt};
  evaluate_walls(pass, wall, where, 0, 101, update);
  evaluate_walls(pass, wall, where, 101, index.size(), update);

  int touching = 0, capped = 0;
  for (std::size_t c = 0; c < index.size(); ++c) {
    const std::uint32_t i = index[c];
    const WallContact geo = wall == WallKind::cylinder ? cylinder_contact(x[i], radius[i], cyl_radius)
                                                       : floor_contact(x[i], radius[i], floor_z);
    Vec3 s = shear[i];
    const ContactForce cf = wall_force(geo, radius[i], mass[i], v[i], omega[i], s, law, dt, update);
    if (geo.touching && geo.r != 0.0) {
      ++touching;
      const double fn = std::fabs(dot(cf.force, geo.del)) / geo.r;
      const double ft = norm(cf.force - (dot(cf.force, geo.del) / (geo.r * geo.r)) * geo.del);
      if (ft >= law.mu * fn * (1.0 - 1e-9) && ft > 0.0) ++capped;
    }
    const auto bits = [](const Vec3& a) {
      return std::array<std::uint64_t, 3>{std::bit_cast<std::uint64_t>(a.x), std::bit_cast<std::uint64_t>(a.y),
                                          std::bit_cast<std::uint64_t>(a.z)};
    };
    ASSERT_EQ(bits(force[c]), bits(cf.force)) << "candidate " << c << " (particle " << i << ") force";
    ASSERT_EQ(bits(ncf[c]), bits(cf.n_cross_ft)) << "candidate " << c << " n x Ft";
    ASSERT_EQ(bits(shear_out[c]), bits(s)) << "candidate " << c << " history";
  }
  EXPECT_GT(touching, 250);
  EXPECT_LT(touching, static_cast<int>(index.size()) - 100);
  // Sliding contacts: a setup pass (no history update) slides only where the damping alone
  // exceeds the cap.
  EXPECT_GT(capped, update ? 20 : 2);
}

TEST(WallForces, CylinderSteppingPassHasTheBitsOfTheScalarLaw) { expect_walls_as_scalar(WallKind::cylinder, true); }
TEST(WallForces, CylinderSetupPassHasTheBitsOfTheScalarLaw) { expect_walls_as_scalar(WallKind::cylinder, false); }
TEST(WallForces, FloorSteppingPassHasTheBitsOfTheScalarLaw) { expect_walls_as_scalar(WallKind::floor, true); }
TEST(WallForces, FloorSetupPassHasTheBitsOfTheScalarLaw) { expect_walls_as_scalar(WallKind::floor, false); }

}  // namespace
}  // namespace rodpull
