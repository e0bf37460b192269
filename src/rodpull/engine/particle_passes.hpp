#pragma once
/// \file The kick-drift pass of a step (the first half-kick of velocity Verlet, the drift, the
/// rod placed, the pair pass's packed rows written), with an AVX-512 body.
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

namespace rodpull {

/// Inputs and outputs of the kick-drift pass, per-particle arrays indexed by particle.
struct DriftPass {
  const std::uint8_t* kinematic = nullptr;  ///< 1: a rod sphere, placed rather than integrated
  const double* kick_v = nullptr;           ///< dt / 2m
  const double* kick_omega = nullptr;       ///< dt / 2I
  const double* radius = nullptr;
  const double* mass = nullptr;
  const Vec3* force = nullptr;
  const Vec3* torque = nullptr;
  const Vec3* x_ref = nullptr;    ///< a rod sphere's position at zero rod offset
  const Vec3* x_build = nullptr;  ///< positions at the list's build; null: no displacement check
  Vec3* x = nullptr;
  Vec3* v = nullptr;
  Vec3* omega = nullptr;
  PackedRow* position_radius = nullptr;  ///< PackedParticles' rows, written from the new state
  PackedRow* velocity = nullptr;
  PackedRow* spin_radius = nullptr;
  Vec3 rod_offset, rod_velocity;  ///< where the rod is at the new step, and its velocity
  double dt = 0.0;
};

/// Particles [begin, end): a grain gets v += dt/2m F, x += dt v, omega += dt/2I T; a rod sphere
/// x = x_ref + rod_offset, v = rod_velocity. Then the rows (PackedParticles::set). Returns the
/// largest squared displacement from x_build (0 without it). Uses the AVX-512 body where the
/// CPU has it.
double drift_particles(const DriftPass& pass, std::size_t begin, std::size_t end);
/// The same with the scalar body, for tests on AVX-512 machines.
double drift_particles_scalar(const DriftPass& pass, std::size_t begin, std::size_t end);

}  // namespace rodpull
