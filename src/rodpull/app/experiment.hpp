#pragma once
/// \file The rod-withdrawal experiment as the CLI runs it: preparation and withdrawal into a
/// run directory (docs/outputs.md), with progress, checkpoints, guards and results.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/measure/field_accumulator.hpp"
#include "rodpull/scenario/scenario.hpp"
#include "rodpull/scenario/withdraw.hpp"

namespace rodpull::app {

/// Resolve a scenario from a file (empty: the embedded default) and --set overrides.
scenario::Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides);

struct RunOptions {
  std::string out;
  bool force = false;
  int threads = -1;  ///< overrides simulation.threads when >= 0 (0: all cores, as the key)
};

/// `run`: prepare the bed, then withdraw; everything into opts.out.
void run_experiment(const scenario::Scenario& s, const RunOptions& opts);
/// `prepare`: only the bed (bed.h5 and the preparation record).
/// With `bed` (a LAMMPS data file of a deposited bed): only the relaxation and final steps.
void run_prepare(const scenario::Scenario& s, const RunOptions& opts, const std::string& bed = {});
/// `pull --bed`: withdrawal from a prepared bed (bed.h5, or a LAMMPS data file: see load_bed).
void run_pull(const scenario::Scenario& s, const std::string& bed, const RunOptions& opts);
/// `resume DIR`: continue an interrupted run or pull (app/resume.hpp says how).
void resume_run(const std::string& dir, const RunOptions& opts);

/// Header line of timeseries.csv (with its newline).
std::string timeseries_header();
/// One row of timeseries.csv (with its newline); `force_unit` scales the dimensionless force column.
/// `n_jam` is N_jam of the rod at that sample by the scenario's split [N], `by_split` by each split.
std::string timeseries_row(const scenario::Sample& x, double force_unit, double n_jam,
                           const measure::NJamBySplit& by_split);
/// result.json of the run directory `dir` from its timeseries.csv (the steady-force rule), the
/// bed before the withdrawal and the withdrawal's field averages (also written to dir/fields.h5).
nlohmann::json run_results(const scenario::Scenario& s, const ParticleStore& before, const std::string& dir,
                           const measure::FieldAccumulator& fields);
/// SIGINT and SIGTERM ask the running phase to stop (core/stop.hpp): a withdrawal checkpoints
/// and exits 2, a preparation or calibration exits 2 at its next chunk of steps; a second
/// signal exits 2 at once. Installed by run, pull, prepare and resume.
void install_signal_handlers();

/// The field measurement of the scenario's `measure.*` keys (physics.md §2.2-2.3), for native and
/// imported runs alike. Depths are measured from the free surface of `bed` (the bed before the
/// withdrawal), not from the nominal fill height: P_hydro(z), the maps and the rod's bins.
measure::FieldSetup field_setup(const scenario::Scenario& s, const ParticleStore& bed);

/// The free surface of a bed: H_s of measure::packing_fractions (where phi(z) falls to half its
/// bulk value), or the fill height where that is not found [m].
double measured_surface(const scenario::Scenario& s, const ParticleStore& bed);

}  // namespace rodpull::app
