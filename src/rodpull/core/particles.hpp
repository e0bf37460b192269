#pragma once
/// \file Particle store: structure of arrays, one entry per sphere (grains and rod spheres).
#include <cstdint>
#include <span>
#include <vector>

#include "rodpull/core/vec3.hpp"

namespace rodpull {

/// What a particle is. Closed set: a grain is integrated; a rod sphere is kinematic.
enum class Species : std::uint8_t { grain = 0, rod = 1 };

/// Persistent particle id. Stable across reordering; contact history is keyed by it.
using ParticleId = std::uint32_t;

/// All per-particle state. Index order is an implementation detail (it changes when the
/// neighbour search sorts particles spatially); use `id` to follow a particle.
class ParticleStore {
 public:
  std::vector<ParticleId> id;
  std::vector<Species> species;
  std::vector<std::uint8_t> kinematic;  ///< 1: position prescribed, never integrated
  std::vector<double> radius;           ///< [m]
  std::vector<double> mass;             ///< [kg]
  std::vector<Vec3> x;                  ///< position [m]
  std::vector<Vec3> v;                  ///< velocity [m/s]
  std::vector<Vec3> omega;              ///< angular velocity [rad/s]
  std::vector<Vec3> force;              ///< [N]
  std::vector<Vec3> torque;             ///< [N m]

  [[nodiscard]] std::size_t size() const { return id.size(); }

  /// Append a sphere of the given density; returns its index. `id` must be unique.
  std::size_t add(ParticleId pid, Species s, double radius_m, double density_kg_m3, const Vec3& position,
                  bool is_kinematic = false);

  /// Append with an explicit mass (used when reading states written elsewhere).
  std::size_t add_with_mass(ParticleId pid, Species s, double radius_m, double mass_kg, const Vec3& position,
                            bool is_kinematic = false);

  /// Reorder every array so that new index k holds old index perm[k]; indices not in perm are
  /// dropped.
  void permute(std::span<const std::uint32_t> perm);

  /// Smallest id not yet used.
  [[nodiscard]] ParticleId next_id() const;

  void reserve(std::size_t n);
};

/// Moment of inertia of a solid sphere, 0.4 m R^2 (as LAMMPS fix nve/sphere).
inline double sphere_inertia(double mass, double radius) { return 0.4 * mass * radius * radius; }

}  // namespace rodpull
