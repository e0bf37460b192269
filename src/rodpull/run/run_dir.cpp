#include "rodpull/run/run_dir.hpp"

#include <fmt/core.h>
#include <omp.h>

#include "rodpull/core/log.hpp"
#include "rodpull/core/version.hpp"
#include "rodpull/io/files.hpp"

namespace rodpull::run {
namespace fs = std::filesystem;
using nlohmann::json;
using scenario::Scenario;

scenario::Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides) {
  if (file.empty()) return scenario::resolve(scenario::parse("", "embedded default", overrides), "embedded default");
  return scenario::resolve(scenario::parse_file(file, overrides), file);
}

void Progress::report(const std::string& phase, std::uint64_t done, std::uint64_t total, const std::string& detail) {
  const double el = seconds_since(t0_);
  const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
  const double eta = rate > 0 && total > done ? static_cast<double>(total - done) / rate : 0.0;
  log::progress(fmt::format("{}: step {}/{} {} | {:.0f} steps/s, ETA {:.0f} s", phase, done, total, detail, rate, eta),
                done >= total);
}

std::string phase_shares(const std::vector<std::pair<std::string, double>>& phases, double total) {
  std::string out;
  for (const auto& [name, t] : phases) {
    if (!(t > 0.0)) continue;
    out += fmt::format("{}{} {:.1f} s ({:.0f} %)", out.empty() ? ": " : ", ", name, t,
                       total > 0 ? 100.0 * t / total : 0.0);
  }
  return out;
}

json provenance(const Scenario& s) {
  return {{"version", version()},
          {"git_commit", git_commit()},
          {"compiler", compiler()},
          {"threads", omp_get_max_threads()},
          {"seed", s.values.integer("simulation.seed")}};
}

void write_json(const fs::path& path, const json& j) { io::write_file_atomic(path.string(), j.dump(2) + "\n"); }

void set_threads(const Scenario& s, const RunOptions& o) {
  // 0 (from --threads or the key): all cores, i.e. OpenMP's own default (OMP_NUM_THREADS if set).
  const int t = o.threads >= 0 ? o.threads : static_cast<int>(s.values.integer("simulation.threads"));
  if (t > 0) omp_set_num_threads(t);
}

std::string resolved_toml(const Scenario& s) { return scenario::render(s.values, true); }

void write_run_started(const Scenario& s, const fs::path& dir, const RunStart& start) {
  json run = provenance(s);
  run.update({{"command", start.command}, {"status", "running"}, {"started", start.started}});
  if (!start.bed_source.empty()) run["bed_source"] = start.bed_source;
  write_json(dir / "run.json", run);
}

fs::path start_run_dir(const Scenario& s, const RunOptions& o, const RunStart& start) {
  set_threads(s, o);
  io::create_output_dir(o.out, o.force);
  io::lock_run_dir(o.out);
  const fs::path dir(o.out);
  log::attach((dir / "rodpull.log").string(), omp_get_max_threads());
  io::write_file_atomic((dir / "scenario.toml").string(), resolved_toml(s));
  write_run_started(s, dir, start);
  return dir;
}

}  // namespace rodpull::run
