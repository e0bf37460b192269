#pragma once
/// \file The per-particle passes of a step, each with an AVX-512 body: the kick-drift pass (the
/// first half-kick of velocity Verlet, the drift, the rod placed, the pair pass's packed rows
/// written) and the finishing pass (the pair sums formed in the pair pass, the wall forces,
/// gravity and drag, and the second half-kick).
///
/// Why a second body: the scalar pass assembles every 3-vector from scalars and packs each
/// particle's rows one by one, ~80 instructions a particle, a seventh of a step. The AVX-512
/// body takes eight particles at a time, turns their 3-vectors into one vector per component
/// and back with permutes, and computes each component with the scalar pass's operations in
/// its order; its file is compiled without floating-point contraction, so it gives the scalar
/// pass's bits (tests/unit/test_particle_passes.cpp checks that bit for bit).
#include <cstddef>
#include <cstdint>

#include "rodpull/core/vec3.hpp"
#include "rodpull/engine/pair_forces.hpp"
#include "rodpull/fluid/gas_drag.hpp"
#include "rodpull/integrate/verlet.hpp"

namespace rodpull {

/// The per-particle arrays both passes read or write, indexed by particle.
struct ParticleArrays {
  const std::uint8_t* kinematic = nullptr;  ///< 1: a rod sphere, placed rather than integrated
  const double* kick_v = nullptr;           ///< dt / 2m
  const double* kick_omega = nullptr;       ///< dt / 2I
  const double* radius = nullptr;
  const double* mass = nullptr;
  Vec3* force = nullptr;
  Vec3* torque = nullptr;
  Vec3* x = nullptr;
  Vec3* v = nullptr;
  Vec3* omega = nullptr;
};

/// Inputs and outputs of the kick-drift pass (which only reads force and torque).
struct DriftPass : ParticleArrays {
  const Vec3* x_ref = nullptr;           ///< a rod sphere's position at zero rod offset
  const Vec3* x_build = nullptr;         ///< positions at the list's build; null: no displacement check
  PackedRow* position_radius = nullptr;  ///< PackedParticles' rows, written from the new state
  PackedRow* velocity = nullptr;
  PackedRow* spin = nullptr;
  Vec3 rod_offset, rod_velocity;  ///< where the rod is at the new step, and its velocity
  double dt = 0.0;
  /// Ask for the inputs some particles ahead (the AVX-512 body). In a bed larger than the caches
  /// each of the pass's dozen input streams comes from memory, more streams than the hardware
  /// prefetchers keep ahead of (Simulation asks from kPrefetchFrom particles on, as the pair pass).
  bool prefetch = false;
};

/// Particles [begin, end): a grain gets v += dt/2m F, x += dt v, omega += dt/2I T; a rod sphere
/// x = x_ref + rod_offset, v = rod_velocity. Then the rows (PackedParticles::set). Returns the
/// largest squared displacement from x_build (0 without it). Uses the AVX-512 body where the
/// CPU has it.
double drift_particles(const DriftPass& pass, std::size_t begin, std::size_t end);
/// The same with the scalar body, for tests on AVX-512 machines.
double drift_particles_scalar(const DriftPass& pass, std::size_t begin, std::size_t end);
/// Largest squared displacements since the list's build, of the grains and of the rod spheres
/// apart: a step that finds the rod's motion changed since the last step placed it anew
/// (Simulation, `ahead_`) and needs the grains' alone.
struct Moved {
  double grains = 0.0, rod = 0.0;
};
/// drift_particles with the two maxima apart (AVX-512 body where the CPU has it).
Moved drift_particles_apart(const DriftPass& pass, std::size_t begin, std::size_t end);
/// The same with the scalar body, for tests on AVX-512 machines.
Moved drift_particles_apart_scalar(const DriftPass& pass, std::size_t begin, std::size_t end);

/// One wall's results for its candidates (Simulation's wall pass), and where each candidate's
/// force is kept for observers.
struct WallResults {
  const std::uint32_t* candidates = nullptr;  ///< particle indices, ascending
  std::size_t count = 0;
  const Vec3* force = nullptr;       ///< per candidate
  const Vec3* n_cross_ft = nullptr;  ///< per candidate
  /// Per particle: this wall's force on it, for observers; null in a step nobody observes (its
  /// scattered stores were a twentieth of a 394,100-particle step).
  Vec3* kept = nullptr;
};

/// Inputs and outputs of the finishing pass of a step whose pair pass formed the sums (which
/// does not read x).
struct FinishPass : ParticleArrays {
  /// Read, then zeroed for the next pair pass. The AVX-512 body reads eight consecutive
  /// particles' sums as eight consecutive rows, so [begin, end) must not wrap around a ring.
  SumsRing sums{};
  WallResults side, floor;
  Vec3 gravity;
  double drag = 0.0;
  /// Gas flowing through the bed (fluid/gas_drag.hpp); null: none. Only the scalar body adds it.
  const GasFlow* gas = nullptr;
  bool second_kick = false;  ///< v and omega: the half-step values in, the full step's out
  /// The next step's kick and drift in the same pass, for a step that nobody observes
  /// (Simulation's `ahead_`); rows null: not. Each grain's x, v and omega (at the half step) come
  /// from the rows instead of the arrays; after its second half-kick it is half-kicked and
  /// drifted again with the same F and T, as the next step's kick-drift pass would do, and the
  /// rows get the result; a rod sphere gets its F and T as in the plain pass, then its rows its
  /// placement at the next step (rod_offset, rod_velocity). Only the rod spheres' F and T are
  /// written to the arrays: in a bed larger than the caches, the two passes over every particle
  /// and the arrays they stream were half of a step's traffic to memory. Needs second_kick, and
  /// kick_v and kick_omega as Simulation::derive_kick_factors forms them from dt, the mass and
  /// the radius: the AVX-512 body forms them itself from the rows (one stream fewer each).
  struct Ahead {
    PackedRow* position_radius = nullptr;
    PackedRow* velocity = nullptr;
    PackedRow* spin = nullptr;
    const Vec3* x_build = nullptr;  ///< positions at the list's build; null: no displacement check
    const Vec3* x_ref = nullptr;    ///< a rod sphere's position at zero rod offset
    Vec3 rod_offset, rod_velocity;  ///< the rod at the next step
    double dt = 0.0;
    /// Ask for x_build this many particles ahead (the AVX-512 body; 0: not). Of the pass's
    /// streams only x_build is not read by the pair pass of the same particles just before it
    /// (Simulation's chunks), and in a bed larger than the caches its loads from memory were a
    /// quarter of the pass (394,100 particles): bench/ENGINE.md, "Measured choices".
    std::size_t x_build_ahead = 0;
  } ahead;
};

/// Particle i's F and T (finish_one_particle's sums, walls, gravity and drag): f in with its
/// pair sums, out as F; returns T. v: its half-step velocity, read only for the drag.
template <class AddWalls>
[[gnu::always_inline]] inline Vec3 particle_forces(const FinishPass& p, std::size_t i, Vec3& f, const Vec3& t,
                                                   const Vec3& v, AddWalls&& add_walls) {
  Vec3 torque = -p.radius[i] * t;
  if (!p.kinematic[i]) {
    add_walls(f, torque);
    f += p.mass[i] * p.gravity;
    if (p.drag > 0.0) f -= (p.drag * p.mass[i]) * v;
    if (p.gas != nullptr) f += gas_drag(*p.gas, p.radius[i], v);
  }
  return torque;
}

/// A step's wall result for particle i, if it is the wall's candidate at `slot` (the first
/// candidate at or after i, advanced past i): f += the wall's force, torque -= R n x F_t.
[[gnu::always_inline]] inline void add_wall_result(const WallResults& wall, const double* radius, std::size_t i,
                                                   std::size_t& slot, Vec3& f, Vec3& torque) {
  if (slot < wall.count && wall.candidates[slot] == i) {
    const Vec3& cf = wall.force[slot];
    if (wall.kept != nullptr) wall.kept[i] = cf;
    f += cf;
    torque -= radius[i] * wall.n_cross_ft[slot++];
  }
}

/// Particle i of the finishing pass from its pair sums f and t (n x F_t), in the order whose
/// bits the AVX-512 body reproduces; add_walls(f, torque) adds a grain's wall contacts. Shared
/// with the passes that gather the sums (FusedForces::evaluate).
template <class AddWalls>
[[gnu::always_inline]] inline void finish_one_particle(const FinishPass& p, std::size_t i, Vec3 f, const Vec3& t,
                                                       AddWalls&& add_walls) {
  const Vec3 torque = particle_forces(p, i, f, t, p.v[i], add_walls);
  const bool grain = !p.kinematic[i];
  p.force[i] = f;
  p.torque[i] = torque;
  // The second half-kick of velocity Verlet, in the same pass: the wall forces used the
  // half-step velocity, and nothing later in the step reads v or omega.
  if (p.second_kick && grain) {
    p.v[i] = integrate::kicked(p.v[i], p.kick_v[i], f);
    p.omega[i] = integrate::kicked(p.omega[i], p.kick_omega[i], torque);
  }
}

/// finish_one_particle in a step: the walls are the candidates' results of the step's wall pass,
/// the only grains that can touch a wall between rebuilds. side_slot, floor_slot: each wall's
/// first candidate at or after i, advanced past i.
[[gnu::always_inline]] inline void finish_one_in_step(const FinishPass& p, std::size_t i, const Vec3& f, const Vec3& t,
                                                      std::size_t& side_slot, std::size_t& floor_slot) {
  finish_one_particle(p, i, f, t, [&](Vec3& force, Vec3& torque) {
    add_wall_result(p.side, p.radius, i, side_slot, force, torque);
    add_wall_result(p.floor, p.radius, i, floor_slot, force, torque);
  });
}

/// Particles [begin, end): F = (pair sums) + side wall + floor + m g - drag m v (+ the gas's drag)
/// and
/// T = -R (sums of n x F_t) - R (the walls' n x F_t), in that order, the walls and gravity only
/// on grains; then, with second_kick, a grain's v += dt/2m F and omega += dt/2I T. Uses the
/// AVX-512 body where the CPU has it. With FinishPass::ahead, returns the largest squared
/// displacements from ahead.x_build after the drift (zero without x_build or ahead).
Moved finish_particles(const FinishPass& pass, std::size_t begin, std::size_t end);
/// The same with the scalar body, for tests on AVX-512 machines.
Moved finish_particles_scalar(const FinishPass& pass, std::size_t begin, std::size_t end);

}  // namespace rodpull
