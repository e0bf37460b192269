#pragma once
/// \file The steps of the experiment that `run`, `pull` and `resume` share (internal to app/).
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "rodpull/app/experiment.hpp"
#include "rodpull/app/packing_calibration.hpp"
#include "rodpull/io/state_h5.hpp"

namespace rodpull::app::steps {

/// How the run directory came about, kept in run.json from the start so that `resume` knows.
struct RunStart {
  std::string command;  ///< "run" or "pull"
  std::string started;  ///< UTC time of the first start
  double prep_wall_s = 0.0;
  /// `pull`: the bed it withdraws from (absolute), so that a pull interrupted before it wrote
  /// its own bed.h5 can be resumed from there.
  std::string bed_source;
};

/// OpenMP threads from the options, else simulation.threads.
void set_threads(const scenario::Scenario& s, const RunOptions& o);
/// The resolved scenario as written to scenario.toml and into every state file.
std::string resolved_toml(const scenario::Scenario& s);
/// run.json of a run that has started but not finished (status "running").
void write_run_started(const scenario::Scenario& s, const std::filesystem::path& dir, const RunStart& start);
/// Prepare the bed into dir (bed.h5, preparation.json); returns preparation.json's content.
/// With a target's calibration `cal`, the bed is prepared at the target by feedback on the bed
/// itself (prepare_bed_at_target): the setting of the bed kept replaces the calibrated one in
/// dir/scenario.toml and *kept (so a resume prepares the same bed), preparation.json gets the
/// calibration and every attempt, and a bed not within the tolerance is still written, then
/// RunError. With `deposited` (a LAMMPS data file's bed), that bed is only relaxed.
nlohmann::json prepare_into(const scenario::Scenario& s, const std::filesystem::path& dir, Simulation* out_sim,
                            const CalibratedScenario* cal = nullptr, Simulation* deposited = nullptr,
                            scenario::Scenario* kept = nullptr);
/// Withdraw from `sim` (fresh, or continuing the checkpoint `from`), then result.json and
/// run.json. A fresh withdrawal first keeps its starting bed as dir/bed.h5 unless it is there.
void pull_into(const scenario::Scenario& s, Simulation& sim, const std::filesystem::path& dir, const RunStart& start,
               const io::WithdrawalCheckpoint* from);
/// result.json and run.json of a withdrawal whose timeseries.csv and final.h5 are complete.
void finish_into(const scenario::Scenario& s, const std::filesystem::path& dir, const RunStart& start);

}  // namespace rodpull::app::steps
