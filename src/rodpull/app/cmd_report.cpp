// `rodpull report INPUT... [--out DIR]`: the paper's Fig. 4a/4b and Fig. 8a/8b for an experiment
// table or run directories. The C++ side derives every number (DIR/analysis.csv, curves.csv,
// fit.json); python/report_experiment.py only draws them. A single run directory gets the
// run report instead (Fig. 3 analogue, Fig. 7a/7b, the pressure map), drawn by
// python/report_run.py from the run's own timeseries.csv, result.json and fields.h5.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <fmt/core.h>

#include "rodpull/analysis/csv.hpp"
#include "rodpull/analysis/law.hpp"
#include "rodpull/app/analysis_options.hpp"
#include "rodpull/app/commands.hpp"
#include "rodpull/app/law_fit_inputs.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/sweep/plan.hpp"
#include "rodpull/sweep/summary.hpp"

#include <nlohmann/json.hpp>

namespace rodpull::app {
namespace {

namespace fs = std::filesystem;
using namespace rodpull::analysis;

struct ReportOptions {
  LawFitInputs fit;
  std::string out;
  bool force = false;
};

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.9g}", v) : "nan"; }

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw RunError(fmt::format("writing '{}' failed", path.string()));
}

/// Eq. (8) at the row's own φ, or NaN at and above the fitted φc.
double law_or_nan(double phi, double dg, double d, double h, const LawParameters& law, const Material& m) {
  return phi < law.phi_c ? law_force(phi, dg, d, h, law, m) : std::nan("");
}

std::string analysis_csv(const FittedTable& t, const LawFitInputs& in) {
  const auto& law = t.fit.law;
  std::string s =
      "source,label,phi,grain_diameter_m,rod_diameter_m,size_ratio,depth_m,measured_depth_m,"
      "density_kg_m3,force_N,N_hydro_N,mu_hydro,A_Pa,n,n_h0,n_fit,n_scaled,force_law_N\n";
  for (const auto& d : t.rows) {
    const auto& r = d.row;
    Material m = in.material;
    m.density_kg_m3 = r.density_kg_m3;
    const double n_fit = in.initial_depth ? d.n_h0 : d.n;
    const double h = in.initial_depth ? r.depth_m : r.measured_depth_m;
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_escape(r.source),
                     csv_escape(r.label), num(r.phi), num(r.grain_diameter_m), num(r.rod_diameter_m), num(d.size_ratio),
                     num(r.depth_m), num(r.measured_depth_m), num(r.density_kg_m3), num(r.force_N), num(d.N_hydro_N),
                     num(d.mu_hydro), num(d.A_Pa), num(d.n), num(d.n_h0), num(n_fit),
                     num(n_fit * std::pow(d.size_ratio, law.alpha)),
                     num(law_or_nan(r.phi, r.grain_diameter_m, r.rod_diameter_m, h, law, m)));
  }
  return s;
}

/// The fitted law's curves for each (Dg, D) pair, at that pair's mean depths and density.
std::string curves_csv(const FittedTable& t, const LawFitInputs& in) {
  struct Group {
    double dg, d, h = 0, h0 = 0, rho = 0;
    int count = 0;
  };
  std::map<std::pair<double, double>, Group> groups;
  double phi_min = 1, phi_max = 0;
  for (const auto& d : t.rows) {
    const auto& r = d.row;
    auto& g = groups.try_emplace({r.grain_diameter_m, r.rod_diameter_m}, Group{r.grain_diameter_m, r.rod_diameter_m})
                  .first->second;
    g.h += in.initial_depth ? r.depth_m : r.measured_depth_m;
    g.h0 += r.depth_m;
    g.rho += r.density_kg_m3;
    ++g.count;
    phi_min = std::min(phi_min, r.phi), phi_max = std::max(phi_max, r.phi);
  }
  const auto& law = t.fit.law;
  const double lo = phi_min - 0.01;
  const double hi = std::min(law.phi_c - 1e-3, phi_max + 0.5 * (law.phi_c - phi_max));
  std::string s = "grain_diameter_m,rod_diameter_m,size_ratio,phi,force_N,mu_hydro,n,n_scaled\n";
  constexpr int kPoints = 120;
  for (const auto& [key, g] : groups) {
    Material m = in.material;
    m.density_kg_m3 = g.rho / g.count;
    const double h = g.h / g.count, h0 = g.h0 / g.count;
    for (int k = 0; k < kPoints; ++k) {
      const double phi = lo + (hi - lo) * k / (kPoints - 1);
      const double n = law_jam_radius(phi, g.dg, g.d, law);
      const double f = law_force(phi, g.dg, g.d, h, law, m);
      s += fmt::format("{},{},{},{},{},{},{},{}\n", num(g.dg), num(g.d), num(g.dg / g.d), num(phi), num(f),
                       num(f / hydrostatic_normal_force(phi, h0, g.d, m)), num(n),
                       num(n * std::pow(g.dg / g.d, law.alpha)));
    }
  }
  return s;
}

fs::path default_out(const std::vector<std::string>& inputs) {
  const fs::path first(inputs.front());
  if (fs::is_directory(first)) return first / "report";
  return (first.has_parent_path() ? first.parent_path() : fs::path(".")) / "report";
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// The directory of the report scripts: $RODPULL_PYTHON_DIR, else share/rodpull/python beside
/// the program (the build tree: build/share/..., a link to python/) or above it (an install:
/// PREFIX/bin/rodpull and PREFIX/share/rodpull/python), so that an installed tree can move.
fs::path python_dir() {
  if (const char* dir_env = std::getenv("RODPULL_PYTHON_DIR")) return dir_env;
  const fs::path exe = fs::read_symlink("/proc/self/exe").parent_path();
  for (const fs::path& d : {exe / "share/rodpull/python", exe.parent_path() / "share/rodpull/python"})
    if (fs::exists(d / "report_run.py")) return d;
  throw RunError(
      fmt::format("report: no plotting scripts in {0}/share/rodpull/python or {1}/share/rodpull/python "
                  "(set RODPULL_PYTHON_DIR to the python/ directory of rodpull's sources)",
                  exe.string(), exe.parent_path().string()));
}

/// The plotting interpreter and the script (the interpreter overridable for tests).
std::string python_command(const std::string& script_name, const std::vector<std::string>& args) {
  const char* py_env = std::getenv("RODPULL_PYTHON");
  const std::string python = py_env ? py_env : "/usr/bin/python3";  // Debian's, with matplotlib
  const fs::path script = python_dir() / script_name;
  if (!fs::exists(script)) throw RunError(fmt::format("report: plotting script '{}' not found", script.string()));
  log::detail(fmt::format("report: {} {}", python, script.string()));
  std::string cmd = shell_quote(python) + " " + shell_quote(script.string());
  for (const auto& a : args) cmd += " " + shell_quote(a);
  return cmd;
}

void run_python(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  if (rc != 0) throw RunError(fmt::format("report: '{}' failed (status {})", cmd, rc));
}

/// Marks a directory as a report's: derived figures and tables, which the next `rodpull report`
/// of the same input replaces (results and checkpoints are never replaced).
constexpr const char* kReportMarker = ".rodpull-report";

/// A report directory drawn before the marker existed: index.html and nothing but figures and
/// tables.
bool is_unmarked_report(const fs::path& out) {
  if (!fs::exists(out / "index.html")) return false;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || (ext != ".png" && ext != ".pdf" && ext != ".html" && ext != ".csv" && ext != ".json"))
      return false;
  }
  return true;
}

/// Draw into `out` with `draw`: a new directory is created; a report's own directory is drawn
/// again beside it and then takes its place (a failed drawing leaves the old figures); anything
/// else is refused unless --force, which keeps it as OUT.replaced-<time>.
void into_report_dir(const fs::path& out, bool force, const std::function<void(const fs::path&)>& draw) {
  const bool ours = fs::is_directory(out) && (fs::exists(out / kReportMarker) || is_unmarked_report(out));
  if (!ours) {
    io::create_output_dir(out.string(), force);
    io::write_file_atomic((out / kReportMarker).string(),
                          "figures and tables drawn by rodpull report; the next "
                          "rodpull report of the same input replaces them\n");
    draw(out);
    return;
  }
  const fs::path fresh = out.string() + fmt::format(".drawing-{}", ::getpid());
  fs::remove_all(fresh);
  fs::create_directories(fresh);
  io::write_file_atomic((fresh / kReportMarker).string(),
                        "figures and tables drawn by rodpull report; the next "
                        "rodpull report of the same input replaces them\n");
  try {
    draw(fresh);
  } catch (...) {
    fs::remove_all(fresh);
    throw;
  }
  const fs::path old = out.string() + fmt::format(".old-{}", ::getpid());
  fs::rename(out, old);
  fs::rename(fresh, out);
  fs::remove_all(old);
}

/// A run directory written by `rodpull run` or `pull` (docs/outputs.md).
bool is_run_directory(const fs::path& p) {
  return fs::is_directory(p) && fs::exists(p / "result.json") && fs::exists(p / "timeseries.csv");
}

/// One run: Fig. 3 analogue, Fig. 7a, Fig. 7b and the pressure map (python/report_run.py).
void run_run_report(const fs::path& dir, const ReportOptions& o) {
  const fs::path out = o.out.empty() ? dir / "report" : fs::path(o.out);
  if (!fs::exists(dir / "fields.h5"))
    throw InputError(
        fmt::format("{}: no fields.h5 in this run directory (written by rodpull run and pull)", dir.string()));
  python_command("report_run.py", {});  // the script exists: before anything is written
  into_report_dir(out, o.force, [&](const fs::path& to) {
    run_python(python_command("report_run.py", {dir.string(), to.string()}));
  });
  fmt::print("report: run {} -> {}\n", dir.string(), (out / "index.html").string());
}

/// A sweep directory: Fig. 6a-c and 7c from its summary.csv (collected afresh).
void run_sweep_report(const fs::path& dir, const ReportOptions& o) {
  const fs::path out = o.out.empty() ? dir / "report" : fs::path(o.out);
  std::ifstream in(dir / "sweep.json");
  const sweep::Plan plan = sweep::from_json(nlohmann::json::parse(in));
  const sweep::Collected c = sweep::collect(plan, dir.string());
  if (c.finished == 0) throw InputError(fmt::format("report: sweep {} has no finished run yet", dir.string()));
  python_command("report_sweep.py", {});
  into_report_dir(out, o.force, [&](const fs::path& to) {
    run_python(python_command("report_sweep.py", {dir.string(), to.string()}));
  });
  fmt::print("report: sweep of {} runs ({} finished) -> {}\n", plan.runs.size(), c.finished,
             (out / "index.html").string());
}

void run_report(const ReportOptions& o) {
  if (o.fit.inputs.size() == 1 && fs::exists(fs::path(o.fit.inputs.front()) / "sweep.json"))
    return run_sweep_report(o.fit.inputs.front(), o);
  if (o.fit.inputs.size() == 1 && is_run_directory(o.fit.inputs.front()))
    return run_run_report(o.fit.inputs.front(), o);
  const fs::path out = o.out.empty() ? default_out(o.fit.inputs) : fs::path(o.out);
  const FittedTable t = fit_inputs(o.fit);  // refuses bad input before anything is written
  python_command("report_experiment.py", {});
  into_report_dir(out, o.force, [&](const fs::path& to) {
    write_file(to / "analysis.csv", analysis_csv(t, o.fit));
    write_file(to / "curves.csv", curves_csv(t, o.fit));
    write_file(to / "fit.json", fit_json(t.fit, o.fit.initial_depth).dump(2) + "\n");
    run_python(python_command("report_experiment.py", {to.string()}));
  });
  fmt::print("report: {} rows, fit {} (alpha {:.3g}, n0 {:.3g}, phi_c {:.4g}, beta {:.3g}) -> {}\n", t.rows.size(),
             t.fit.method, t.fit.law.alpha, t.fit.law.n0, t.fit.law.phi_c, t.fit.law.beta,
             (out / "index.html").string());
}

}  // namespace

void register_report(CLI::App& app) {
  auto o = std::make_shared<ReportOptions>();
  auto* cmd = app.add_subcommand("report",
                                 "Figures: Fig. 4a/4b, 8a/8b for an experiment table or several runs; for one "
                                 "run directory Fig. 3, 7a/7b and the pressure map; for a sweep Fig. 6a-c, 7c");
  add_fit_flags(cmd, o->fit);
  cmd->add_option("--out", o->out, "Output directory (default: report/ beside the table)");
  cmd->add_flag("--force", o->force, "If the output directory exists, keep it as OUT.replaced-<time>");
  cmd->callback([o, cmd] {
    o->fit.alpha_given = cmd->count("--alpha") > 0;
    run_report(*o);
  });
}

}  // namespace rodpull::app
