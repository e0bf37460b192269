#pragma once
/// \file Running a sweep on this machine: shared beds first, then the runs, as separate
/// `rodpull` processes, several at once; finished runs are skipped, interrupted ones started
/// again, and nothing already on disk is deleted.
#include <string>

#include "rodpull/sweep/plan.hpp"

namespace rodpull::sweep {

struct RunnerOptions {
  std::string dir;      ///< the sweep directory (exists, holds sweep.json)
  int jobs = 1;         ///< processes at once
  int threads = 1;      ///< OpenMP threads of each process
  std::string rodpull;  ///< the executable to start (default: this one)
};

/// Outcome counts of one pass over the sweep.
struct RunnerResult {
  int finished = 0;  ///< runs with a result (including those found finished)
  int skipped = 0;   ///< of those, found finished before this pass
  int failed = 0;
};

/// Runs everything not yet finished. SIGINT/SIGTERM stop it: the running processes get
/// SIGTERM (they write a checkpoint), and a RunError says how to continue.
RunnerResult run_plan(const Plan& plan, const RunnerOptions& opts);

/// The directory layout, shared by the runner, the Slurm script and the collector.
std::string run_dir(const std::string& dir, const std::string& run);
std::string bed_dir(const std::string& dir, const std::string& bed);
std::string scenario_file(const std::string& dir, const std::string& name);
/// True when the run (or bed) directory holds a complete result.
bool run_finished(const std::string& dir, const std::string& run);
bool bed_finished(const std::string& dir, const std::string& bed);

/// Writes DIR/scenarios/<name>.toml for every run and shared bed (atomically; unchanged files
/// are left alone).
void write_scenarios(const Plan& plan, const std::string& dir);

/// What a Slurm array task is given: its time limit (sbatch --time) and how long before it
/// Slurm sends SIGTERM, so that the run checkpoints (rodpull writes one on a signal) and the
/// task requeues itself to continue.
struct SlurmLimits {
  std::string time = "1-00:00:00";
  int signal_before_s = 300;
};

/// A Slurm job-array script: one array task per run; tasks sharing a bed prepare it once
/// under a file lock. A task that finds its run begun (requeued after the time limit, or the
/// array submitted again) resumes it from its last checkpoint instead of starting over.
std::string slurm_script(const Plan& plan, const std::string& dir, int threads, const std::string& rodpull,
                         const SlurmLimits& limits = {});

}  // namespace rodpull::sweep
