#include "rodpull/run/experiment.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <memory>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "rodpull/core/log.hpp"
#include "rodpull/core/stop.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/run/lammps_interop.hpp"
#include "rodpull/run/packing_calibration.hpp"
#include "rodpull/run/preparation.hpp"
#include "rodpull/run/withdrawal_run.hpp"

namespace rodpull::run {
namespace fs = std::filesystem;
using nlohmann::json;
using scenario::Scenario;

namespace {

std::atomic<int>& g_signal = stop_signal();
/// The first signal asks the running phase to stop at its next chunk (a withdrawal checkpoints
/// first); a second one ends the process at once, with exit code 2.
extern "C" void on_signal(int sig) {
  if (g_signal.exchange(sig) != 0) ::_exit(2);
}

}  // namespace

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

namespace {

/// The scenario with its target's calibration, found after the checks that need no work: an
/// existing --out is refused (exit 1) before the calibration, which may take minutes, and the
/// calibration may reject the target before anything is written.
CalibratedScenario calibrated_before_output(const Scenario& given, const RunOptions& o) {
  install_signal_handlers();
  set_threads(given, o);
  io::validate_output_path(o.out);
  if (!o.force && fs::exists(o.out)) io::create_output_dir(o.out, false);
  return calibrate_packing(given);
}

}  // namespace

void run_prepare(const Scenario& given, const RunOptions& o, const std::string& bed) {
  const CalibratedScenario cal = calibrated_before_output(given, o);
  const Scenario& s = cal.scenario;
  std::unique_ptr<Simulation> deposited;
  if (!bed.empty()) deposited = std::make_unique<Simulation>(load_deposited_bed(s, bed));  // before writing
  const RunStart start{"prepare", io::utc_now(), 0.0, {}};
  const fs::path dir = start_run_dir(s, o, start);
  Simulation sim(SimulationConfig{}, ParticleStore{});
  const json prep = prepare_into(s, dir, &sim, &cal, deposited.get());
  json run = provenance(s);
  run.update({{"command", start.command},
              {"status", "complete"},
              {"started", start.started},
              {"finished", io::utc_now()},
              {"wall_s", prep["wall_s"]},
              {"steps", sim.step_count()},
              {"particles", sim.particles().size()},
              {"neighbor_rebuilds", sim.neighbors().rebuild_count()},
              {"peak_rss_bytes", io::peak_rss_bytes()}});
  write_json(dir / "run.json", run);
  log::summary(fmt::format("prepared {} grains: phi_global {:.4f}, phi_core {:.4f}; wrote {}",
                           prep["grains_kept"].get<std::size_t>(), prep["phi_global"].get<double>(),
                           prep["phi_core"].get<double>(), (dir / "bed.h5").string()));
}

void run_experiment(const Scenario& given, const RunOptions& o) {
  const CalibratedScenario cal = calibrated_before_output(given, o);
  const Scenario& s = cal.scenario;
  RunStart start{"run", io::utc_now(), 0.0, {}};
  const fs::path dir = start_run_dir(s, o, start);
  Simulation sim(SimulationConfig{}, ParticleStore{});
  Scenario kept = s;
  const json prep = prepare_into(s, dir, &sim, &cal, nullptr, &kept);
  start.prep_wall_s = prep["wall_s"].get<double>();
  pull_into(kept, sim, dir, start, nullptr);
}

void run_pull(const Scenario& s, const std::string& bed, const RunOptions& o) {
  install_signal_handlers();
  Simulation sim = load_bed(s, bed);  // bed.h5 or a LAMMPS data file; read before creating anything
  const RunStart start{"pull", io::utc_now(), 0.0, fs::absolute(bed).lexically_normal().string()};
  const fs::path dir = start_run_dir(s, o, start);
  pull_into(s, sim, dir, start, nullptr);
}

}  // namespace rodpull::run
