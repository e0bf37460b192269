#pragma once
/// \file What a finished withdrawal's records mean: result.json from timeseries.csv by the
/// paper's steady-force rule, with N_jam, N_direct, their friction coefficients, the drift test of
/// the steady window and the jammed radius (paper §3.1, §3.3-3.4), and the field measurement's
/// set-up, for native and imported runs alike (docs/outputs.md).
#include <filesystem>

#include <nlohmann/json.hpp>

#include "rodpull/core/particles.hpp"
#include "rodpull/measure/field_accumulator.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::run {

/// result.json of the run directory `dir` from its timeseries.csv (the steady-force rule), the
/// bed before the withdrawal and the withdrawal's field averages (also written to dir/fields.h5).
nlohmann::json run_results(const scenario::Scenario& s, const ParticleStore& before, const std::filesystem::path& dir,
                           const measure::FieldAccumulator& fields);
/// The field measurement of the scenario's `measure.*` keys (physics.md §2.2-2.3), for native and
/// imported runs alike. Depths are measured from the free surface of `bed` (the bed before the
/// withdrawal), not from the nominal fill height: P_hydro(z), the maps and the rod's bins.
measure::FieldSetup field_setup(const scenario::Scenario& s, const ParticleStore& bed);

}  // namespace rodpull::run
