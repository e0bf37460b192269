// `rodpull steady RECORD.csv...`: the paper's steady-force rule (§3.1) and the yield point on
// creep-meter or simulation force records; with --runs it completes a run log into an
// experiment table (the first of the three commands an experimentalist types).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "rodpull/analysis/csv.hpp"
#include "rodpull/analysis/stationarity.hpp"
#include "rodpull/analysis/steady.hpp"
#include "rodpull/app/commands.hpp"
#include "rodpull/core/error.hpp"

namespace rodpull::app {
namespace {

namespace fs = std::filesystem;
using namespace rodpull::analysis;

struct SteadyOptions {
  std::vector<std::string> records;
  RecordColumns columns;
  double window_s = 5.0;
  bool json = false;
  std::string runs;
  std::string out;
  bool force = false;
};

struct Analysed {
  ForceRecord record;
  SteadyForce steady;
  std::optional<YieldPoint> yield;
  double displacement_m = 0;
  DriftTest drift;  ///< stationarity of the steady window
};

Analysed analyse(const std::string& path, const SteadyOptions& o) {
  Analysed a;
  a.record = read_force_record(path, o.columns);
  a.steady = steady_force(a.record, o.window_s);
  a.yield = find_yield(a.record);
  a.displacement_m = steady_displacement(a.record, a.steady);
  const std::size_t first = a.steady.first_index, n = a.record.time_s.size() - first;
  a.drift = drift_test({a.record.time_s.data() + first, n}, {a.record.force_N.data() + first, n});
  return a;
}

nlohmann::json to_json(const std::string& path, const Analysed& a) {
  const SteadyForce& s = a.steady;
  nlohmann::json j = {{"force_mean_N", s.force_mean_N},
                      {"force_std_N", s.force_std_N},
                      {"steady_start_s", s.steady_start_s},
                      {"steady_end_s", s.steady_end_s},
                      {"F_end_N", s.F_end_N},
                      {"sigma_end_N", s.sigma_end_N},
                      {"record", path},
                      {"steady_samples", s.sample_count},
                      {"steady_drift_N_s", a.drift.slope_N_s},
                      {"steady_drift_relative", a.drift.relative_drift},
                      {"steady_relative_change", a.drift.relative_change},
                      {"steady_drift_t", a.drift.t_statistic},
                      {"steady_verdict", a.drift.verdict},
                      {"steady_verdict_basis", a.drift.basis}};
  if (!a.record.displacement_m.empty()) j["displacement_mean_m"] = a.displacement_m;
  if (a.yield) {
    j["yield_time_s"] = a.yield->time_s;
    j["yield_force_N"] = a.yield->force_N;
    j["ramp_rate_N_s"] = a.yield->ramp_rate_N_s;
  }
  return j;
}

void print_text(const std::string& path, const Analysed& a) {
  const SteadyForce& s = a.steady;
  fmt::print(
      "{}:\n  <F> = {:.6g} N ± {:.3g} N (std) over t = {:.6g} .. {:.6g} s ({} samples)\n"
      "  F_end = {:.6g} N, sigma_end = {:.3g} N\n",
      path, s.force_mean_N, s.force_std_N, s.steady_start_s, s.steady_end_s, s.sample_count, s.F_end_N, s.sigma_end_N);
  if (!a.record.displacement_m.empty())
    fmt::print("  mean displacement in the steady window = {:.6g} m\n", a.displacement_m);
  fmt::print("  drift across the window {:.3g} N ({:.2g} of <F>): {} ({})\n", a.drift.drift_N, a.drift.relative_drift,
             a.drift.verdict, a.drift.basis);
  if (a.yield)
    fmt::print("  yield at t = {:.6g} s, F = {:.6g} N; ramp rate R = {:.4g} N/s\n", a.yield->time_s, a.yield->force_N,
               a.yield->ramp_rate_N_s);
}

/// --runs: every row of the run log names a record (column `record`, relative to the log);
/// the log's columns are kept and the steady quantities appended.
void complete_run_log(const SteadyOptions& o) {
  const CsvTable log = read_csv(o.runs);
  const std::size_t c_record = log.require_column("record");
  const std::vector<std::string> added = {"force_N",     "force_std_N",    "steady_start_s", "steady_end_s", "F_end_N",
                                          "sigma_end_N", "displacement_m", "yield_time_s",   "yield_force_N"};
  for (const auto& name : added)
    if (log.column(name) >= 0)
      throw InputError(fmt::format("{}: column '{}' already present; steady --runs adds it", o.runs, name));
  if (!o.out.empty() && fs::exists(o.out) && !o.force)
    throw InputError(fmt::format("--out: '{}' exists; pass --force to overwrite it", o.out));
  std::string text = "# experiment table written by rodpull steady --runs " + o.runs + "\n";
  std::string header;
  for (const auto& h : log.header) header += csv_escape(h) + ",";
  for (std::size_t k = 0; k < added.size(); ++k) header += added[k] + (k + 1 < added.size() ? "," : "\n");
  text += header;
  const fs::path base = fs::path(o.runs).parent_path();
  // The packing fraction the table will give (M/(rho V)) checked here, before any record is
  // analysed: a volume in the wrong unit gave phi = 1.3e5 and surfaced only in `law fit`.
  const int c_mass = log.column("mass_kg"), c_volume = log.column("volume_m3"), c_rho = log.column("density_kg_m3");
  if (c_mass >= 0 && c_volume >= 0)
    for (std::size_t i = 0; i < log.rows.size(); ++i) {
      const double m = log.number(i, static_cast<std::size_t>(c_mass));
      const double v = log.number(i, static_cast<std::size_t>(c_volume));
      const double rho = c_rho >= 0 ? log.number(i, static_cast<std::size_t>(c_rho)) : 2500.0;
      const double phi = m / (rho * v);
      if (!(std::isfinite(phi) && phi > 0.0 && phi < 1.0))
        throw InputError(
            fmt::format("{}: row {}: mass_kg = {} and volume_m3 = {} (density {} kg/m^3) give phi = {:.4g}; "
                        "allowed: a packing fraction in (0, 1) (masses in kg, volumes in m^3)",
                        o.runs, i + 1, m, v, rho, phi));
    }
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const std::string rel = log.rows[i][c_record];
    const std::string path = fs::path(rel).is_absolute() ? rel : (base / rel).string();
    const Analysed a = analyse(path, o);
    std::string line;
    for (const auto& cell : log.rows[i]) line += csv_escape(cell) + ",";
    const auto& s = a.steady;
    line += fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},", s.force_mean_N, s.force_std_N,
                        s.steady_start_s, s.steady_end_s, s.F_end_N, s.sigma_end_N, a.displacement_m);
    line += a.yield ? fmt::format("{:.9g},{:.9g}\n", a.yield->time_s, a.yield->force_N) : "nan,nan\n";
    text += line;
  }
  if (o.out.empty()) {
    fmt::print("{}", text);
    return;
  }
  std::ofstream f(o.out);
  if (!f) throw InputError(fmt::format("--out: cannot write '{}'", o.out));
  f << text;
  if (!f) throw RunError(fmt::format("writing '{}' failed", o.out));
  fmt::print(stderr, "steady: {} runs -> {}\n", log.rows.size(), o.out);
}

void run_steady(const SteadyOptions& o) {
  if (!o.runs.empty()) {
    if (!o.records.empty()) throw InputError("steady: give either RECORD.csv files or --runs, not both");
    complete_run_log(o);
    return;
  }
  if (o.records.empty()) throw InputError("steady: no RECORD.csv given (or pass --runs RUNLOG.csv)");
  if (!o.out.empty()) throw InputError("steady: --out writes the table of --runs; it needs --runs");
  nlohmann::json all = nlohmann::json::array();
  for (const auto& path : o.records) {
    const Analysed a = analyse(path, o);
    if (o.json)
      all.push_back(to_json(path, a));
    else
      print_text(path, a);
  }
  if (o.json) fmt::print("{}\n", (all.size() == 1 ? all[0] : all).dump(2));
}

}  // namespace

void register_steady(CLI::App& app) {
  auto o = std::make_shared<SteadyOptions>();
  auto* cmd = app.add_subcommand("steady", "Steady force <F> of force-time records by the paper's rule (section 3.1)");
  cmd->add_option("records", o->records, "Force record CSV file(s)");
  cmd->add_option("--time-column", o->columns.time, "Time column [s] (default time_s)");
  cmd->add_option("--force-column", o->columns.force, "Force column [N] (default force_N)");
  cmd->add_option("--displacement-column", o->columns.displacement,
                  "Displacement column [m] (default displacement_m if present)");
  cmd->add_option("--window", o->window_s, "Averaging window for F_end and sigma_end [s] (default 5)");
  cmd->add_flag("--json", o->json, "Print JSON (one object; an array for several records)");
  cmd->add_option("--runs", o->runs, "Run log CSV with a 'record' column: write the experiment table");
  cmd->add_option("--out", o->out, "With --runs: the experiment table to write (default stdout)");
  cmd->add_flag("--force", o->force, "Overwrite an existing --out file");
  cmd->callback([o] { run_steady(*o); });
}

}  // namespace rodpull::app
