#pragma once
/// \file The rod-withdrawal experiment as the CLI runs it: preparation and withdrawal into a
/// run directory (docs/outputs.md), with progress, checkpoints, guards and results.
#include <string>

#include "rodpull/run/run_dir.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::run {

/// `run`: prepare the bed, then withdraw; everything into opts.out.
void run_experiment(const scenario::Scenario& s, const RunOptions& opts);
/// `prepare`: only the bed (bed.h5 and the preparation record).
/// With `bed` (a LAMMPS data file of a deposited bed): only the relaxation and final steps.
void run_prepare(const scenario::Scenario& s, const RunOptions& opts, const std::string& bed = {});
/// `pull --bed`: withdrawal from a prepared bed (bed.h5, or a LAMMPS data file: see load_bed).
void run_pull(const scenario::Scenario& s, const std::string& bed, const RunOptions& opts);
/// `resume DIR`: continue an interrupted run or pull (run/resume.hpp says how).
void resume_run(const std::string& dir, const RunOptions& opts);

/// SIGINT and SIGTERM ask the running phase to stop (core/stop.hpp): a withdrawal checkpoints
/// and exits 2, a preparation or calibration exits 2 at its next chunk of steps; a second
/// signal exits 2 at once. Installed by run, pull, prepare and resume.
void install_signal_handlers();

}  // namespace rodpull::run
