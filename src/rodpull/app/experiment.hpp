#pragma once
/// \file The rod-withdrawal experiment as the CLI runs it: preparation and withdrawal into a
/// run directory (shared/spec/interface.md), with progress, checkpoints, guards and results.
#include <string>
#include <vector>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::app {

/// Resolve a scenario from a file (empty: the embedded default) and --set overrides.
scenario::Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides);

struct RunOptions {
  std::string out;
  bool force = false;
  int threads = 0;  ///< overrides simulation.threads when > 0
};

/// `run`: prepare the bed, then withdraw; everything into opts.out.
void run_experiment(const scenario::Scenario& s, const RunOptions& opts);
/// `prepare`: only the bed (bed.h5 and the preparation record).
void run_prepare(const scenario::Scenario& s, const RunOptions& opts);
/// `pull --bed`: withdrawal from a prepared bed.
void run_pull(const scenario::Scenario& s, const std::string& bed, const RunOptions& opts);
/// `resume DIR`: continue an interrupted run or pull (app/resume.hpp says how).
void resume_run(const std::string& dir, const RunOptions& opts);

}  // namespace rodpull::app
