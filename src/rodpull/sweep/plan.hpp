#pragma once
/// \file A sweep file expanded into its runs: a base scenario, fixed overrides and axes (any
/// scenario key with a list of values), every run validated before anything is written.
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rodpull::sweep {

struct Axis {
  std::string key;                  ///< scenario key, "section.key"
  std::vector<std::string> values;  ///< as `--set` would take them
};

struct PlannedRun {
  std::string name;                                ///< run-000, run-001, ... in product order
  std::map<std::string, std::string> axis_values;  ///< axis key -> value
  std::string scenario_toml;                       ///< the run's resolved scenario, every key
  std::string bed;                                 ///< shared bed name (bed-00, ...), empty if unshared
};

struct SharedBed {
  std::string name;
  std::string scenario_toml;  ///< the scenario of its first run (only preparation keys matter)
  std::vector<std::string> runs;
};

struct Plan {
  std::string sweep_file;
  std::string base;                ///< base scenario file, empty: the embedded default
  std::vector<std::string> fixed;  ///< "key=value" applied to every run
  std::vector<Axis> axes;
  int threads_per_run = 1;
  std::vector<PlannedRun> runs;
  std::vector<SharedBed> beds;
};

/// Keys that only steer the withdrawal and its output: runs that differ only in these share
/// one prepared bed. Everything else (seed, grains, container, rod, preparation, time step)
/// changes the bed.
bool is_withdrawal_key(const std::string& key);

/// Read a sweep file; every run's scenario is resolved (so an impossible combination is
/// refused here, naming the run, key, value and range). Throws InputError.
Plan read_plan(const std::string& sweep_file);

/// The manifest written to DIR/sweep.json, and the plan read back from it.
nlohmann::json to_json(const Plan& p);
Plan from_json(const nlohmann::json& j);

}  // namespace rodpull::sweep
