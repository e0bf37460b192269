#pragma once
/// \file The withdrawal into a run directory: the loop of steps with its samples, field frames,
/// dumps and checkpoints (what each reads decides which steps keep the pairs' forces), the
/// numerical guard, then result.json and run.json.
#include <filesystem>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/io/state_h5.hpp"
#include "rodpull/run/run_dir.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::run {

/// The withdrawal's checkpoint in a run directory, which `resume` continues from.
inline std::filesystem::path checkpoint_path(const std::filesystem::path& dir) {
  return dir / "checkpoints" / "latest.h5";
}

/// Withdraw from `sim` (fresh, or continuing the checkpoint `from`), then result.json and
/// run.json. A fresh withdrawal first keeps its starting bed as dir/bed.h5 unless it is there.
void pull_into(const scenario::Scenario& s, Simulation& sim, const std::filesystem::path& dir, const RunStart& start,
               const io::WithdrawalCheckpoint* from);
/// result.json and run.json of a withdrawal whose timeseries.csv and final.h5 are complete.
void finish_into(const scenario::Scenario& s, const std::filesystem::path& dir, const RunStart& start);

}  // namespace rodpull::run
