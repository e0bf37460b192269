#pragma once
/// \file A run directory's life: the options a command gives it, how it started (kept in run.json
/// from the start, so that `resume` knows), the resolved scenario written into it, provenance,
/// and the progress lines of its phases (docs/outputs.md).
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "rodpull/scenario/scenario.hpp"

namespace rodpull::run {

/// Resolve a scenario from a file (empty: the embedded default) and --set overrides.
scenario::Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides);

struct RunOptions {
  std::string out;
  bool force = false;
  int threads = -1;  ///< overrides simulation.threads when >= 0 (0: all cores, as the key)
};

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
/// Version, commit, compiler, threads and seed: the provenance block of run.json.
nlohmann::json provenance(const scenario::Scenario& s);
/// A JSON file written atomically (pretty-printed, with a final newline).
void write_json(const std::filesystem::path& path, const nlohmann::json& j);
/// run.json of a run that has started but not finished (status "running").
void write_run_started(const scenario::Scenario& s, const std::filesystem::path& dir, const RunStart& start);
/// Threads, the output directory (validated input only reaches here), its lock and log,
/// scenario.toml and a run.json that says how the run started.
std::filesystem::path start_run_dir(const scenario::Scenario& s, const RunOptions& o, const RunStart& start);

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Progress of a phase in steps, with its rate and the time left (log::progress: a live line on
/// a terminal, a periodic line in the log).
class Progress {
 public:
  Progress() : t0_(Clock::now()) {}
  void report(const std::string& phase, std::uint64_t done, std::uint64_t total, const std::string& detail);
  void restart() { t0_ = Clock::now(); }

 private:
  Clock::time_point t0_;
};

/// ": name 12.3 s (45 %), ..." of the phases (name, seconds) that took time, in their order, as
/// shares of `total`; empty when none did.
std::string phase_shares(const std::vector<std::pair<std::string, double>>& phases, double total);

}  // namespace rodpull::run
