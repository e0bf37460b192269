#pragma once
/// \file Bed preparation as in the paper and the reference LAMMPS deck (in.settle): the rod is
/// placed first, grains rain gently (drag-limited sedimentation) around it with the temporary
/// friction mu_prep, the bed is trimmed flat at the fill height, mu is restored, and the bed is
/// relaxed in quenched blocks and finally at the withdrawal time step.
#include <cstdint>
#include <functional>
#include <string>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::scenario {

struct PreparationReport {
  std::size_t grains_created = 0, grains_kept = 0, rod_spheres = 0;
  std::uint64_t sediment_steps = 0, relax_blocks = 0, relax_steps = 0, final_steps = 0;
  double ke_translational_final = 0.0;  ///< KE_trans / (M g Dg) at the end
  bool settled = false;                 ///< the relaxation criterion was met
};

/// Called now and then with (phase name, steps done in the phase, the simulation).
using PreparationProgress = std::function<void(const char*, std::uint64_t, const Simulation&)>;

/// The rod and the poured grains, before any step.
Simulation initial_state(const Scenario& s, PreparationReport* report);

/// Prepare the bed; the returned simulation is configured for the withdrawal (time step,
/// skin, friction) with the rod at rest.
Simulation prepare_bed(const Scenario& s, PreparationReport* report, const PreparationProgress& progress = {});

/// The relaxation of prepare_bed (quenched blocks at the preparation time step, then the final
/// steps at the withdrawal time step) of a bed already deposited and trimmed, e.g. a LAMMPS data
/// file; `sim` must have been set up. Fills the relaxation fields of `report`.
void relax_bed(const Scenario& s, Simulation& sim, PreparationReport* report, const PreparationProgress& progress = {});

/// Total grain mass [kg].
double grain_mass(const Simulation& sim);

}  // namespace rodpull::scenario
