#include "rodpull/run/resume.hpp"
#include "rodpull/run/packing_calibration.hpp"

#include <fstream>

#include <fmt/core.h>
#include <omp.h>
#include <nlohmann/json.hpp>

#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/run/lammps_interop.hpp"
#include "rodpull/run/preparation.hpp"
#include "rodpull/run/run_dir.hpp"
#include "rodpull/run/withdrawal_run.hpp"

namespace rodpull::run {
namespace fs = std::filesystem;
using nlohmann::json;

io::WithdrawalCheckpoint checkpoint_of(std::uint64_t start_step, std::uint64_t done, const fs::path& timeseries,
                                       const fs::path& dump) {
  io::WithdrawalCheckpoint c;
  c.start_step = start_step;
  c.done = done;
  c.timeseries_bytes = fs::file_size(timeseries);
  c.dump_bytes = fs::exists(dump) ? fs::file_size(dump) : 0;
  return c;
}

void resume_outputs(const fs::path& timeseries, const fs::path& dump, const io::WithdrawalCheckpoint& c) {
  auto length = [](const fs::path& p) -> std::uintmax_t { return fs::exists(p) ? fs::file_size(p) : 0; };
  if (length(timeseries) < c.timeseries_bytes || length(dump) < c.dump_bytes)
    throw RunError(fmt::format(
        "cannot resume: {} ({} bytes) or {} ({} bytes) is shorter than at the checkpoint "
        "({} and {} bytes); the run directory lost data",
        timeseries.string(), length(timeseries), dump.string(), length(dump), c.timeseries_bytes, c.dump_bytes));
  fs::resize_file(timeseries, c.timeseries_bytes);
  if (fs::exists(dump)) fs::resize_file(dump, c.dump_bytes);
}

namespace {

enum class From { finished, checkpoint, bed, preparation, source_bed };

/// One writer at a time, decided before anything is read: a run still going, or a second
/// resume, is refused with the holder's pid.
void lock_and_clean(const fs::path& dir, const std::string& dir_name) {
  if (fs::exists(dir / "scenario.toml") && fs::exists(dir / "run.json")) {
    io::lock_run_dir(dir_name);
    // Temporaries of a writer killed mid-write (its pid in the name): never renamed into place,
    // so never part of the run; the lock says no writer is left.
    for (const fs::path& d : {dir, dir / "checkpoints", dir / "dumps", dir / "dumps/frames", dir / "dumps/contacts"}) {
      std::error_code ec;
      if (!fs::is_directory(d, ec)) continue;
      for (const auto& e : fs::directory_iterator(d, ec))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) fs::remove(e.path(), ec);
    }
  }
}

/// Where to continue, decided before anything is touched; `ckpt` gets the checkpoint when it is
/// the one.
From where_to_continue(const fs::path& dir, const std::string& dir_name, const json& run, const std::string& command,
                       const scenario::Scenario& s, io::SavedState& ckpt) {
  From from;
  // Decide where to continue before touching anything.
  const fs::path ckpt_path = checkpoint_path(dir);
  if (fs::exists(dir / "timeseries.csv")) {
    from = From::finished;
  } else if (fs::exists(ckpt_path)) {
    from = From::checkpoint;
    ckpt = io::read_state(ckpt_path.string());
    if (!ckpt.withdrawal || !ckpt.exact_pairs)
      throw InputError(
          fmt::format("{}: not a withdrawal checkpoint that resumes exactly (written by an older "
                      "rodpull?)",
                      ckpt_path.string()));
    if (ckpt.scenario_toml != resolved_toml(s))
      throw InputError(fmt::format("{}: differs from the scenario of {}; restore the original scenario.toml",
                                   (dir / "scenario.toml").string(), ckpt_path.string()));
  } else if (fs::exists(dir / "bed.h5")) {
    from = From::bed;
  } else if (command == "run") {
    from = From::preparation;
  } else if (run.contains("bed_source") && fs::exists(run["bed_source"].get<std::string>())) {
    from = From::source_bed;  // a pull killed before it wrote its own bed.h5
  } else {
    throw InputError(
        fmt::format("'{}': the withdrawal had not started and its bed is neither here nor at {}; run "
                    "`rodpull pull --force` again",
                    dir_name, run.value("bed_source", std::string("(not recorded)"))));
  }

  return from;
}

/// Continues the run from `from`.
void continue_from(From from, io::SavedState ckpt, const fs::path& dir, const json& run, const scenario::Scenario& s,
                   RunStart start) {
  switch (from) {
    case From::finished:
      finish_into(s, dir, start);
      break;
    case From::checkpoint: {
      const io::WithdrawalCheckpoint c = *ckpt.withdrawal;
      Simulation sim = io::restore(std::move(ckpt), scenario::withdrawal_config(s));
      pull_into(s, sim, dir, start, &c);
      break;
    }
    case From::bed: {
      Simulation sim = io::restore(io::read_state((dir / "bed.h5").string()), scenario::withdrawal_config(s));
      pull_into(s, sim, dir, start, nullptr);
      break;
    }
    case From::source_bed: {
      start.bed_source = run["bed_source"].get<std::string>();
      Simulation sim = load_bed(s, start.bed_source);
      pull_into(s, sim, dir, start, nullptr);
      break;
    }
    case From::preparation: {
      // A target's bed is found by preparing the bed itself (prepare_bed_at_target), and an
      // interrupted search left scenario.toml at one of its steps: search again. The calibration
      // beds and the beds already prepared are in the cache, so it goes straight to the setting
      // found before, where that one was reached.
      Simulation sim(SimulationConfig{}, ParticleStore{});
      scenario::Scenario kept = s;
      json prep;
      if (s.values.real("preparation.target_phi_core") > 0.0) {
        const CalibratedScenario cal = calibrate_packing(s);
        prep = prepare_into(cal.scenario, dir, &sim, &cal, nullptr, &kept);
      } else {
        prep = prepare_into(s, dir, &sim);
      }
      start.prep_wall_s = prep["wall_s"].get<double>();
      pull_into(kept, sim, dir, start, nullptr);
      break;
    }
  }
}

}  // namespace

void resume_run(const std::string& dir_name, const RunOptions& o) {
  install_signal_handlers();
  const fs::path dir(dir_name);
  lock_and_clean(dir, dir_name);
  if (!fs::exists(dir / "scenario.toml") || !fs::exists(dir / "run.json"))
    throw InputError(fmt::format("'{}': not a run directory (scenario.toml or run.json missing)", dir_name));
  json run = json::parse(std::ifstream(dir / "run.json"), nullptr, false);
  // Complete when run.json says so; a result.json beside a run.json still "running" is a run
  // stopped between its last two writes: it is finished again (the same result.json).
  if (fs::exists(dir / "result.json") && (!run.is_object() || run.value("status", "") != "running"))
    throw InputError(fmt::format("'{}': the run is complete (result.json exists); nothing to resume", dir_name));
  if (!run.is_object() || !run.contains("command") || !run.contains("started"))
    throw InputError(fmt::format("'{}': run.json does not say how the run started (written by an older rodpull?)",
                                 (dir / "run.json").string()));
  const std::string command = run["command"].get<std::string>();
  if (command != "run" && command != "pull")
    throw InputError(
        fmt::format("'{}': a '{}' directory; only run and pull directories can be resumed", dir_name, command));
  const scenario::Scenario s = load_scenario((dir / "scenario.toml").string(), {});
  set_threads(s, o);
  RunStart start{command, run["started"].get<std::string>(), 0.0, run.value("bed_source", std::string())};
  if (fs::exists(dir / "preparation.json")) {
    const json prep = json::parse(std::ifstream(dir / "preparation.json"), nullptr, false);
    if (prep.is_object() && prep.contains("wall_s")) start.prep_wall_s = prep["wall_s"].get<double>();
  }

  // Decide where to continue before touching anything.
  io::SavedState ckpt;
  const From from = where_to_continue(dir, dir_name, run, command, s, ckpt);
  const char* what[] = {"the complete withdrawal (writing the results)", "the last checkpoint",
                        "the prepared bed (the withdrawal had not reached a checkpoint)",
                        "the start (the preparation has no checkpoints and had not finished)",
                        "the pull's bed (the pull had not written its own copy yet)"};
  const std::uint64_t at = from == From::checkpoint ? ckpt.withdrawal->done : 0;
  log::attach((dir / "rodpull.log").string(), omp_get_max_threads());
  log::info(
      fmt::format("resume {}: from {}{}", dir_name, what[static_cast<int>(from)],
                  from == From::checkpoint ? fmt::format(", withdrawal step {} of {}", at, s.withdrawal_steps) : ""));
  if (!run.contains("resumes")) run["resumes"] = json::array();
  run["resumes"].push_back({{"at", io::utc_now()}, {"from", what[static_cast<int>(from)]}, {"withdrawal_step", at}});
  io::write_file_atomic((dir / "run.json").string(), run.dump(2) + "\n");

  continue_from(from, std::move(ckpt), dir, run, s, start);
}

}  // namespace rodpull::run
