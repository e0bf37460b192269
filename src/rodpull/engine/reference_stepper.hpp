#pragma once
/// \file The whole time step written plainly: every pair by brute force through the scalar
/// contact law (contact/hertz_history.hpp), the walls, gravity, drag and velocity Verlet in
/// LAMMPS's order, one particle after another. No pair list, no threads, no vector lanes, no
/// fused passes: the oracle that Simulation::step is tested against (tests/unit/
/// test_reference_stepper.cpp), as OpenMM keeps its Reference platform. O(N^2) per step, for
/// beds of a few hundred particles.
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "rodpull/core/particles.hpp"
#include "rodpull/engine/simulation.hpp"

namespace rodpull {

class ReferenceStepper {
 public:
  /// The kinematic particles' positions in `particles` are their reference positions (offset 0).
  ReferenceStepper(SimulationConfig config, ParticleStore particles);

  /// The first force evaluation: the history neither accumulated nor projected (LAMMPS setup).
  void setup();
  /// One step: half kick and drift of the grains, the rod placed, forces, half kick.
  void step();
  /// The rod moves at `v` from now on (x = x_ref + base + v (t - t_now), as Simulation).
  void set_kinematic_velocity(const Vec3& v);

  [[nodiscard]] const ParticleStore& particles() const { return p_; }
  [[nodiscard]] std::uint64_t step_count() const { return step_; }
  /// Total contact force on the kinematic particles at the last evaluation [N].
  [[nodiscard]] const Vec3& kinematic_force() const { return kinematic_force_; }

 private:
  [[nodiscard]] Vec3 offset_at(std::uint64_t step) const;
  void place_kinematic();
  void evaluate(bool update_history);

  SimulationConfig cfg_;
  ParticleStore p_;
  std::vector<Vec3> x_ref_;
  /// Tangential history of each touching pair, keyed by the partners' ids (lower first; the law
  /// is the same with the partners swapped, the history negated).
  std::map<std::pair<ParticleId, ParticleId>, Vec3> shear_;
  std::vector<Vec3> shear_side_, shear_floor_;
  Vec3 base_{}, velocity_{};
  std::uint64_t origin_ = 0, step_ = 0;
  Vec3 kinematic_force_{};
};

}  // namespace rodpull
