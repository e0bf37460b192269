#pragma once
/// \file The bed of a run directory: prepared (at a target packing fraction by feedback on the
/// bed itself, or at the scenario's own setting) or relaxed from a deposited LAMMPS bed, into
/// bed.h5 and preparation.json.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/run/packing_calibration.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::run {

/// Prepare the bed into dir (bed.h5, preparation.json); returns preparation.json's content.
/// With a target's calibration `cal`, the bed is prepared at the target by feedback on the bed
/// itself (prepare_bed_at_target): the setting of the bed kept replaces the calibrated one in
/// dir/scenario.toml and *kept (so a resume prepares the same bed), preparation.json gets the
/// calibration and every attempt, and a bed not within the tolerance is still written, then
/// RunError. With `deposited` (a LAMMPS data file's bed), that bed is only relaxed.
nlohmann::json prepare_into(const scenario::Scenario& s, const std::filesystem::path& dir, Simulation* out_sim,
                            const CalibratedScenario* cal = nullptr, Simulation* deposited = nullptr,
                            scenario::Scenario* kept = nullptr);
}  // namespace rodpull::run
