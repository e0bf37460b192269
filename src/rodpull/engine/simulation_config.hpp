#pragma once
/// \file What a Simulation is configured with, and the few words its callers and its force
/// evaluation (fused_forces.hpp) share: how the rod enters m_eff, whether a step stores the
/// pairs' results, and the rod's prescribed motion.
#include <cstddef>
#include <cstdint>

#include "rodpull/contact/hertz_history.hpp"
#include "rodpull/core/vec3.hpp"
#include "rodpull/fluid/gas_drag.hpp"
#include "rodpull/geometry/container.hpp"

namespace rodpull {

/// How a kinematic partner enters the contact's effective mass (physics.md §1.6).
enum class KinematicMass {
  infinite,  ///< m_eff = m_grain (LAMMPS fix freeze on the rod): the default
  own,       ///< m_eff from the rod sphere's own mass (a plain LAMMPS fix move)
};

struct SimulationConfig {
  ContactParams contact;         ///< grain-grain and grain-rod law
  Container container;           ///< walls (grains only)
  Vec3 gravity{0.0, 0.0, -9.8};  ///< acceleration on grains [m/s^2]
  double dt = 0.0;               ///< time step [s]
  double skin = 0.0;             ///< neighbour skin [m]
  bool sort_on_rebuild = true;   ///< reorder particles spatially at each rebuild
  KinematicMass kinematic_mass = KinematicMass::infinite;
  double drag = 0.0;  ///< viscous drag rate on grains, F = -drag m v [1/s] (preparation)
  GasFlow gas;        ///< gas flowing up through the bed, its drag on each grain (off by default)
  /// Beds of at least this many particles have the pair pass form the per-particle pair sums
  /// (PairPass::sums), can skip storing the pairs' results and leave their grains in the next
  /// step (PairResults::skip); smaller ones gather the sums from the stored results, in the same
  /// order, so with the same bits. Every bed by default: with the next step's kick and drift in
  /// the finishing pass, the sums in the pass are faster even where the results are in cache
  /// (measured: bench/ENGINE.md, "Measured choices", pair_sums_from).
  std::size_t pair_sums_from = 0;
};

/// Whether a step stores each pair's force and n x F_t (PairList::force, n_cross_ft). The step
/// itself needs only their sums; the pairs' results are for observers of the state after it
/// (stresses, the rod's normal load, contact counts, checkpoints). Storing them was a seventh of
/// the full bed's step (51,546 particles, 1 thread), so the steps that nobody observes skip it.
///
/// A step that skips them may also leave its grains half-kicked and drifted into the next step
/// (in a bed whose pair pass forms the sums, Simulation::ahead_): until the next step, only the
/// rod's force and motion, the step count and the configuration may be read, the rod's motion
/// and the configuration set (a changed time step then makes step() throw), and particles()
/// throws.
enum class PairResults {
  store,  ///< every pair's results, as observers read them
  skip,   ///< no observer before the next step: the pairs' slots keep stale values
};

/// Prescribed motion of all kinematic particles: x = x_ref + offset, with offset advancing as
/// base + velocity (t - t_origin) (LAMMPS fix move linear, not an accumulated sum).
struct KinematicMotion {
  Vec3 base{};
  Vec3 velocity{};
  std::uint64_t origin_step = 0;
};

}  // namespace rodpull
