// Spec §5 T9: pair forces are antisymmetric, so a free cluster conserves linear momentum to
// rounding; total angular momentum (orbital + 0.4 m R^2 omega) is not exactly conserved, and
// its change is bounded by the torque residual -delta n x F_t of each contact (physics.md §1.5).
#include <gtest/gtest.h>

#include <cmath>

#include "rodpull_test/fixtures.hpp"

namespace rodpull::test {
namespace {

Vec3 momentum(const Simulation& s) {
  Vec3 P{};
  const auto& p = s.particles();
  for (std::size_t i = 0; i < p.size(); ++i) P += p.mass[i] * p.v[i];
  return P;
}

Vec3 angular_momentum(const Simulation& s) {
  Vec3 L{};
  const auto& p = s.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    L += p.mass[i] * cross(p.x[i], p.v[i]) + sphere_inertia(p.mass[i], p.radius[i]) * p.omega[i];
  return L;
}

// Sum over touching pairs of |delta n x F_t|: the rate at which angular momentum may leak.
double torque_residual(const Simulation& s) {
  const auto& pl = s.neighbors().pairs();
  const auto& p = s.particles();
  double total = 0.0;
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const std::uint32_t i = pl.first[k], j = pl.second[k];
    const Vec3 del = p.x[i] - p.x[j];
    const double r = norm(del);
    const double delta = p.radius[i] + p.radius[j] - r;
    if (delta <= 0.0) continue;
    total += delta * norm(pl.n_cross_ft[k]);
  }
  return total;
}

TEST(Conservation, LinearMomentumExactAngularWithinContactResidual) {
  Simulation sim = colliding_cluster(5);
  const Vec3 P0 = momentum(sim);
  const Vec3 L0 = angular_momentum(sim);
  double p_scale = 0.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    p_scale += sim.particles().mass[i] * norm(sim.particles().v[i]);
  double leak_bound = 0.0, max_contacts = 0.0;
  for (int s = 0; s < 3000; ++s) {
    // Half-kick/force staggering: bound with the residual at both ends of the step.
    const double before = torque_residual(sim);
    sim.step();
    leak_bound += 0.5 * (before + torque_residual(sim)) * sim.config().dt;
    max_contacts = std::max(max_contacts, static_cast<double>(sim.contact_count()));
  }
  ASSERT_GT(max_contacts, 50.0) << "the cluster must collide";
  const Vec3 dP = momentum(sim) - P0;
  EXPECT_LT(norm(dP), 1e-12 * p_scale);
  measured_bound("T9 |dP| / sum m|v|", norm(dP) / p_scale, 1e-12);
  const Vec3 dL = angular_momentum(sim) - L0;
  EXPECT_GT(leak_bound, 0.0);
  EXPECT_LT(norm(dL), 1.05 * leak_bound + 1e-25);
  measured_bound("T9 |dL| / contact torque-residual bound", norm(dL) / leak_bound, 1.05);
}

// The half-kicks divide by each particle's mass through factors derived once (Simulation's
// kick factors); masses edited between steps must reach them, or the pair forces' equal and
// opposite impulses would no longer cancel in the momentum.
TEST(Conservation, MassesEditedBetweenStepsReachTheKicks) {
  Simulation sim = colliding_cluster(5);
  sim.run(200);
  for (std::size_t i = 0; i < sim.particles().size(); i += 2) sim.particles().mass[i] *= 3.0;
  const Vec3 P0 = momentum(sim);
  double p_scale = 0.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    p_scale += sim.particles().mass[i] * norm(sim.particles().v[i]);
  double max_contacts = 0.0;
  for (int s = 0; s < 2000; ++s) {
    sim.step();
    max_contacts = std::max(max_contacts, static_cast<double>(sim.contact_count()));
  }
  ASSERT_GT(max_contacts, 50.0) << "the cluster must collide after the edit";
  EXPECT_LT(norm(momentum(sim) - P0), 1e-12 * p_scale);
}

}  // namespace
}  // namespace rodpull::test
