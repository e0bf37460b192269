// `rodpull sweep`: a family of runs from one sweep file, run here (several at once), emitted as
// a Slurm job array, or collected into summary.csv.
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <thread>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "rodpull/app/commands.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/sweep/plan.hpp"
#include "rodpull/sweep/runner.hpp"
#include "rodpull/sweep/summary.hpp"

namespace rodpull::app {
namespace fs = std::filesystem;

namespace {

struct SweepArgs {
  std::string file, out, collect, emit;
  sweep::SlurmLimits slurm;
  int jobs = 0, threads = 0;
  bool force = false;
};

sweep::Plan read_manifest(const std::string& dir) {
  const fs::path p = fs::path(dir) / "sweep.json";
  std::ifstream in(p);
  if (!in) throw InputError(fmt::format("{}: not a sweep directory (no sweep.json)", dir));
  try {
    return sweep::from_json(nlohmann::json::parse(in));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: unreadable sweep.json: {}", p.string(), e.what()));
  }
}

/// Creates DIR for this plan, or continues DIR when it holds the very same sweep.
void open_sweep_dir(const sweep::Plan& plan, const SweepArgs& a) {
  const nlohmann::json manifest = sweep::to_json(plan);
  if (fs::exists(a.out)) {
    const fs::path m = fs::path(a.out) / "sweep.json";
    bool same = false;
    if (fs::exists(m)) {
      const sweep::Plan old = read_manifest(a.out);
      same = old.runs.size() == plan.runs.size();
      for (std::size_t i = 0; same && i < plan.runs.size(); ++i)
        same = old.runs[i].name == plan.runs[i].name && old.runs[i].scenario_toml == plan.runs[i].scenario_toml &&
               old.runs[i].bed == plan.runs[i].bed;
    }
    if (same && !a.force) {
      fmt::print(stderr, "sweep: continuing {} (same sweep)\n", a.out);
      return;
    }
    if (!a.force)
      throw InputError(
          fmt::format("--out {}: exists and does not hold this sweep ({}); choose another directory "
                      "or pass --force to keep it as {}.replaced-<time>",
                      a.out, fs::exists(m) ? "its runs differ" : "no sweep.json", a.out));
  }
  io::create_output_dir(a.out, a.force);
  io::write_file_atomic((fs::path(a.out) / "sweep.json").string(), manifest.dump(2) + "\n");
  fs::copy_file(plan.sweep_file, fs::path(a.out) / "sweep.toml");
}

void print_collected(const std::string& dir, const sweep::Collected& c) {
  fmt::print("sweep {}: {} finished, {} incomplete, {} not started -> {}\n", dir, c.finished, c.incomplete,
             c.not_started, (fs::path(dir) / "summary.csv").string());
}

void run(const SweepArgs& a) {
  if (!a.collect.empty()) {
    if (!a.file.empty() || !a.out.empty()) throw InputError("--collect DIR takes no sweep file and no --out");
    const sweep::Plan plan = read_manifest(a.collect);
    print_collected(a.collect, sweep::collect(plan, a.collect));
    return;
  }
  if (a.file.empty()) throw InputError("give a sweep file (or --collect DIR)");
  if (a.out.empty()) throw InputError("--out DIR is required");
  if (!a.emit.empty() && a.emit != "slurm") throw InputError(fmt::format("--emit '{}': allowed: slurm", a.emit));
  // Slurm's own time formats: minutes, M:S, H:M:S, D-H, D-H:M, D-H:M:S.
  if (!std::regex_match(a.slurm.time, std::regex(R"(^(\d+-)?\d+(:\d{1,2}){0,2}$)")))
    throw InputError(
        fmt::format("--time '{}': allowed: a Slurm time limit (minutes, H:MM:SS, D-HH, D-HH:MM:SS)", a.slurm.time));
  const sweep::Plan plan = sweep::read_plan(a.file);  // every run validated before anything is written
  const int threads = a.threads > 0 ? a.threads : plan.threads_per_run;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1, cores / threads);
  open_sweep_dir(plan, a);
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  if (a.emit == "slurm") {
    sweep::write_scenarios(plan, a.out);
    for (const char* sub : {"runs", "beds", "logs"}) fs::create_directories(fs::path(a.out) / sub);
    const std::string script = (fs::path(a.out) / "sweep.slurm").string();
    io::write_file_atomic(script, sweep::slurm_script(plan, a.out, threads, self, a.slurm));
    fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
    fmt::print("sweep: {} runs ({} shared beds) -> {}; submit with: sbatch {}\n", plan.runs.size(), plan.beds.size(),
               script, script);
    return;
  }
  const sweep::RunnerResult r = sweep::run_plan(plan, {a.out, jobs, threads, self});
  print_collected(a.out, sweep::collect(plan, a.out));
  if (r.failed > 0)
    throw RunError(fmt::format("{} of {} runs failed; their logs are in {}/logs; run the same command again to retry",
                               r.failed, plan.runs.size(), a.out));
}

}  // namespace

void register_sweep(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  auto* cmd = app.add_subcommand("sweep", "Run a family of scenarios (axes over any scenario keys); resumable");
  cmd->add_option("sweep", a->file, "Sweep TOML file: [sweep] base, [set] fixed keys, [axes] key = [values]");
  cmd->add_option("--out", a->out, "Sweep directory (rerun the same command to continue it)");
  cmd->add_option("--jobs", a->jobs, "Runs at once (default: cores / threads per run)")->check(CLI::Range(1, 4096));
  cmd->add_option("--threads", a->threads, "OpenMP threads per run (default: sweep.threads_per_run, 1)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--emit", a->emit, "Write a job script instead of running: slurm");
  cmd->add_option("--time", a->slurm.time, "With --emit slurm: each task's time limit (sbatch --time), e.g. 2-00:00:00")
      ->capture_default_str();
  cmd->add_option("--signal-before", a->slurm.signal_before_s,
                  "With --emit slurm: seconds before the limit that the task is told to checkpoint and requeue")
      ->check(CLI::Range(30, 86400))
      ->capture_default_str();
  cmd->add_option("--collect", a->collect, "Only aggregate DIR's finished runs into DIR/summary.csv");
  cmd->add_flag("--force", a->force, "If --out holds something else, keep it as OUT.replaced-<time>");
  cmd->callback([a] { run(*a); });
}

}  // namespace rodpull::app
