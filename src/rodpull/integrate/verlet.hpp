#pragma once
/// \file Velocity Verlet as LAMMPS's fix nve/sphere does it (docs/physics.md §1.9), and the rod's
/// prescribed placement (fix move linear), each written once. The engine's passes call these
/// (their AVX-512 bodies repeat them lane by lane, tested bit for bit against the scalar bodies);
/// only the reference stepper (engine/reference_stepper.cpp) writes them out again, as the
/// independent oracle it is.
#include "rodpull/core/particles.hpp"
#include "rodpull/core/vec3.hpp"

namespace rodpull::integrate {

/// The half-kick factor of a velocity, dt/2m, derived once per time step and particle.
inline double kick_factor(double dt, double mass) { return 0.5 * dt / mass; }
/// The half-kick factor of a spin, dt/2I with I = 2/5 m R^2.
inline double spin_kick_factor(double dt, double mass, double radius) {
  return 0.5 * dt / sphere_inertia(mass, radius);
}
/// A half kick: u + (dt/2m) F (or omega + (dt/2I) T).
inline Vec3 kicked(const Vec3& u, double factor, const Vec3& by) { return u + factor * by; }
/// A drift over dt at velocity v.
inline Vec3 drifted(const Vec3& x, double dt, const Vec3& v) { return x + dt * v; }
/// A kinematic particle at its reference position plus the rod's offset.
inline Vec3 placed(const Vec3& x_ref, const Vec3& offset) { return x_ref + offset; }

}  // namespace rodpull::integrate
