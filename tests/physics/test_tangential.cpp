// Spec §5 T4 (tangential spring and Coulomb plateau, unloading on reversal) and T10 (rotating
// contact: the history stays tangent and is projected, not rotated).
#include <gtest/gtest.h>

#include <cmath>

#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

struct HeldPair {
  double ri = 0.8e-3, rj = 0.8e-3;
  double delta0 = 2e-6;
  [[nodiscard]] double r() const { return ri + rj - delta0; }
  [[nodiscard]] double r_eff() const { return ri * rj / (ri + rj); }
  [[nodiscard]] double m_eff() const { return 0.5 * sphere_mass(ri); }
};

// Normal along x; the contact point slides along y at speed u (no spin): v_tr = (0, u, 0).
ContactForce drive(const HeldPair& h, Vec3& shear, double u, const ContactParams& p, double dt) {
  const Vec3 del{h.r(), 0.0, 0.0};
  return hertz_history(del, h.r(), h.delta0, h.r_eff(), {0.0, u, 0.0}, {}, h.m_eff(), shear, p, dt, true);
}

TEST(TangentialSpring, LinearLoadingThenCoulombPlateauThenUnloading) {
  const ContactParams p = paper_law();
  const HeldPair h;
  const double dt = paper::time_step();
  const double u = 1e-3;  // m/s
  const double hz = std::sqrt(h.delta0 * h.r_eff());
  const double fn = p.k_n * hz * h.delta0;
  const double cap = p.mu * fn;
  const double s_star = (cap / hz - h.m_eff() * p.gamma_t * u) / p.k_t;
  Vec3 shear{};
  bool reached = false;
  int steps_to_cap = 0;
  double worst_spring = 0.0, worst_cap = 0.0;
  for (int k = 1; k <= 4000; ++k) {
    const ContactForce cf = drive(h, shear, u, p, dt);
    const double ft = -cf.force.y;
    const double t = k * dt;
    const double spring = hz * (p.k_t * u * t + h.m_eff() * p.gamma_t * u);
    if (spring < cap * (1.0 - 1e-9)) {
      ASSERT_FALSE(reached) << "left the plateau at step " << k;
      EXPECT_NEAR(ft, spring, 1e-9 * spring) << "step " << k;
      worst_spring = std::max(worst_spring, std::fabs(ft / spring - 1.0));
    } else {
      if (!reached) steps_to_cap = k;
      reached = true;
      EXPECT_NEAR(ft, cap, 1e-9 * cap) << "step " << k;
      worst_cap = std::max(worst_cap, std::fabs(ft / cap - 1.0));
      EXPECT_NEAR(shear.y, s_star, 1e-9 * s_star) << "history must freeze at s*";
    }
    EXPECT_NEAR(cf.force.x, fn, 1e-12 * fn);  // no normal rate: F_n is the static Hertz force
  }
  ASSERT_TRUE(reached);
  EXPECT_GT(steps_to_cap, 10);
  measured_bound("T4 loading: worst |F_t / (sqrt(delta R)(Kt u t + m gamma_t u)) - 1|", worst_spring, 1e-9);
  measured_bound("T4 plateau: worst |F_t / (mu F_n) - 1|", worst_cap, 1e-9);
  measured("T4 steps to reach the Coulomb cap", steps_to_cap, std::ceil((s_star / u) / dt), "steps");

  // Reversal: the spring unloads along the slope Kt sqrt(delta0 R_eff) from s*.
  const double slope = p.k_t * hz;
  double s = shear.y;
  for (int k = 1; k <= 50; ++k) {
    const ContactForce cf = drive(h, shear, -u, p, dt);
    s -= u * dt;
    const double expected = hz * (p.k_t * s - h.m_eff() * p.gamma_t * u);
    EXPECT_NEAR(-cf.force.y, expected, 1e-9 * cap) << "unloading step " << k;
  }
  EXPECT_NEAR(shear.y, s_star - 50 * u * dt, 1e-12);
  EXPECT_GT(slope, 0.0);
}

TEST(TangentialSpring, DampflagZeroRemovesTheDashpot) {
  ContactParams p = paper_law();
  p.gamma_t = 0.0;
  const HeldPair h;
  Vec3 shear{};
  const ContactForce cf = drive(h, shear, 1e-3, p, paper::time_step());
  const double hz = std::sqrt(h.delta0 * h.r_eff());
  EXPECT_NEAR(-cf.force.y, hz * p.k_t * 1e-3 * paper::time_step(), 1e-15);
}

TEST(TangentialSpring, SetupEvaluationLeavesHistoryUntouched) {
  const ContactParams p = paper_law();
  const HeldPair h;
  Vec3 shear{1e-9, 2e-9, 3e-9};
  const Vec3 before = shear;
  hertz_history({h.r(), 0.0, 0.0}, h.r(), h.delta0, h.r_eff(), {0.0, 1e-3, 0.0}, {}, h.m_eff(), shear, p,
                paper::time_step(), false);
  EXPECT_EQ(shear.x, before.x);
  EXPECT_EQ(shear.y, before.y);
  EXPECT_EQ(shear.z, before.z);
}

TEST(RotatingContact, RigidRotationLeavesOnlyTheOverlapSlip) {
  // A touching pair spinning rigidly about z: v_tr = -delta Omega x n (physics.md T10).
  const double R = 0.8e-3, delta = 1e-6, r = 2 * R - delta, Omega = 50.0;
  const Vec3 w{0.0, 0.0, Omega};
  for (double th : {0.0, 0.7, 2.0}) {
    const Vec3 n{std::cos(th), std::sin(th), 0.0};
    const Vec3 del = r * n;
    const Vec3 vrel = cross(w, del);
    const Vec3 wsum = R * w + R * w;
    const Vec3 vtr = vrel - cross((1.0 / r) * wsum, del);
    const Vec3 expected = -delta * cross(w, n);
    EXPECT_NEAR(vtr.x, expected.x, 1e-12 * delta * Omega);
    EXPECT_NEAR(vtr.y, expected.y, 1e-12 * delta * Omega);
  }
}

TEST(RotatingContact, HistoryStaysTangentAndShrinksByProjection) {
  // The normal turns by Omega dt per step. Spins are set so that the contact-point velocity
  // vanishes exactly; then only the projection acts: |s| shrinks by cos(Omega dt) per step
  // (a rotation, as in the newer LAMMPS styles, would keep it).
  const ContactParams p = paper_law();
  const double R = 0.8e-3, delta = 1e-6, r = 2 * R - delta;
  const double Omega = 5000.0, dt = paper::time_step();
  const Vec3 w{0.0, 0.0, Omega};
  const Vec3 spin = (r / (2.0 * R)) * w;
  Vec3 shear{0.0, 1e-8, 0.0};
  double expected_mag = norm(shear);
  for (int k = 1; k <= 2000; ++k) {
    const double th = Omega * k * dt;
    const Vec3 n{std::cos(th), std::sin(th), 0.0};
    const Vec3 del = r * n;
    const ContactForce cf =
        hertz_history(del, r, delta, 0.5 * R, cross(w, del), 2.0 * R * spin, 0.5 * sphere_mass(R), shear, p, dt, true);
    expected_mag *= std::cos(Omega * dt);
    ASSERT_NEAR(dot(shear, n), 0.0, 1e-20) << "step " << k;
    ASSERT_NEAR(norm(shear), expected_mag, 1e-9 * expected_mag) << "step " << k;
    if (k == 2000) measured("T10 |history| after 2000 projections", norm(shear), expected_mag, "m");
    const Vec3 ft = cf.force - dot(cf.force, n) * n;
    ASSERT_GT(norm(ft), 0.0);
    // The torque arm n x F_t is perpendicular to the normal.
    ASSERT_NEAR(dot(cf.n_cross_ft, n), 0.0, 1e-12 * norm(ft));
  }
  EXPECT_LT(expected_mag, 0.98 * 1e-8);  // the test covers a measurable shrink
}

}  // namespace
}  // namespace rodpull::test
