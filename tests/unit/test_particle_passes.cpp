// The kick-drift pass (engine/particle_passes), both bodies, against the velocity-Verlet update
// written out component by component here: the first half-kick and the drift of a grain, the
// placement of a rod sphere, the rows the pair pass reads, and the largest squared displacement
// since the list's build, to the bit. The range starts and ends off a multiple of the AVX-512
// body's eight lanes, and rod spheres come alone and in runs, so that lanes of both kinds share
// a vector.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <vector>

#include "rodpull/engine/particle_passes.hpp"

namespace rodpull {
namespace {

struct State {
  std::vector<std::uint8_t> kinematic;
  std::vector<double> kick_v, kick_omega, radius, mass;
  std::vector<Vec3> force, torque, x_ref, x_build, x, v, omega;
  std::vector<PackedRow> position_radius, velocity, spin_radius;

  DriftPass pass(bool with_build) {
    DriftPass p;
    p.kinematic = kinematic.data();
    p.kick_v = kick_v.data();
    p.kick_omega = kick_omega.data();
    p.radius = radius.data();
    p.mass = mass.data();
    p.force = force.data();
    p.torque = torque.data();
    p.x_ref = x_ref.data();
    p.x_build = with_build ? x_build.data() : nullptr;
    p.x = x.data();
    p.v = v.data();
    p.omega = omega.data();
    p.position_radius = position_radius.data();
    p.velocity = velocity.data();
    p.spin_radius = spin_radius.data();
    p.rod_offset = {1e-5, -2e-6, 3.7e-4};
    p.rod_velocity = {0.0, 0.0, 9.9e-5};
    p.dt = 2.3e-6;
    return p;
  }
};

State make_state(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto vec = [&](double scale) { return Vec3{scale * u(rng), scale * u(rng), scale * u(rng)}; };
  State s;
  for (std::size_t i = 0; i < n; ++i) {
    // Single rod spheres, and a run of them across a vector's boundary.
    s.kinematic.push_back(i % 11 == 3 || (i >= 60 && i < 75) ? 1 : 0);
    s.radius.push_back(0.8e-3 * (1.0 + 0.1 * u(rng)));
    s.mass.push_back(5e-6 * (1.0 + 0.2 * u(rng)));
    s.kick_v.push_back(1.1e-6 / s.mass.back());
    s.kick_omega.push_back(3.1e-6 / (0.4 * s.mass.back() * s.radius.back() * s.radius.back()));
    s.force.push_back(vec(1e-4));
    s.torque.push_back(vec(1e-8));
    s.x_ref.push_back(vec(1e-2));
    s.x.push_back(vec(1e-2));
    s.x_build.push_back(s.x.back() + vec(1e-5));
    s.v.push_back(vec(1e-2));
    s.omega.push_back(vec(10.0));
  }
  s.position_radius.assign(n, PackedRow{-1.0, -1.0, -1.0, -1.0});
  s.velocity = s.spin_radius = s.position_radius;
  return s;
}

std::uint64_t bits(double d) { return std::bit_cast<std::uint64_t>(d); }

void expect_same(const Vec3& got, const Vec3& want, const char* what, std::size_t i) {
  EXPECT_EQ(bits(got.x), bits(want.x)) << what << ".x of particle " << i;
  EXPECT_EQ(bits(got.y), bits(want.y)) << what << ".y of particle " << i;
  EXPECT_EQ(bits(got.z), bits(want.z)) << what << ".z of particle " << i;
}

void expect_same(const PackedRow& got, const PackedRow& want, const char* what, std::size_t i) {
  expect_same(Vec3{got.a, got.b, got.c}, Vec3{want.a, want.b, want.c}, what, i);
  EXPECT_EQ(bits(got.d), bits(want.d)) << what << ".d of particle " << i;
}

using DriftFn = double (*)(const DriftPass&, std::size_t, std::size_t);

void expect_velocity_verlet(DriftFn drift, bool with_build) {
  constexpr std::size_t n = 203, begin = 5, end = 198;
  State got = make_state(n, 42);
  const State before = got;
  const DriftPass pass = got.pass(with_build);
  const double max_d2 = drift(pass, begin, end);

  double want_max = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i < begin || i >= end) {
      expect_same(got.x[i], before.x[i], "x (outside the range)", i);
      expect_same(got.position_radius[i], before.position_radius[i], "row (outside the range)", i);
      continue;
    }
    const double dt = pass.dt;
    Vec3 x = before.x[i], v = before.v[i], w = before.omega[i];
    if (before.kinematic[i]) {
      x = {before.x_ref[i].x + pass.rod_offset.x, before.x_ref[i].y + pass.rod_offset.y,
           before.x_ref[i].z + pass.rod_offset.z};
      v = pass.rod_velocity;
    } else {
      const double kv = before.kick_v[i], kw = before.kick_omega[i];
      v = {v.x + kv * before.force[i].x, v.y + kv * before.force[i].y, v.z + kv * before.force[i].z};
      x = {x.x + dt * v.x, x.y + dt * v.y, x.z + dt * v.z};
      w = {w.x + kw * before.torque[i].x, w.y + kw * before.torque[i].y, w.z + kw * before.torque[i].z};
    }
    expect_same(got.x[i], x, "x", i);
    expect_same(got.v[i], v, "v", i);
    expect_same(got.omega[i], w, "omega", i);
    const double r = before.radius[i];
    expect_same(got.position_radius[i], PackedRow{x.x, x.y, x.z, r}, "position row", i);
    expect_same(got.velocity[i], PackedRow{v.x, v.y, v.z, before.mass[i]}, "velocity row", i);
    expect_same(got.spin_radius[i], PackedRow{w.x * r, w.y * r, w.z * r, 0.0}, "spin row", i);
    const Vec3 d{x.x - before.x_build[i].x, x.y - before.x_build[i].y, x.z - before.x_build[i].z};
    want_max = std::max(want_max, d.x * d.x + d.y * d.y + d.z * d.z);
  }
  EXPECT_EQ(bits(max_d2), bits(with_build ? want_max : 0.0));
  EXPECT_GT(want_max, 0.0);
}

TEST(DriftPass, IsVelocityVerletToTheBit) { expect_velocity_verlet(drift_particles, true); }
TEST(DriftPass, ScalarBodyIsVelocityVerletToTheBit) { expect_velocity_verlet(drift_particles_scalar, true); }
TEST(DriftPass, WithoutBuildPositionsReportsNoDisplacement) { expect_velocity_verlet(drift_particles, false); }

// The largest displacement is found wherever it lies: in a vector's first or last lane, or in
// the scalar tail after the last whole vector.
TEST(DriftPass, FindsTheLargestDisplacementInAnyLane) {
  for (const std::size_t where : {5u, 12u, 13u, 100u, 196u, 197u}) {
    State s = make_state(203, 7);
    s.x_build[where].x += 1e-3;  // by far the largest
    const DriftPass pass = s.pass(true);
    State t = s;
    const DriftPass scalar = t.pass(true);
    const double got = drift_particles(pass, 5, 198);
    EXPECT_EQ(bits(got), bits(drift_particles_scalar(scalar, 5, 198))) << "at " << where;
    EXPECT_GT(got, 0.9e-6) << "at " << where;
  }
}

}  // namespace
}  // namespace rodpull
