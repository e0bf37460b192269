// The per-particle passes (engine/particle_passes), both bodies, against velocity Verlet written
// out component by component here, to the bit. The kick-drift pass: the first half-kick and the
// drift of a grain, the placement of a rod sphere, the rows the pair pass reads, and the largest
// squared displacement since the list's build. The finishing pass: pair sums, wall forces and
// torques, gravity, drag and the second half-kick, and the sums zeroed. The ranges start and
// end off a multiple of the AVX-512 bodies' eight lanes, and rod spheres come alone and in runs,
// so that lanes of both kinds share a vector. The finishing pass that also does the next step's
// kick and drift (FinishPass::ahead): the state in and out through the rows, against the
// finishing pass and the kick-drift pass written out one after the other.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <random>
#include <tuple>
#include <vector>

#include "rodpull/core/particles.hpp"
#include "rodpull/engine/particle_passes.hpp"

namespace rodpull {
namespace {

/// The time step of every pass here.
constexpr double kDt = 2.3e-6;

struct State {
  std::vector<std::uint8_t> kinematic;
  std::vector<double> kick_v, kick_omega, radius, mass;
  std::vector<Vec3> force, torque, x_ref, x_build, x, v, omega;
  std::vector<PackedRow> position_radius, velocity, spin;

  ParticleArrays arrays() {
    return {kinematic.data(), kick_v.data(), kick_omega.data(), radius.data(), mass.data(),
            force.data(),     torque.data(), x.data(),          v.data(),      omega.data()};
  }

  DriftPass pass(bool with_build) {
    DriftPass p;
    static_cast<ParticleArrays&>(p) = arrays();
    p.x_ref = x_ref.data();
    p.x_build = with_build ? x_build.data() : nullptr;
    p.position_radius = position_radius.data();
    p.velocity = velocity.data();
    p.spin = spin.data();
    p.rod_offset = {1e-5, -2e-6, 3.7e-4};
    p.rod_velocity = {0.0, 0.0, 9.9e-5};
    p.dt = kDt;
    return p;
  }
};

/// Uniform numbers in [-1, 1) and vectors of them, from a seed.
struct Random {
  explicit Random(unsigned seed) : rng(seed) {}
  double operator()() { return u(rng); }
  Vec3 vec(double scale) { return {scale * u(rng), scale * u(rng), scale * u(rng)}; }
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> u{-1.0, 1.0};
};

State make_state(std::size_t n, unsigned seed) {
  Random u(seed);
  const auto vec = [&](double scale) { return u.vec(scale); };
  State s;
  for (std::size_t i = 0; i < n; ++i) {
    // Single rod spheres, and a run of them across a vector's boundary.
    s.kinematic.push_back(i % 11 == 3 || (i >= 60 && i < 75) ? 1 : 0);
    s.radius.push_back(0.8e-3 * (1.0 + 0.1 * u()));
    s.mass.push_back(5e-6 * (1.0 + 0.2 * u()));
    // As Simulation::derive_kick_factors, whose values the finishing pass ahead forms itself.
    s.kick_v.push_back(0.5 * kDt / s.mass.back());
    s.kick_omega.push_back(0.5 * kDt / sphere_inertia(s.mass.back(), s.radius.back()));
    s.force.push_back(vec(1e-4));
    s.torque.push_back(vec(1e-8));
    s.x_ref.push_back(vec(1e-2));
    s.x.push_back(vec(1e-2));
    s.x_build.push_back(s.x.back() + vec(1e-5));
    s.v.push_back(vec(1e-2));
    s.omega.push_back(vec(10.0));
  }
  s.position_radius.assign(n, PackedRow{-1.0, -1.0, -1.0, -1.0});
  s.velocity = s.spin = s.position_radius;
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

void expect_velocity_verlet(DriftFn drift, bool with_build, bool prefetch = false) {
  constexpr std::size_t n = 203, begin = 5, end = 198;
  State got = make_state(n, 42);
  const State before = got;
  DriftPass pass = got.pass(with_build);
  pass.prefetch = prefetch;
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
    expect_same(got.spin[i], PackedRow{w.x, w.y, w.z, 0.0}, "spin row", i);
    const Vec3 d{x.x - before.x_build[i].x, x.y - before.x_build[i].y, x.z - before.x_build[i].z};
    want_max = std::max(want_max, d.x * d.x + d.y * d.y + d.z * d.z);
  }
  EXPECT_EQ(bits(max_d2), bits(with_build ? want_max : 0.0));
  EXPECT_GT(want_max, 0.0);
}

TEST(DriftPass, IsVelocityVerletToTheBit) { expect_velocity_verlet(drift_particles, true); }
TEST(DriftPass, ScalarBodyIsVelocityVerletToTheBit) { expect_velocity_verlet(drift_particles_scalar, true); }
TEST(DriftPass, WithoutBuildPositionsReportsNoDisplacement) { expect_velocity_verlet(drift_particles, false); }
// The requests ahead change nothing, and near the range's end they name addresses past the arrays.
TEST(DriftPass, PrefetchingGivesTheSameBits) { expect_velocity_verlet(drift_particles, true, true); }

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

struct Finishing {
  State s;
  std::vector<PairSums> sums;
  std::vector<std::uint32_t> side, floor;
  std::vector<Vec3> side_force, side_ncf, floor_force, floor_ncf, side_kept, floor_kept;

  FinishPass pass(double drag, bool second_kick) {
    FinishPass p;
    static_cast<ParticleArrays&>(p) = s.arrays();
    p.sums.rows = sums.data();
    p.side = {side.data(), side.size(), side_force.data(), side_ncf.data(), side_kept.data()};
    p.floor = {floor.data(), floor.size(), floor_force.data(), floor_ncf.data(), floor_kept.data()};
    p.gravity = {0.0, 0.0, -9.8};
    p.drag = drag;
    p.second_kick = second_kick;
    return p;
  }
};

// Wall candidates are grains (a rod sphere never is), some at both walls, some in runs and some
// alone, before, inside and after the range.
Finishing make_finishing(std::size_t n, unsigned seed) {
  Random u(seed + 1000);
  const auto vec = [&](double scale) { return u.vec(scale); };
  Finishing f;
  f.s = make_state(n, seed);
  f.sums.resize(n);
  for (auto& sum : f.sums) sum = {vec(1e-4), vec(1e-4)};
  for (std::uint32_t i = 0; i < n; ++i) {
    if (f.s.kinematic[i]) continue;
    if (i % 5 == 1 || (i >= 30 && i < 41)) {
      f.side.push_back(i);
      f.side_force.push_back(vec(1e-4));
      f.side_ncf.push_back(vec(1e-5));
    }
    if (i % 13 == 2 || i == 196 || i == 197 || i == 200) {
      f.floor.push_back(i);
      f.floor_force.push_back(vec(1e-4));
      f.floor_ncf.push_back(vec(1e-5));
    }
  }
  f.side_kept.assign(n, Vec3{-7.0, -7.0, -7.0});
  f.floor_kept = f.side_kept;
  return f;
}

using FinishFn = Moved (*)(const FinishPass&, std::size_t, std::size_t);

/// With `ahead`, the pass also kicks and drifts into the next step (FinishPass::ahead), its state
/// in the rows: the arrays' x, v and omega are then packed into the rows first, and their own
/// values differ, so that a pass that read them would be seen.
void expect_finished(FinishFn finish, double drag, bool second_kick, bool ahead = false) {
  constexpr std::size_t n = 203, begin = 5, end = 198;
  Finishing got = make_finishing(n, 11);
  DriftPass drift = got.s.pass(true);  // the rod's placement and dt of State::pass
  if (ahead) {
    for (std::size_t i = 0; i < n; ++i) {
      State& s = got.s;
      s.position_radius[i] = {s.x[i].x, s.x[i].y, s.x[i].z, s.radius[i]};
      s.velocity[i] = {s.v[i].x, s.v[i].y, s.v[i].z, s.mass[i]};
      s.spin[i] = {s.omega[i].x, s.omega[i].y, s.omega[i].z, 0.0};
    }
  }
  const Finishing before = got;
  if (ahead) {
    for (std::size_t i = 0; i < n; ++i) {
      got.s.x[i] = Vec3{1.0, 2.0, 3.0};
      got.s.v[i] = got.s.omega[i] = Vec3{-1.0, -2.0, -3.0};
    }
  }
  const Finishing poisoned = got;
  FinishPass pass = got.pass(drag, second_kick);
  if (ahead) {
    drift = got.s.pass(true);
    pass.ahead = {got.s.position_radius.data(), got.s.velocity.data(), got.s.spin.data(),  got.s.x_build.data(),
                  got.s.x_ref.data(),           drift.rod_offset,      drift.rod_velocity, drift.dt};
  }
  const Moved moved = finish(pass, begin, end);
  Moved want_moved;
  const auto slot_of = [](const std::vector<std::uint32_t>& c, std::size_t i) -> std::ptrdiff_t {
    const auto at = std::find(c.begin(), c.end(), i);
    return at == c.end() ? -1 : at - c.begin();
  };
  int side_hits = 0, floor_hits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 kept_side = got.side_kept[i], kept_floor = got.floor_kept[i];
    if (i < begin || i >= end) {
      expect_same(got.s.force[i], before.s.force[i], "force (outside the range)", i);
      expect_same(got.sums[i].force, before.sums[i].force, "sums (outside the range)", i);
      expect_same(kept_side, before.side_kept[i], "side wall's force (outside the range)", i);
      continue;
    }
    const double r = before.s.radius[i], m = before.s.mass[i];
    const Vec3 sf = before.sums[i].force, st = before.sums[i].n_cross_ft;
    Vec3 f = sf, torque{st.x * -r, st.y * -r, st.z * -r};
    Vec3 v = before.s.v[i], w = before.s.omega[i];
    const bool grain = !before.s.kinematic[i];
    if (grain) {
      for (const auto& [cand, cf, ncf, kept, hits] :
           {std::tuple{&before.side, &before.side_force, &before.side_ncf, kept_side, &side_hits},
            std::tuple{&before.floor, &before.floor_force, &before.floor_ncf, kept_floor, &floor_hits}}) {
        const std::ptrdiff_t slot = slot_of(*cand, i);
        if (slot < 0) continue;
        const Vec3 c = (*cf)[static_cast<std::size_t>(slot)], t = (*ncf)[static_cast<std::size_t>(slot)];
        f = {f.x + c.x, f.y + c.y, f.z + c.z};
        torque = {torque.x - t.x * r, torque.y - t.y * r, torque.z - t.z * r};
        expect_same(kept, c, "a wall's force kept", i);
        ++*hits;
      }
      f = {f.x + 0.0 * m, f.y + 0.0 * m, f.z + -9.8 * m};
      if (drag > 0.0) f = {f.x - v.x * (drag * m), f.y - v.y * (drag * m), f.z - v.z * (drag * m)};
      if (second_kick) {
        const double kv = before.s.kick_v[i], kw = before.s.kick_omega[i];
        v = {v.x + f.x * kv, v.y + f.y * kv, v.z + f.z * kv};
        w = {w.x + torque.x * kw, w.y + torque.y * kw, w.z + torque.z * kw};
      }
    }
    expect_same(got.sums[i].force, Vec3{}, "sums' force (zeroed)", i);
    expect_same(got.sums[i].n_cross_ft, Vec3{}, "sums' n x F_t (zeroed)", i);
    if (!ahead) {
      expect_same(got.s.force[i], f, "force", i);
      expect_same(got.s.torque[i], torque, "torque", i);
      expect_same(got.s.v[i], v, "v", i);
      expect_same(got.s.omega[i], w, "omega", i);
      continue;
    }
    // The next step's first half: the kick-drift pass's operations (expect_velocity_verlet).
    Vec3 x = before.s.x[i];
    if (grain) {
      const double kv = before.s.kick_v[i], kw = before.s.kick_omega[i], dt = drift.dt;
      v = {v.x + kv * f.x, v.y + kv * f.y, v.z + kv * f.z};
      x = {x.x + dt * v.x, x.y + dt * v.y, x.z + dt * v.z};
      w = {w.x + kw * torque.x, w.y + kw * torque.y, w.z + kw * torque.z};
      // A grain's F and T stay in the rows' pass: the arrays keep what they held.
      expect_same(got.s.force[i], before.s.force[i], "force (a grain's, not written)", i);
      expect_same(got.s.torque[i], before.s.torque[i], "torque (a grain's, not written)", i);
    } else {
      const Vec3 ref = before.s.x_ref[i], off = drift.rod_offset;
      x = {ref.x + off.x, ref.y + off.y, ref.z + off.z};
      v = drift.rod_velocity;
      expect_same(got.s.force[i], f, "force (a rod sphere's)", i);
      expect_same(got.s.torque[i], torque, "torque (a rod sphere's)", i);
    }
    expect_same(got.s.x[i], poisoned.s.x[i], "x in the arrays (not written)", i);
    expect_same(got.s.v[i], poisoned.s.v[i], "v in the arrays (not written)", i);
    expect_same(got.s.omega[i], poisoned.s.omega[i], "omega in the arrays (not written)", i);
    expect_same(got.s.position_radius[i], PackedRow{x.x, x.y, x.z, r}, "position row", i);
    expect_same(got.s.velocity[i], PackedRow{v.x, v.y, v.z, m}, "velocity row", i);
    expect_same(got.s.spin[i], PackedRow{w.x, w.y, w.z, 0.0}, "spin row", i);
    const Vec3 d{x.x - before.s.x_build[i].x, x.y - before.s.x_build[i].y, x.z - before.s.x_build[i].z};
    double& want = grain ? want_moved.grains : want_moved.rod;
    want = std::max(want, d.x * d.x + d.y * d.y + d.z * d.z);
  }
  EXPECT_GT(side_hits, 40);
  EXPECT_GT(floor_hits, 10);
  EXPECT_EQ(bits(moved.grains), bits(want_moved.grains));
  EXPECT_EQ(bits(moved.rod), bits(want_moved.rod));
  if (ahead) {
    EXPECT_GT(want_moved.grains, 0.0);
    EXPECT_GT(want_moved.rod, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      if (i >= begin && i < end) continue;
      expect_same(got.s.position_radius[i], before.s.position_radius[i], "position row (outside the range)", i);
      expect_same(got.s.velocity[i], before.s.velocity[i], "velocity row (outside the range)", i);
      expect_same(got.s.spin[i], before.s.spin[i], "spin row (outside the range)", i);
    }
  }
}

TEST(FinishPass, IsTheStepsSecondHalfToTheBit) { expect_finished(finish_particles, 0.0, true); }
TEST(FinishPass, ScalarBodyIsTheStepsSecondHalfToTheBit) { expect_finished(finish_particles_scalar, 0.0, true); }
TEST(FinishPass, WithDragAndWithoutTheSecondKick) {
  expect_finished(finish_particles, 0.7, false);
  expect_finished(finish_particles, 0.7, true);
  expect_finished(finish_particles_scalar, 0.7, true);
}
TEST(FinishPass, AheadIsTheSecondHalfThenTheNextKickAndDrift) {
  expect_finished(finish_particles, 0.0, true, true);
  expect_finished(finish_particles, 0.7, true, true);
}
TEST(FinishPass, ScalarBodyAheadIsTheSecondHalfThenTheNextKickAndDrift) {
  expect_finished(finish_particles_scalar, 0.0, true, true);
  expect_finished(finish_particles_scalar, 0.7, true, true);
}
// The drift of the halos ahead (drift_particles_apart) is the kick-drift pass, its maxima apart.
TEST(DriftPass, ApartGivesTheBitsAndTheMaximaOfEach) {
  State s = make_state(203, 5), t = s, u = s;
  const double both = drift_particles_scalar(t.pass(true), 5, 198);
  const Moved apart = drift_particles_apart(s.pass(true), 5, 198);  // the AVX-512 body where the CPU has it
  const Moved apart_scalar = drift_particles_apart_scalar(u.pass(true), 5, 198);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    for (const State* other : {&t, &u}) {
      expect_same(s.x[i], other->x[i], "x", i);
      expect_same(s.v[i], other->v[i], "v", i);
      expect_same(s.omega[i], other->omega[i], "omega", i);
      expect_same(s.position_radius[i], other->position_radius[i], "position row", i);
      expect_same(s.velocity[i], other->velocity[i], "velocity row", i);
      expect_same(s.spin[i], other->spin[i], "spin row", i);
    }
  }
  // Each maximum formed anew from the drifted positions.
  double grains = 0.0, rod = 0.0;
  for (std::size_t i = 5; i < 198; ++i) {
    const Vec3 d = t.x[i] - t.x_build[i];
    double& m = t.kinematic[i] ? rod : grains;
    m = std::max(m, norm2(d));
  }
  for (const Moved& m : {apart, apart_scalar}) {
    EXPECT_EQ(bits(m.grains), bits(grains));
    EXPECT_EQ(bits(m.rod), bits(rod));
  }
  EXPECT_EQ(bits(std::max(grains, rod)), bits(both));
  EXPECT_GT(grains, 0.0);
  EXPECT_GT(rod, 0.0);
  EXPECT_NE(bits(grains), bits(rod));
}

}  // namespace
}  // namespace rodpull
