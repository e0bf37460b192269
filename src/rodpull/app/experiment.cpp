#include "rodpull/app/experiment.hpp"
#include "rodpull/app/experiment_steps.hpp"
#include "rodpull/app/lammps_interop.hpp"
#include "rodpull/app/packing_calibration.hpp"
#include "rodpull/app/resume.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <span>

#include <fmt/core.h>
#include <fmt/os.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include "rodpull/analysis/csv.hpp"
#include "rodpull/analysis/stationarity.hpp"
#include "rodpull/analysis/steady.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"
#include "rodpull/core/stop.hpp"
#include "rodpull/core/version.hpp"
#include "rodpull/io/fields_h5.hpp"
#include "rodpull/io/fields_vtk.hpp"
#include "rodpull/io/frames.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/io/state_h5.hpp"
#include "rodpull/measure/field_accumulator.hpp"
#include "rodpull/measure/packing.hpp"
#include "rodpull/scenario/prepare.hpp"
#include "rodpull/scenario/withdraw.hpp"

namespace rodpull::app {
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

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Progress of a phase in steps, with its rate and the time left (log::progress: a live line on
/// a terminal, a periodic line in the log).
class Progress {
 public:
  Progress() : t0_(Clock::now()) {}
  void report(const std::string& phase, std::uint64_t done, std::uint64_t total, const std::string& detail) {
    const double el = seconds_since(t0_);
    const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
    const double eta = rate > 0 && total > done ? static_cast<double>(total - done) / rate : 0.0;
    log::progress(fmt::format("{}: step {}/{} {} | {:.0f} steps/s, ETA {:.0f} s", phase, done, total, detail, rate, eta),
                  done >= total);
  }
  void restart() { t0_ = Clock::now(); }

 private:
  Clock::time_point t0_;
};

/// ": name 12.3 s (45 %), ..." of the phases (name, seconds) that took time, in their order, as
/// shares of `total`; empty when none did.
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

/// Stops a run whose state went bad, naming the step and the particles (exit code 2).
void numerical_guard(const Simulation& sim, const Scenario& s, const std::string& last_checkpoint) {
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool ok = std::isfinite(p.x[i].x) && std::isfinite(p.x[i].y) && std::isfinite(p.x[i].z) &&
                    std::isfinite(p.force[i].x) && std::isfinite(p.force[i].y) && std::isfinite(p.force[i].z);
    if (!ok)
      throw RunError(fmt::format("non-finite state at step {} (particle id {}); last good checkpoint: {}",
                                 sim.step_count(), p.id[i], last_checkpoint));
  }
  const auto& pl = sim.neighbors().pairs();
  const double limit = 0.05 * s.grain_diameter;
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const auto i = pl.first[k], j = pl.second[k];
    const double ov = p.radius[i] + p.radius[j] - norm(p.x[i] - p.x[j]);
    if (ov > limit)
      throw RunError(fmt::format("overlap {:.3g} m (> 5% of the grain diameter) between particles {} and {} at step "
                                 "{}; last good checkpoint: {}",
                                 ov, p.id[i], p.id[j], sim.step_count(), last_checkpoint));
  }
}

void write_json(const fs::path& path, const json& j) { io::write_file_atomic(path.string(), j.dump(2) + "\n"); }

const char* kTimeseriesHeader =
    "step,time_s,rod_displacement_m,buried_depth_m,force_N,normal_force_N,kinetic_energy_J,"
    "commanded_force_N,force_x_N,force_y_N,rod_contacts,force_rho_g_d3,N_jam_N,N_jam_contact_point_N,"
    "N_jam_lammps_N\n";

/// The measurement set-up of the scenario's `measure.*` keys (physics.md §2.2-2.3).
measure::FieldSetup field_setup_of(const Scenario& s, double surface_z) {
  const scenario::Values& v = s.values;
  measure::FieldSetup f;
  f.stress.split = measure::split_from_name(v.text("measure.stress_split"));
  f.stress.include_walls = v.flag("measure.stress_walls");
  f.rod_diameter = s.rod.effective_diameter();
  f.radial_origin = v.text("measure.radial_origin");
  f.grid.surface_z = surface_z;
  f.grid.radial_origin = f.radial_origin == "axis" ? 0.0 : 0.5 * f.rod_diameter;
  f.grid.depth = measure::windows_up_to(surface_z, v.real("measure.depth_step_m"), v.real("measure.depth_window_m"));
  f.grid.radial = measure::windows_up_to(s.container_radius - f.grid.radial_origin, v.real("measure.radial_step_m"),
                                         v.real("measure.radial_window_m"));
  f.rod_bins.surface_z = surface_z;
  f.rod_bins.bin = v.real("measure.rod_bin_m");
  // Down to the rod's lowest point: the nominal depth plus the surface's offset from the fill height.
  const double buried = std::max(s.depth + (surface_z - s.fill_height), f.rod_bins.bin);
  f.rod_bins.count = static_cast<std::size_t>(std::ceil(buried / f.rod_bins.bin - 1e-9));
  return f;
}

double surface_of(const Scenario& s, const ParticleStore& bed) {
  const double hs =
      measure::packing_fractions(bed, s.container_radius, s.rod.effective_diameter(), s.grain_diameter).surface_height;
  return std::isfinite(hs) && hs > 0.0 ? hs : s.fill_height;
}

/// The bed with its pair and wall forces evaluated, for the measurements: a state read from a
/// file (pull --bed, resume) carries only the per-particle totals. A copy, so the run itself
/// continues untouched.
Simulation with_contact_forces(const Simulation& sim) {
  Simulation c = sim;
  c.refresh_forces();
  return c;
}

/// The field state saved beside the checkpoint of withdrawal step `done` (named by the step,
/// so a checkpoint and its field averages always belong together), and after the last step.
fs::path field_state_path(const fs::path& dir, std::uint64_t done) {
  return dir / "checkpoints" / fmt::format("fields_state-{}.h5", done);
}
fs::path final_field_state_path(const fs::path& dir) { return dir / "checkpoints" / "fields_final.h5"; }

/// The accumulator of a withdrawal from the bed dir/bed.h5: fresh, or with the averages of
/// `state` (a resumed run).
std::unique_ptr<measure::FieldAccumulator> field_accumulator(const Scenario& s, const Simulation& bed_with_forces,
                                                             const fs::path& state) {
  auto acc = std::make_unique<measure::FieldAccumulator>(
      field_setup_of(s, surface_of(s, bed_with_forces.particles())), bed_with_forces);
  if (!state.empty()) io::read_field_state(state.string(), *acc);
  return acc;
}

Simulation saved_bed_with_forces(const Scenario& s, const fs::path& dir) {
  Simulation bed = io::restore(io::read_state((dir / "bed.h5").string()), scenario::withdrawal_config(s));
  bed.refresh_forces();
  return bed;
}

struct PullOutcome {
  double wall_s = 0.0;
  std::uint64_t steps = 0;  ///< steps of the phase done by this process
  std::unique_ptr<measure::FieldAccumulator> fields;
};

PullOutcome withdraw(const Scenario& s, Simulation& sim, const fs::path& dir, const io::WithdrawalCheckpoint* from) {
  fs::create_directories(dir / "dumps");
  fs::create_directories(dir / "checkpoints");
  const fs::path ts_partial = dir / "timeseries.csv.partial";
  const std::string dump_path = (dir / "dumps" / "withdrawal.dump").string();
  const std::string ckpt_path = (dir / "checkpoints" / "latest.h5").string();
  // A resumed run cuts its outputs back to the checkpoint; the rows and frames after it are
  // written again, identically.
  if (from != nullptr) resume_outputs(ts_partial, dump_path, *from);
  else fs::remove(dump_path);
  io::AppendFile ts(ts_partial.string(), from == nullptr);
  if (from == nullptr) ts.write(kTimeseriesHeader);
  // The paper's force unit rho g d^3 with its length unit d = 1 mm (an extra, dimensionless column).
  const double force_unit = s.density * s.gravity * 1e-9;
  scenario::Withdrawal w(s, sim, from != nullptr ? scenario::WithdrawalProgress{from->start_step, from->done}
                                                 : scenario::WithdrawalProgress{sim.step_count(), 0});
  const std::uint64_t done_at_start = w.progress().done;
  const auto every = static_cast<std::uint64_t>(s.values.integer("output.sample_every"));
  const std::uint64_t dump_every = scenario::dump_interval(s);
  const auto ckpt_every = static_cast<std::uint64_t>(s.values.integer("output.checkpoint_every"));
  const auto field_every = static_cast<std::uint64_t>(s.values.integer("measure.field_every"));
  std::string last_ckpt = from != nullptr ? ckpt_path : "none";
  // The static reference of the fields is the bed before the withdrawal, with its contact
  // forces evaluated (a state read from a file carries only per-particle totals).
  auto bed = std::make_unique<Simulation>(from != nullptr ? saved_bed_with_forces(s, dir) : with_contact_forces(sim));
  auto fields = field_accumulator(s, *bed, from != nullptr ? field_state_path(dir, from->done) : fs::path());
  io::FrameOutput frames(dir / "dumps", s.container_radius, fields->setup().stress, w.progress().start_step);
  if (from != nullptr) frames.keep_until(sim.step_count());
  else frames.remove_all();
  auto write_sample = [&](const Simulation& measured) {
    const scenario::Sample x = w.sample();
    const auto [n_jam, by_split] = fields->n_jam_all(measured);
    ts.write(timeseries_row(x, force_unit, n_jam, by_split));
    return x;
  };
  if (from == nullptr) {
    frames.write(*bed);
    write_sample(*bed);
  }
  bed.reset();
  Progress progress;
  const auto t0 = Clock::now();
  const std::string toml = steps::resolved_toml(s);
  // What the state after `done` steps is written for. The same tests decide, before the step,
  // whether it stores the pairs' forces, which all of these read.
  const auto sampled = [&](std::uint64_t done) { return done % every == 0 || done >= s.withdrawal_steps; };
  const auto mapped = [&](std::uint64_t done) { return done % field_every == 0; };
  const auto dumped = [&](std::uint64_t done) { return dump_every > 0 && done % dump_every == 0; };
  const auto checkpointed = [&](std::uint64_t done) { return ckpt_every > 0 && done % ckpt_every == 0; };
  const auto observed = [&](std::uint64_t done) {
    return sampled(done) || mapped(done) || dumped(done) || checkpointed(done) || g_signal != 0;
  };
  while (!w.finished()) {
    w.step(observed(w.progress().done + 1) ? PairResults::store : PairResults::skip);
    const std::uint64_t done = w.progress().done;
    if (sampled(done)) {
      const scenario::Sample x = write_sample(sim);
      numerical_guard(sim, s, last_ckpt);
      progress.report("withdrawal", done, s.withdrawal_steps,
                      fmt::format("t {:.4g} s, dz {:.3e} m, F {:.4e} N", x.time, x.displacement, x.force));
    }
    if (mapped(done)) fields->frame(static_cast<double>(done) * sim.config().dt, sim);
    if (dumped(done)) frames.write(sim);
    // A signal during a step that skipped the pairs' forces stops after the next one, which
    // stores them for the checkpoint.
    const bool stop = g_signal != 0 && sim.pair_results_current();
    if (checkpointed(done) || stop) {
      ts.flush();
      const io::WithdrawalCheckpoint c = checkpoint_of(w.progress().start_step, done, ts_partial, dump_path);
      io::write_field_state(field_state_path(dir, done).string(), *fields);
      io::write_state(ckpt_path, sim, toml, &c);
      last_ckpt = ckpt_path;
      // Older field states belong to checkpoints that no longer exist.
      for (const auto& e : fs::directory_iterator(dir / "checkpoints")) {
        const std::string name = e.path().filename().string();
        if (name.rfind("fields_state-", 0) == 0 && e.path() != field_state_path(dir, done)) fs::remove(e.path());
      }
    }
    if (stop)
      throw RunError(fmt::format("interrupted by signal {} at step {}; checkpoint written to {} (continue with "
                                 "`rodpull resume {}`)",
                                 g_signal.load(), sim.step_count(), ckpt_path, dir.string()));
  }
  PullOutcome out;
  out.wall_s = seconds_since(t0);
  out.steps = w.progress().done - done_at_start;
  if (dump_every == 0 || w.progress().done % dump_every != 0) frames.write(sim);
  ts.close();
  io::write_field_state(final_field_state_path(dir).string(), *fields);
  out.fields = std::move(fields);
  // The final state before the complete timeseries: a run directory with timeseries.csv has both.
  io::write_state((dir / "final.h5").string(), sim, toml);
  fs::rename(ts_partial, dir / "timeseries.csv");
  return out;
}

/// Mean of a timeseries column over rows [first, end).
double column_mean(const analysis::CsvTable& t, const std::string& name, std::size_t first) {
  const std::size_t c = t.require_column(name);
  double sum = 0.0;
  for (std::size_t k = first; k < t.rows.size(); ++k) sum += t.number(k, c);
  return t.rows.size() > first ? sum / static_cast<double>(t.rows.size() - first) : std::nan("");
}

/// Mean of a timeseries column over rows [first, end), NaN where the column is absent (a run
/// directory of an older rodpull).
double optional_column_mean(const analysis::CsvTable& t, const std::string& name, std::size_t first) {
  return t.column(name) >= 0 ? column_mean(t, name, first) : std::nan("");
}

/// A length for result.json: null where it is not a number.
json length_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// The result.json keys of one jammed-radius reading (prefix "jam", "jam_static", "jam_excess"):
/// its status and the values that status allows as a headline (pressure_field.hpp, JamRadius).
/// r' is converted to the radius from the axis and to the law's n, the thickness of the annulus
/// outside the rod surface in grain diameters (Eqs. 5-6).
json jam_keys(const std::string& prefix, const measure::JamRadius& j, double radial_origin, double D, double Dg) {
  const bool headline = j.status_text == "measured";
  const double axis = j.mean + radial_origin;  // r' of the mean crossing, from the axis
  json out = {{prefix + "_radius_status", j.status_text},
              {prefix + "_depths_found", j.found},
              {prefix + "_depths_no_excess", j.no_excess},
              {prefix + "_depths_beyond", j.beyond},
              {prefix + "_radius_found_mean_m", length_or_null(j.mean)},
              {prefix + "_radius_spread_m", length_or_null(j.spread)},
              {prefix + "_radius_stderr_m", length_or_null(j.standard_error)},
              {prefix + "_radius_lower_bound_m",
               length_or_null(j.status_text == "lower_bound" ? j.lower_bound + radial_origin : std::nan(""))},
              {prefix + "_radius_axis_m", length_or_null(headline ? axis : std::nan(""))},
              {prefix + "_thickness_m", length_or_null(headline ? axis - 0.5 * D : std::nan(""))}};
  // The headline r' in the grid's own origin, as the paper's Fig. 7b reads the crossing.
  out[prefix + "_radius_m"] = length_or_null(headline ? j.mean : std::nan(""));
  out[prefix == "jam" ? "n_jam" : prefix + "_n"] = length_or_null(headline ? (axis - 0.5 * D) / Dg : std::nan(""));
  return out;
}

/// Mean of R over the used depths at the innermost radial window with data: the sign of the
/// ratio next to the rod (paper Fig. 7b: R_jam > 0 there).
double ratio_next_to_rod(std::span<const double> r, const measure::JamRadius& j, std::size_t nr) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t kz = 0; kz < j.status.size(); ++kz) {
    if (j.status[kz] == measure::Crossing::excluded) continue;
    for (std::size_t kr = 0; kr < nr; ++kr)
      if (std::isfinite(r[kz * nr + kr])) {
        sum += r[kz * nr + kr];
        ++n;
        break;
      }
  }
  return n > 0 ? sum / static_cast<double>(n) : std::nan("");
}

/// N_jam, N_direct and their friction coefficients over the steady window and its drift test,
/// from timeseries.csv, and the fields (written to fields.h5) with the jammed radius (paper
/// §3.3-3.4) from `fields`: a native run's accumulator, or an imported LAMMPS run's (fed from its
/// per-contact dumps, io/lammps_contacts.hpp). Depths are from the bed's measured free surface
/// (fields.setup().grid.surface_z); h at the measurement is h0 - <dz> over the steady window (D7).
json jamming_results(const Scenario& s, const fs::path& dir, const analysis::ForceRecord& rec,
                     const analysis::SteadyForce& st, const measure::FieldAccumulator& fields) {
  const analysis::CsvTable ts = analysis::read_csv((dir / "timeseries.csv").string());
  const std::size_t first = st.first_index;
  const double n_jam = column_mean(ts, "N_jam_N", first);
  const double n_jam_cp = optional_column_mean(ts, "N_jam_contact_point_N", first);
  const double n_jam_lammps = optional_column_mean(ts, "N_jam_lammps_N", first);
  const double n_direct = column_mean(ts, "normal_force_N", first);
  const double surface_offset = fields.setup().grid.surface_z - s.fill_height;
  const double h0 = s.depth + surface_offset;  // from the measured surface to the rod's lowest point
  const double mean_dz = column_mean(ts, "rod_displacement_m", first);
  const double h_end = ts.number(ts.rows.size() - 1, ts.require_column("buried_depth_m")) + surface_offset;
  const std::span<const double> t_win(rec.time_s.data() + first, rec.time_s.size() - first);
  const std::span<const double> f_win(rec.force_N.data() + first, rec.force_N.size() - first);
  const analysis::DriftTest drift =
      analysis::drift_test(t_win, f_win, s.values.real("measure.drift_threshold"),
                           s.values.real("measure.drift_tolerance"), s.values.real("measure.drift_relative_limit"));
  auto ratio = [](double a, double b) { return b > 0 ? a / b : std::nan(""); };
  json out = {{"surface_offset_m", surface_offset},
              {"initial_depth_surface_m", h0},
              {"measured_depth_m", h0 - mean_dz},
              {"steady_mean_displacement_m", mean_dz},
              {"N_jam_N", n_jam},
              {"N_jam_contact_point_N", length_or_null(n_jam_cp)},
              {"N_jam_lammps_N", length_or_null(n_jam_lammps)},
              {"N_direct_N", n_direct},
              {"mu_jam", ratio(st.force_mean_N, n_jam)},
              {"mu_jam_contact_point", length_or_null(ratio(st.force_mean_N, n_jam_cp))},
              {"mu_jam_lammps", length_or_null(ratio(st.force_mean_N, n_jam_lammps))},
              {"mu_direct", ratio(st.force_mean_N, n_direct)},
              {"stress_split", s.values.text("measure.stress_split")},
              {"stress_walls", s.values.flag("measure.stress_walls")},
              {"jam_radius_origin", s.values.text("measure.radial_origin")},
              {"steady_drift_N_s", drift.slope_N_s},
              {"steady_drift_stderr_N_s", drift.slope_stderr_N_s},
              {"steady_drift_N", drift.drift_N},
              {"steady_drift_relative", drift.relative_drift},
              {"steady_relative_change", drift.relative_change},
              {"steady_relative_limit", drift.relative_limit},
              {"steady_drift_t", drift.t_statistic},
              {"steady_effective_samples", drift.effective_samples},
              {"steady_stationary", drift.stationary},
              {"steady_verdict", drift.verdict},
              {"steady_verdict_basis", drift.basis}};
  const measure::FieldSummary fs_ = fields.finish(st.steady_start_s, st.steady_end_s, h_end);
  io::write_fields((dir / "fields.h5").string(), fields, fs_, st.steady_start_s, st.steady_end_s);
  io::write_fields_vtk((dir / "fields.vtk").string(), fields, fs_);
  const double origin = fields.setup().grid.radial_origin, D = s.rod.effective_diameter(), Dg = s.grain_diameter;
  const std::size_t nr = fields.setup().grid.radial.count;
  out.update(jam_keys("jam", fs_.jam, origin, D, Dg));
  out.update(jam_keys("jam_static", fs_.jam_static, origin, D, Dg));
  out.update(jam_keys("jam_excess", fs_.jam_excess, origin, D, Dg));
  out.update({{"N_jam_static_N", fs_.n_jam_static},
              {"R_jam_next_to_rod", length_or_null(ratio_next_to_rod(fs_.r_jam, fs_.jam, nr))},
              {"R_jam_static_next_to_rod", length_or_null(ratio_next_to_rod(fs_.r_jam_static, fs_.jam, nr))},
              {"R_jam_excess_next_to_rod", length_or_null(ratio_next_to_rod(fs_.r_jam_excess, fs_.jam, nr))},
              {"fields_frames_averaged", fs_.frames_averaged}});
  return out;
}

/// result.json of a finished run directory.
json results(const Scenario& s, const ParticleStore& before, const fs::path& dir,
             const measure::FieldAccumulator& fields) {
  analysis::RecordColumns cols;
  cols.displacement = "rod_displacement_m";
  const analysis::ForceRecord rec = analysis::read_force_record((dir / "timeseries.csv").string(), cols);
  const double duration = rec.time_s.back() - rec.time_s.front();
  const double window = s.values.real("output.steady_window_fraction") * duration;
  const analysis::SteadyForce st = analysis::steady_force(rec, window);
  const double D = s.rod.effective_diameter();
  const auto pf = measure::packing_fractions(before, s.container_radius, D, s.grain_diameter);
  const double n_hydro = std::numbers::pi * s.density * pf.phi_global * s.gravity * s.depth * s.depth * D / 2.0;
  std::size_t grains = 0;
  for (std::size_t i = 0; i < before.size(); ++i) grains += before.kinematic[i] ? 0 : 1;
  json out = {{"n_grains", grains},
          {"grain_diameter_m", s.grain_diameter},
          {"rod_diameter_m", D},
          {"initial_depth_m", s.depth},
          {"container_diameter_m", 2.0 * s.container_radius},
          {"phi_global", pf.phi_global},
          {"phi_core", pf.phi_core},
          {"phi_core_margin_m", pf.margin},
          {"surface_height_m", pf.surface_height},
          {"pull_speed_m_s", s.pull_speed},
          {"withdrawal_mode", s.force_control ? "force" : "speed"},
          {"rod_mass_rule", s.values.text("rod.mass_rule")},
          {"inertial_number", s.pull_speed / std::sqrt(s.gravity * s.depth)},
          {"steady_start_s", st.steady_start_s},
          {"steady_end_s", st.steady_end_s},
          {"force_mean_N", st.force_mean_N},
          {"force_std_N", st.force_std_N},
          {"F_end_N", st.F_end_N},
          {"sigma_end_N", st.sigma_end_N},
          {"F_end_window_s", window},
          {"N_hydro_N", n_hydro},
          {"mu_hydro", n_hydro > 0 ? st.force_mean_N / n_hydro : 0.0},
          {"force_mean_rho_g_d3", st.force_mean_N / (s.density * s.gravity * 1e-9)}};
  out.update(jamming_results(s, dir, rec, st, fields));
  // N_hydro over the buried depth from the measured surface, as the fields' depths.
  const double h0 = out["initial_depth_surface_m"].get<double>();
  out["N_hydro_N"] = std::numbers::pi * s.density * pf.phi_global * s.gravity * h0 * h0 * D / 2.0;
  out["mu_hydro"] = st.force_mean_N / out["N_hydro_N"].get<double>();
  return out;
}

/// Threads, the output directory (validated input only reaches here), scenario.toml and a
/// run.json that says how the run started.
fs::path start_run_dir(const Scenario& s, const RunOptions& o, const steps::RunStart& start) {
  steps::set_threads(s, o);
  io::create_output_dir(o.out, o.force);
  io::lock_run_dir(o.out);
  const fs::path dir(o.out);
  log::attach((dir / "rodpull.log").string(), omp_get_max_threads());
  io::write_file_atomic((dir / "scenario.toml").string(), steps::resolved_toml(s));
  steps::write_run_started(s, dir, start);
  return dir;
}

/// result.json and run.json once timeseries.csv and final.h5 are complete.
void finish(const Scenario& s, const Simulation& final_sim, const fs::path& dir, const steps::RunStart& start,
            const PullOutcome& po, std::uint64_t start_step) {
  const json res = results(s, io::read_state((dir / "bed.h5").string()).particles, dir, *po.fields);
  write_json(dir / "result.json", res);
  json run = provenance(s);
  const double ps = po.wall_s > 0 ? static_cast<double>(final_sim.particles().size()) *
                                        static_cast<double>(po.steps) / po.wall_s
                                  : 0.0;
  json resumes = json::array();
  if (fs::exists(dir / "run.json")) {
    const json old = json::parse(std::ifstream(dir / "run.json"), nullptr, false);
    if (old.is_object() && old.contains("resumes")) resumes = old["resumes"];
    if (old.is_object() && old.contains("bed_source")) run["bed_source"] = old["bed_source"];
  }
  run.update({{"command", start.command}, {"status", "complete"}, {"started", start.started},
              {"finished", io::utc_now()}, {"wall_s", start.prep_wall_s + po.wall_s}, {"withdrawal_wall_s", po.wall_s},
              {"steps", final_sim.step_count() - start_step}, {"total_steps", final_sim.step_count()},
              {"particles", final_sim.particles().size()}, {"particle_steps_per_s", ps},
              {"neighbor_rebuilds", final_sim.neighbors().rebuild_count()}, {"peak_rss_bytes", io::peak_rss_bytes()},
              {"resumes", resumes}});
  write_json(dir / "run.json", run);
  log::summary(fmt::format("withdrawal: {} steps in {:.1f} s ({:.3g} particle-steps/s); <F> = {:.4e} N, mu_hydro = {:.3f}, "
             "phi_global = {:.4f}; wrote {}",
             po.steps, po.wall_s, ps, res["force_mean_N"].get<double>(), res["mu_hydro"].get<double>(),
             res["phi_global"].get<double>(), dir.string()));
  const auto num = [](const json& j) { return j.is_number() ? j.get<double>() : std::nan(""); };
  log::summary(fmt::format("jamming: N_jam = {:.4e} N, N_direct = {:.4e} N, mu_jam = {:.3f}, mu_direct = {:.3f}, jammed radius = "
             "{:.3g} m ({} depths), steady window {}",
             num(res["N_jam_N"]), num(res["N_direct_N"]), num(res["mu_jam"]), num(res["mu_direct"]),
             num(res["jam_radius_m"]), res["jam_depths_found"].get<std::size_t>(), res["steady_verdict"].get<std::string>()));
  // This process's own time: a resumed run counts from its resume (its preparation was earlier).
  const double total = log::elapsed_s();
  const double prep = std::min(start.prep_wall_s, total);
  log::info(fmt::format("{} finished in {:.1f} s{}", start.command, total,
                        phase_shares({{"preparation", prep},
                                      {"withdrawal", po.wall_s},
                                      {"setup, measurements and outputs", std::max(0.0, total - prep - po.wall_s)}},
                                     total)));
}

}  // namespace

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

namespace steps {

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

json prepare_into(const Scenario& given, const fs::path& dir, Simulation* out_sim, const CalibratedScenario* cal,
                  Simulation* deposited, Scenario* kept) {
  scenario::PreparationReport rep;
  Progress progress;
  const auto t0 = Clock::now();
  const scenario::PreparationProgress report = [&](const char* phase, std::uint64_t done, const Simulation& sm) {
    progress.report(fmt::format("prepare/{}", phase), done, done + 1,
                    fmt::format("KE {:.3e} J, {} contacts", sm.kinetic_energy_translational(), sm.contact_count()));
  };
  const bool targeted = cal != nullptr && !cal->record.is_null() && deposited == nullptr;
  Scenario s = given;
  json calibration = cal != nullptr ? cal->record : json();
  bool reached = true;
  // With `deposited` (a LAMMPS data file, see load_deposited_bed) the bed is only relaxed.
  Simulation sim = deposited ? std::move(*deposited) : Simulation(SimulationConfig{}, ParticleStore{});
  if (targeted) {
    TargetBed tb = prepare_bed_at_target(*cal, report);
    s = tb.scenario;
    sim = std::move(tb.sim);
    rep = tb.report;
    calibration = tb.record;
    reached = tb.reached;
    // The setting of the bed kept, so that `resume` prepares this bed again.
    io::write_file_atomic((dir / "scenario.toml").string(), resolved_toml(s));
  } else if (!deposited) {
    sim = scenario::prepare_bed(s, &rep, report);
  }
  if (kept != nullptr) *kept = s;
  if (deposited) {
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      (sim.particles().kinematic[i] ? rep.rod_spheres : rep.grains_created) += 1;
    scenario::relax_bed(s, sim, &rep, report);
  }
  const double wall = seconds_since(t0);
  const auto pf = measure::packing_fractions(sim.particles(), s.container_radius, s.rod.effective_diameter(),
                                             s.grain_diameter);
  json j = {{"grains_created", rep.grains_created}, {"grains_kept", rep.grains_kept}, {"rod_spheres", rep.rod_spheres},
            {"sediment_steps", rep.sediment_steps},   {"relax_blocks", rep.relax_blocks}, {"final_steps", rep.final_steps},
            {"taps", rep.taps},                       {"tap_steps", rep.tap_steps},
            {"settled", rep.settled},                 {"ke_translational_over_MgDg", rep.ke_translational_final},
            {"phi_global", pf.phi_global},            {"phi_core", pf.phi_core},
            {"surface_height_m", pf.surface_height},  {"static_force_N", scenario::withdrawal_force(sim)},
            {"wall_s", wall},
            {"phase_wall_s",
             {{"sedimentation", rep.sediment_s}, {"taps", rep.tap_s}, {"relaxation", rep.relax_s},
              {"final_steps", rep.final_s},
              {"calibration_beds", calibration.is_object() ? calibration.value("calibration_wall_s", 0.0) : 0.0},
              {"bed_attempts", calibration.is_object() ? calibration.value("bed_attempts_wall_s", 0.0) : 0.0}}}};
  if (!calibration.is_null()) j["calibration"] = calibration;
  const json& pw = j["phase_wall_s"];
  log::info(fmt::format("preparation: {:.1f} s{}; {} grains kept of {}, phi_global {:.4f}, phi_core {:.4f}", wall,
                        phase_shares({{"calibration beds", pw["calibration_beds"].get<double>()},
                                      {"beds of the target search", pw["bed_attempts"].get<double>()},
                                      {"sedimentation", rep.sediment_s},
                                      {"taps", rep.tap_s},
                                      {"relaxation", rep.relax_s},
                                      {"final steps", rep.final_s}},
                                     wall),
                        rep.grains_kept, rep.grains_created, pf.phi_global, pf.phi_core));
  // preparation.json before bed.h5: a directory with bed.h5 has a complete preparation.
  if (targeted) j["target_reached"] = reached;
  write_json(dir / "preparation.json", j);
  io::write_state((dir / "bed.h5").string(), sim, resolved_toml(s));
  *out_sim = std::move(sim);
  if (!reached)
    throw RunError(fmt::format(
        "preparation.target_phi_core = {}: no bed within +-{} after {} preparations of this bed (closest phi_core "
        "{:.4f} at mu_prep {:.4g}, {} taps, kept in {}; see preparation.json)",
        s.values.real("preparation.target_phi_core"), kBedTolerance, calibration["bed_attempts"].size(),
        j["phi_core"].get<double>(), s.values.real("preparation.mu_prep"), s.values.integer("preparation.taps"),
        (dir / "bed.h5").string()));
  return j;
}

void pull_into(const Scenario& s, Simulation& sim, const fs::path& dir, const RunStart& start,
               const io::WithdrawalCheckpoint* from) {
  if (from == nullptr && !fs::exists(dir / "bed.h5")) io::write_state((dir / "bed.h5").string(), sim, resolved_toml(s));
  const std::uint64_t start_step = from != nullptr ? from->start_step : sim.step_count();
  const PullOutcome po = withdraw(s, sim, dir, from);
  finish(s, sim, dir, start, po, start_step);
}

void finish_into(const Scenario& s, const fs::path& dir, const RunStart& start) {
  io::SavedState st = io::read_state((dir / "final.h5").string());
  const Simulation sim = io::restore(std::move(st), scenario::withdrawal_config(s));
  PullOutcome po;
  po.fields = field_accumulator(s, saved_bed_with_forces(s, dir), final_field_state_path(dir));
  finish(s, sim, dir, start, po, sim.step_count() - s.withdrawal_steps);
}

}  // namespace steps

std::string timeseries_header() { return kTimeseriesHeader; }

std::string timeseries_row(const scenario::Sample& x, double force_unit, double n_jam,
                           const measure::NJamBySplit& by_split) {
  return fmt::format("{},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{},{:.6e},{:.9e},{:.9e},{:.9e}\n",
                     x.step, x.time, x.displacement, x.depth, x.force, x.normal_force, x.kinetic_energy,
                     x.commanded_force, x.force_x, x.force_y, x.rod_contacts, x.force / force_unit, n_jam,
                     by_split.contact_point, by_split.lammps);
}

json run_results(const Scenario& s, const ParticleStore& before, const std::string& dir,
                 const measure::FieldAccumulator& fields) {
  return results(s, before, dir, fields);
}

measure::FieldSetup field_setup(const Scenario& s, const ParticleStore& bed) {
  return field_setup_of(s, surface_of(s, bed));
}

double measured_surface(const Scenario& s, const ParticleStore& bed) { return surface_of(s, bed); }

scenario::Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides) {
  if (file.empty()) return scenario::resolve(scenario::parse("", "embedded default", overrides), "embedded default");
  return scenario::resolve(scenario::parse_file(file, overrides), file);
}

void run_prepare(const Scenario& given, const RunOptions& o, const std::string& bed) {
  install_signal_handlers();
  steps::set_threads(given, o);
  // An existing --out is refused (exit 1) before the calibration, which may take minutes.
  io::validate_output_path(o.out);
  if (!o.force && fs::exists(o.out)) io::create_output_dir(o.out, false);
  const CalibratedScenario cal = calibrate_packing(given);  // may reject the target: before any output
  const Scenario& s = cal.scenario;
  std::unique_ptr<Simulation> deposited;
  if (!bed.empty()) deposited = std::make_unique<Simulation>(load_deposited_bed(s, bed));  // before writing
  const steps::RunStart start{"prepare", io::utc_now(), 0.0, {}};
  const fs::path dir = start_run_dir(s, o, start);
  Simulation sim(SimulationConfig{}, ParticleStore{});
  const json prep = steps::prepare_into(s, dir, &sim, &cal, deposited.get());
  json run = provenance(s);
  run.update({{"command", start.command}, {"status", "complete"}, {"started", start.started},
              {"finished", io::utc_now()}, {"wall_s", prep["wall_s"]}, {"steps", sim.step_count()},
              {"particles", sim.particles().size()}, {"neighbor_rebuilds", sim.neighbors().rebuild_count()},
              {"peak_rss_bytes", io::peak_rss_bytes()}});
  write_json(dir / "run.json", run);
  log::summary(fmt::format("prepared {} grains: phi_global {:.4f}, phi_core {:.4f}; wrote {}",
                           prep["grains_kept"].get<std::size_t>(), prep["phi_global"].get<double>(),
                           prep["phi_core"].get<double>(), (dir / "bed.h5").string()));
}

void run_experiment(const Scenario& given, const RunOptions& o) {
  install_signal_handlers();
  steps::set_threads(given, o);
  // An existing --out is refused (exit 1) before the calibration, which may take minutes.
  io::validate_output_path(o.out);
  if (!o.force && fs::exists(o.out)) io::create_output_dir(o.out, false);
  const CalibratedScenario cal = calibrate_packing(given);  // may reject the target: before any output
  const Scenario& s = cal.scenario;
  steps::RunStart start{"run", io::utc_now(), 0.0, {}};
  const fs::path dir = start_run_dir(s, o, start);
  Simulation sim(SimulationConfig{}, ParticleStore{});
  Scenario kept = s;
  const json prep = steps::prepare_into(s, dir, &sim, &cal, nullptr, &kept);
  start.prep_wall_s = prep["wall_s"].get<double>();
  steps::pull_into(kept, sim, dir, start, nullptr);
}

void run_pull(const Scenario& s, const std::string& bed, const RunOptions& o) {
  install_signal_handlers();
  Simulation sim = load_bed(s, bed);  // bed.h5 or a LAMMPS data file; read before creating anything
  const steps::RunStart start{"pull", io::utc_now(), 0.0, fs::absolute(bed).lexically_normal().string()};
  const fs::path dir = start_run_dir(s, o, start);
  steps::pull_into(s, sim, dir, start, nullptr);
}

}  // namespace rodpull::app
