#pragma once
/// \file Bed preparation as in the paper and the reference LAMMPS deck (in.settle): the rod is
/// placed first, grains rain gently (drag-limited sedimentation) around it with the temporary
/// friction mu_prep, the bed is optionally tapped (scenario/tapping.hpp), trimmed flat at the fill height, mu is
/// restored, and the bed is relaxed in quenched blocks and finally at the withdrawal time step.
#include <cstdint>
#include <functional>
#include <string>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::scenario {

struct PreparationReport {
  std::size_t grains_created = 0, grains_kept = 0, rod_spheres = 0;
  std::uint64_t sediment_steps = 0, relax_blocks = 0, relax_steps = 0, final_steps = 0;
  std::uint64_t taps = 0, tap_steps = 0;  ///< taps done and their steps (preparation.taps)
  double ke_translational_final = 0.0;    ///< KE_trans / (M g Dg) at the end
  /// Wall time of each phase [s] (preparation.json): sedimentation, taps, relaxation blocks,
  /// final steps at the withdrawal's time step.
  double sediment_s = 0.0, tap_s = 0.0, relax_s = 0.0, final_s = 0.0;
  bool settled = false;  ///< the relaxation criterion was met
};

/// Called now and then with (phase name, steps done in the phase, the simulation).
using PreparationProgress = std::function<void(const char*, std::uint64_t, const Simulation&)>;

/// The rod and the poured grains, before any step.
Simulation initial_state(const Scenario& s, PreparationReport* report);

/// Prepare the bed; the returned simulation is configured for the withdrawal (time step,
/// skin, friction) with the rod at rest.
Simulation prepare_bed(const Scenario& s, PreparationReport* report, const PreparationProgress& progress = {});

/// The phases of prepare_bed, for callers that branch off a deposited bed (the tap calibration
/// taps one bed further and further and finishes copies of it): prepare_bed is deposit_bed,
/// tap_deposited_bed(preparation.taps), trim_bed, relax_bed, and doing the same calls on a copy
/// gives the same bits.
///
/// The rod and the poured grains sedimented with mu_prep until the KE criterion holds, untrimmed.
Simulation deposit_bed(const Scenario& s, PreparationReport* report, const PreparationProgress& progress = {});
/// `taps` more taps (scenario/tapping.hpp) with the preparation.tap_* keys, at preparation.tap_mu.
void tap_deposited_bed(const Scenario& s, Simulation& sim, std::uint64_t taps, PreparationReport* report,
                       const PreparationProgress& progress = {});
/// Remove the grains above the fill height.
void trim_bed(const Scenario& s, Simulation& sim);

/// The relaxation of prepare_bed (quenched blocks at the preparation time step, then the final
/// steps at the withdrawal time step) of a bed already deposited and trimmed, e.g. a LAMMPS data
/// file; `sim` must have been set up. Fills the relaxation fields of `report`.
void relax_bed(const Scenario& s, Simulation& sim, PreparationReport* report, const PreparationProgress& progress = {});

/// Total grain mass [kg].
double grain_mass(const Simulation& sim);

}  // namespace rodpull::scenario
