// The vectorised pair pass (engine/pair_forces) gives, pair by pair, the same bits as the scalar
// law hertz_history on which the physics tests and the LAMMPS comparison rest: contacts in
// sticking and sliding (Coulomb-capped) states, a capped contact without history, pairs out of
// contact, and the setup evaluation that neither accumulates nor projects history.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "rodpull/engine/pair_forces.hpp"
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

void expect_same_as_scalar(bool update, PairPassFn evaluate) {
  const Ensemble e = make_ensemble(1000, update ? 7u : 11u);
  const ContactParams law = test::paper_law();
  const double dt = paper::time_step();
  std::vector<Vec3> shear = e.shear, force(e.first.size()), ncf(e.first.size());
  PackedParticles packed;
  packed.resize(e.x.size());
  for (std::size_t i = 0; i < e.x.size(); ++i) packed.set(i, e.x[i], e.radius[i], e.v[i], e.omega[i]);
  const PairPass pass{e.first.data(), e.second.data(), e.m_eff.data(), packed.position_radius.data(),
                      packed.velocity.data(), packed.spin_radius.data(), shear.data(), force.data(),
                      ncf.data(), law, dt};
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
      const ContactForce cf = hertz_history(del, r, radsum - r, e.r_eff[k], e.v[i] - e.v[j], w,
                                            e.m_eff[k], s, law, dt, update);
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
TEST(PairForces, PortableSteppingPassHasTheBitsOfTheScalarLaw) {
  expect_same_as_scalar(true, evaluate_pairs_portable);
}
TEST(PairForces, PortableSetupPassHasTheBitsOfTheScalarLaw) { expect_same_as_scalar(false, evaluate_pairs_portable); }

}  // namespace
}  // namespace rodpull
