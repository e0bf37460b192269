#include "rodpull/app/experiment.hpp"
#include "rodpull/app/experiment_steps.hpp"
#include "rodpull/app/packing_calibration.hpp"
#include "rodpull/app/resume.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <fmt/core.h>
#include <fmt/os.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include "rodpull/analysis/steady.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull/core/version.hpp"
#include "rodpull/io/dump.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/io/state_h5.hpp"
#include "rodpull/measure/packing.hpp"
#include "rodpull/scenario/prepare.hpp"
#include "rodpull/scenario/withdraw.hpp"

namespace rodpull::app {
namespace fs = std::filesystem;
using nlohmann::json;
using scenario::Scenario;

namespace {

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal = sig; }

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Progress on stderr: a live line on a terminal, a periodic line otherwise.
class Progress {
 public:
  Progress() : tty_(::isatty(STDERR_FILENO) != 0), t0_(Clock::now()), last_(t0_) {}
  void report(const std::string& phase, std::uint64_t done, std::uint64_t total, const std::string& detail) {
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (since < (tty_ ? 0.5 : 30.0) && done < total) return;
    last_ = now;
    const double el = seconds_since(t0_);
    const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
    const double eta = rate > 0 && total > done ? static_cast<double>(total - done) / rate : 0.0;
    const std::string line = fmt::format("{}: step {}/{} {} | {:.0f} steps/s, ETA {:.0f} s", phase, done, total,
                                         detail, rate, eta);
    if (tty_) fmt::print(stderr, "\r{:<110}{}", line, done >= total ? "\n" : "");
    else fmt::print(stderr, "{}\n", line);
  }
  void restart() { t0_ = last_ = Clock::now(); }

 private:
  bool tty_;
  Clock::time_point t0_, last_;
};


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
    "commanded_force_N,force_x_N,force_y_N,rod_contacts,force_rho_g_d3\n";

struct PullOutcome {
  double wall_s = 0.0;
  std::uint64_t steps = 0;  ///< steps of the phase done by this process
};

PullOutcome withdraw(const Scenario& s, Simulation& sim, const fs::path& dir, const io::WithdrawalCheckpoint* from) {
  install_signal_handlers();
  fs::create_directories(dir / "dumps");
  fs::create_directories(dir / "checkpoints");
  const fs::path ts_partial = dir / "timeseries.csv.partial";
  const std::string dump_path = (dir / "dumps" / "withdrawal.dump").string();
  const std::string ckpt_path = (dir / "checkpoints" / "latest.h5").string();
  // A resumed run cuts its outputs back to the checkpoint; the rows and frames after it are
  // written again, identically.
  if (from != nullptr) resume_outputs(ts_partial, dump_path, *from);
  else fs::remove(dump_path);
  auto ts = fmt::output_file(ts_partial.string(), fmt::file::WRONLY | fmt::file::CREATE |
                                                      (from != nullptr ? fmt::file::APPEND : fmt::file::TRUNC));
  if (from == nullptr) ts.print("{}", kTimeseriesHeader);
  // The paper's force unit rho g d^3 with its length unit d = 1 mm (an extra, dimensionless column).
  const double force_unit = s.density * s.gravity * 1e-9;
  scenario::Withdrawal w(s, sim, from != nullptr ? scenario::WithdrawalProgress{from->start_step, from->done}
                                                 : scenario::WithdrawalProgress{sim.step_count(), 0});
  const std::uint64_t done_at_start = w.progress().done;
  const auto every = static_cast<std::uint64_t>(s.values.integer("output.sample_every"));
  const auto dump_every = static_cast<std::uint64_t>(s.values.integer("output.dump_every"));
  const auto ckpt_every = static_cast<std::uint64_t>(s.values.integer("output.checkpoint_every"));
  std::string last_ckpt = from != nullptr ? ckpt_path : "none";
  auto write_sample = [&] {
    const scenario::Sample x = w.sample();
    ts.print("{},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{},{:.6e}\n", x.step, x.time,
             x.displacement, x.depth, x.force, x.normal_force, x.kinetic_energy, x.commanded_force, x.force_x,
             x.force_y, x.rod_contacts, x.force / force_unit);
    return x;
  };
  if (from == nullptr) {
    io::append_dump_frame(dump_path, sim, s.container_radius);
    write_sample();
  }
  Progress progress;
  const auto t0 = Clock::now();
  const std::string toml = steps::resolved_toml(s);
  while (!w.finished()) {
    w.step();
    const std::uint64_t done = w.progress().done;
    if (done % every == 0 || w.finished()) {
      const scenario::Sample x = write_sample();
      numerical_guard(sim, s, last_ckpt);
      progress.report("withdrawal", done, s.withdrawal_steps,
                      fmt::format("t {:.4g} s, dz {:.3e} m, F {:.4e} N", x.time, x.displacement, x.force));
    }
    if (dump_every > 0 && done % dump_every == 0) io::append_dump_frame(dump_path, sim, s.container_radius);
    const bool stop = g_signal != 0;
    if ((ckpt_every > 0 && done % ckpt_every == 0) || stop) {
      ts.flush();
      const io::WithdrawalCheckpoint c = checkpoint_of(w.progress().start_step, done, ts_partial, dump_path);
      io::write_state(ckpt_path, sim, toml, &c);
      last_ckpt = ckpt_path;
    }
    if (stop)
      throw RunError(fmt::format("interrupted by signal {} at step {}; checkpoint written to {} (continue with "
                                 "`rodpull resume {}`)",
                                 g_signal.load(), sim.step_count(), ckpt_path, dir.string()));
  }
  PullOutcome out;
  out.wall_s = seconds_since(t0);
  out.steps = w.progress().done - done_at_start;
  if (dump_every == 0 || w.progress().done % dump_every != 0) io::append_dump_frame(dump_path, sim, s.container_radius);
  ts.close();
  // The final state before the complete timeseries: a run directory with timeseries.csv has both.
  io::write_state((dir / "final.h5").string(), sim, toml);
  fs::rename(ts_partial, dir / "timeseries.csv");
  return out;
}

json results(const Scenario& s, const ParticleStore& bed, const fs::path& dir) {
  analysis::RecordColumns cols;
  cols.displacement = "rod_displacement_m";
  const analysis::ForceRecord rec = analysis::read_force_record((dir / "timeseries.csv").string(), cols);
  const double duration = rec.time_s.back() - rec.time_s.front();
  const double window = s.values.real("output.steady_window_fraction") * duration;
  const analysis::SteadyForce st = analysis::steady_force(rec, window);
  const double D = s.rod.effective_diameter();
  const auto pf = measure::packing_fractions(bed, s.container_radius, D, s.grain_diameter);
  const double n_hydro = std::numbers::pi * s.density * pf.phi_global * s.gravity * s.depth * s.depth * D / 2.0;
  std::size_t grains = 0;
  for (std::size_t i = 0; i < bed.size(); ++i) grains += bed.kinematic[i] ? 0 : 1;
  return {{"n_grains", grains},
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
          {"N_hydro_N", n_hydro},
          {"mu_hydro", n_hydro > 0 ? st.force_mean_N / n_hydro : 0.0},
          {"force_mean_rho_g_d3", st.force_mean_N / (s.density * s.gravity * 1e-9)}};
}

/// Threads, the output directory (validated input only reaches here), scenario.toml and a
/// run.json that says how the run started.
fs::path start_run_dir(const Scenario& s, const RunOptions& o, const steps::RunStart& start) {
  steps::set_threads(s, o);
  io::create_output_dir(o.out, o.force);
  const fs::path dir(o.out);
  io::write_file_atomic((dir / "scenario.toml").string(), steps::resolved_toml(s));
  steps::write_run_started(s, dir, start);
  return dir;
}

/// result.json and run.json once timeseries.csv and final.h5 are complete.
void finish(const Scenario& s, const Simulation& final_sim, const fs::path& dir, const steps::RunStart& start,
            const PullOutcome& po, std::uint64_t start_step) {
  const json res = results(s, io::read_state((dir / "bed.h5").string()).particles, dir);
  write_json(dir / "result.json", res);
  json run = provenance(s);
  const double ps = po.wall_s > 0 ? static_cast<double>(final_sim.particles().size()) *
                                        static_cast<double>(po.steps) / po.wall_s
                                  : 0.0;
  json resumes = json::array();
  if (fs::exists(dir / "run.json")) {
    const json old = json::parse(std::ifstream(dir / "run.json"), nullptr, false);
    if (old.is_object() && old.contains("resumes")) resumes = old["resumes"];
  }
  run.update({{"command", start.command}, {"status", "complete"}, {"started", start.started},
              {"finished", io::utc_now()}, {"wall_s", start.prep_wall_s + po.wall_s}, {"withdrawal_wall_s", po.wall_s},
              {"steps", final_sim.step_count() - start_step}, {"total_steps", final_sim.step_count()},
              {"particles", final_sim.particles().size()}, {"particle_steps_per_s", ps},
              {"neighbor_rebuilds", final_sim.neighbors().rebuild_count()}, {"peak_rss_bytes", io::peak_rss_bytes()},
              {"resumes", resumes}});
  write_json(dir / "run.json", run);
  fmt::print("withdrawal: {} steps in {:.1f} s ({:.3g} particle-steps/s); <F> = {:.4e} N, mu_hydro = {:.3f}, "
             "phi_global = {:.4f}; wrote {}\n",
             po.steps, po.wall_s, ps, res["force_mean_N"].get<double>(), res["mu_hydro"].get<double>(),
             res["phi_global"].get<double>(), dir.string());
}

}  // namespace

namespace steps {

void set_threads(const Scenario& s, const RunOptions& o) {
  const int t = o.threads > 0 ? o.threads : static_cast<int>(s.values.integer("simulation.threads"));
  if (t > 0) omp_set_num_threads(t);
}

std::string resolved_toml(const Scenario& s) { return scenario::render(s.values, true); }

void write_run_started(const Scenario& s, const fs::path& dir, const RunStart& start) {
  json run = provenance(s);
  run.update({{"command", start.command}, {"status", "running"}, {"started", start.started}});
  write_json(dir / "run.json", run);
}

json prepare_into(const Scenario& s, const fs::path& dir, Simulation* out_sim, const json& calibration) {
  scenario::PreparationReport rep;
  Progress progress;
  const auto t0 = Clock::now();
  Simulation sim = scenario::prepare_bed(s, &rep, [&](const char* phase, std::uint64_t done, const Simulation& sm) {
    progress.report(fmt::format("prepare/{}", phase), done, done + 1,
                    fmt::format("KE {:.3e} J, {} contacts", sm.kinetic_energy_translational(), sm.contact_count()));
  });
  const double wall = seconds_since(t0);
  const auto pf = measure::packing_fractions(sim.particles(), s.container_radius, s.rod.effective_diameter(),
                                             s.grain_diameter);
  json j = {{"grains_created", rep.grains_created}, {"grains_kept", rep.grains_kept}, {"rod_spheres", rep.rod_spheres},
            {"sediment_steps", rep.sediment_steps},   {"relax_blocks", rep.relax_blocks}, {"final_steps", rep.final_steps},
            {"settled", rep.settled},                 {"ke_translational_over_MgDg", rep.ke_translational_final},
            {"phi_global", pf.phi_global},            {"phi_core", pf.phi_core},
            {"surface_height_m", pf.surface_height},  {"static_force_N", scenario::withdrawal_force(sim)},
            {"wall_s", wall}};
  if (!calibration.is_null()) j["calibration"] = calibration;
  // preparation.json before bed.h5: a directory with bed.h5 has a complete preparation.
  write_json(dir / "preparation.json", j);
  io::write_state((dir / "bed.h5").string(), sim, resolved_toml(s));
  *out_sim = std::move(sim);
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
  finish(s, sim, dir, start, PullOutcome{}, sim.step_count() - s.withdrawal_steps);
}

}  // namespace steps

scenario::Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides) {
  if (file.empty()) return scenario::resolve(scenario::parse("", "embedded default", overrides), "embedded default");
  return scenario::resolve(scenario::parse_file(file, overrides), file);
}

void run_prepare(const Scenario& given, const RunOptions& o) {
  steps::set_threads(given, o);
  // An existing --out is refused (exit 1) before the calibration, which may take minutes.
  if (!o.force && fs::exists(o.out)) io::create_output_dir(o.out, false);
  const CalibratedScenario cal = calibrate_packing(given);  // may reject the target: before any output
  const Scenario& s = cal.scenario;
  const steps::RunStart start{"prepare", io::utc_now(), 0.0};
  const fs::path dir = start_run_dir(s, o, start);
  Simulation sim(SimulationConfig{}, ParticleStore{});
  const json prep = steps::prepare_into(s, dir, &sim, cal.record);
  json run = provenance(s);
  run.update({{"command", start.command}, {"status", "complete"}, {"started", start.started},
              {"finished", io::utc_now()}, {"wall_s", prep["wall_s"]}, {"steps", sim.step_count()},
              {"particles", sim.particles().size()}, {"neighbor_rebuilds", sim.neighbors().rebuild_count()},
              {"peak_rss_bytes", io::peak_rss_bytes()}});
  write_json(dir / "run.json", run);
  fmt::print("prepared {} grains: phi_global {:.4f}, phi_core {:.4f}; wrote {}\n", prep["grains_kept"].get<std::size_t>(),
             prep["phi_global"].get<double>(), prep["phi_core"].get<double>(), (dir / "bed.h5").string());
}

void run_experiment(const Scenario& given, const RunOptions& o) {
  steps::set_threads(given, o);
  // An existing --out is refused (exit 1) before the calibration, which may take minutes.
  if (!o.force && fs::exists(o.out)) io::create_output_dir(o.out, false);
  const CalibratedScenario cal = calibrate_packing(given);  // may reject the target: before any output
  const Scenario& s = cal.scenario;
  steps::RunStart start{"run", io::utc_now(), 0.0};
  const fs::path dir = start_run_dir(s, o, start);
  Simulation sim(SimulationConfig{}, ParticleStore{});
  const json prep = steps::prepare_into(s, dir, &sim, cal.record);
  start.prep_wall_s = prep["wall_s"].get<double>();
  steps::pull_into(s, sim, dir, start, nullptr);
}

void run_pull(const Scenario& s, const std::string& bed, const RunOptions& o) {
  io::SavedState state = io::read_state(bed);  // read before creating anything
  const steps::RunStart start{"pull", io::utc_now(), 0.0};
  const fs::path dir = start_run_dir(s, o, start);
  Simulation sim = io::restore(std::move(state), scenario::withdrawal_config(s));
  steps::pull_into(s, sim, dir, start, nullptr);
}

}  // namespace rodpull::app
