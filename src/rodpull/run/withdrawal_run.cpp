#include "rodpull/run/withdrawal_run.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <vector>

#include <fmt/core.h>
#include <omp.h>
#include <nlohmann/json.hpp>

#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"
#include "rodpull/core/stop.hpp"
#include "rodpull/io/fields_h5.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/io/frames.hpp"
#include "rodpull/measure/field_accumulator.hpp"
#include "rodpull/run/columns.hpp"
#include "rodpull/run/results.hpp"
#include "rodpull/run/resume.hpp"
#include "rodpull/scenario/withdraw.hpp"

namespace rodpull::run {
namespace fs = std::filesystem;
using nlohmann::json;
using scenario::Scenario;

namespace {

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
      throw RunError(
          fmt::format("overlap {:.3g} m (> 5% of the grain diameter) between particles {} and {} at step "
                      "{}; last good checkpoint: {}",
                      ov, p.id[i], p.id[j], sim.step_count(), last_checkpoint));
  }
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
  auto acc = std::make_unique<measure::FieldAccumulator>(field_setup(s, bed_with_forces.particles()), bed_with_forces);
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
  /// Of wall_s: the steps, then each observer's share, in the loop's order (run.json
  /// "withdrawal_phases_s"), so that the cost of the outputs is measured in the user's run.
  std::vector<std::pair<std::string, double>> phases;
  std::uint64_t steps = 0;  ///< steps of the phase done by this process
  std::unique_ptr<measure::FieldAccumulator> fields;
};

/// What reads the state after a withdrawal step: when it is due (from the steps done), whether it
/// reads the pairs' results (then the step before it keeps them), and what it does.
struct Observer {
  const char* name;
  std::function<bool(std::uint64_t done)> due;
  bool reads_pairs;
  std::function<void(std::uint64_t done)> observe;
};

/// The checkpoint of withdrawal step c.done: the field averages beside it (named by the step, so
/// the two always belong together), then the state; older field states are removed.
void write_checkpoint(const fs::path& dir, const Simulation& sim, const measure::FieldAccumulator& fields,
                      const std::string& toml, const io::WithdrawalCheckpoint& c) {
  io::write_field_state(field_state_path(dir, c.done).string(), fields);
  io::write_state(checkpoint_path(dir).string(), sim, toml, &c);
  for (const auto& e : fs::directory_iterator(dir / "checkpoints")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fields_state-", 0) == 0 && e.path() != field_state_path(dir, c.done)) fs::remove(e.path());
  }
}

PullOutcome withdraw(const Scenario& s, Simulation& sim, const fs::path& dir, const io::WithdrawalCheckpoint* from) {
  fs::create_directories(dir / "dumps");
  fs::create_directories(dir / "checkpoints");
  const fs::path ts_partial = dir / "timeseries.csv.partial";
  const std::string dump_path = (dir / "dumps" / "withdrawal.dump").string();
  const std::string ckpt_path = checkpoint_path(dir).string();
  // A resumed run cuts its outputs back to the checkpoint; the rows and frames after it are
  // written again, identically.
  if (from != nullptr)
    resume_outputs(ts_partial, dump_path, *from);
  else
    fs::remove(dump_path);
  io::AppendFile ts(ts_partial.string(), from == nullptr);
  if (from == nullptr) ts.write(timeseries_header());
  // The paper's force unit rho g d^3 with its length unit d = 1 mm (an extra, dimensionless column).
  const double force_unit = s.density * s.gravity * 1e-9;
  scenario::Withdrawal w(s, sim,
                         from != nullptr ? scenario::WithdrawalProgress{from->start_step, from->done}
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
  if (from != nullptr)
    frames.keep_until(sim.step_count());
  else
    frames.remove_all();
  auto write_sample = [&](const Simulation& measured) {
    const scenario::Sample x = w.sample();
    const auto [n_jam, by_split] = fields->n_jam_all(measured);
    ts.write(timeseries_row({x, force_unit, n_jam, by_split}));
    return x;
  };
  if (from == nullptr) {
    frames.write(*bed);
    write_sample(*bed);
  }
  bed.reset();
  Progress progress;
  const auto t0 = Clock::now();
  const std::string toml = resolved_toml(s);
  // What reads the state after `done` steps, in this order. A step stores the pairs' results
  // only when an observer that reads them is due after it (or a signal asks for a checkpoint):
  // the engine learns from this list what to keep.
  bool stop = false;  // a signal arrived and the pairs' results of this step are there
  const std::vector<Observer> observers{
      {"timeseries row", [&](std::uint64_t d) { return d % every == 0 || d >= s.withdrawal_steps; }, true,
       [&](std::uint64_t d) {
         const scenario::Sample x = write_sample(sim);
         numerical_guard(sim, s, last_ckpt);
         progress.report("withdrawal", d, s.withdrawal_steps,
                         fmt::format("t {:.4g} s, dz {:.3e} m, F {:.4e} N", x.time, x.displacement, x.force));
       }},
      {"field frame", [&](std::uint64_t d) { return d % field_every == 0; }, true,
       [&](std::uint64_t d) { fields->frame(static_cast<double>(d) * sim.config().dt, sim); }},
      {"dump frame", [&](std::uint64_t d) { return dump_every > 0 && d % dump_every == 0; }, true,
       [&](std::uint64_t) { frames.write(sim); }},
      {"checkpoint", [&](std::uint64_t d) { return (ckpt_every > 0 && d % ckpt_every == 0) || stop; }, true,
       [&](std::uint64_t d) {
         ts.flush();
         write_checkpoint(dir, sim, *fields, toml, checkpoint_of(w.progress().start_step, d, ts_partial, dump_path));
         last_ckpt = ckpt_path;
       }},
  };
  const auto pairs_needed = [&](std::uint64_t d) {
    return stop_signal() != 0 || std::any_of(observers.begin(), observers.end(),
                                             [&](const Observer& o) { return o.reads_pairs && o.due(d); });
  };
  std::vector<double> observer_s(observers.size(), 0.0);
  double step_s = 0.0;
  while (!w.finished()) {
    auto tick = Clock::now();
    w.step(pairs_needed(w.progress().done + 1) ? PairResults::store : PairResults::skip);
    const std::uint64_t done = w.progress().done;
    // A signal during a step that skipped the pairs' forces stops after the next one, which
    // stores them for the checkpoint.
    stop = stop_signal() != 0 && sim.pair_results_current();
    const auto stepped = Clock::now();
    step_s += std::chrono::duration<double>(stepped - tick).count();
    tick = stepped;
    for (std::size_t k = 0; k < observers.size(); ++k) {
      if (!observers[k].due(done)) continue;
      observers[k].observe(done);
      const auto now = Clock::now();
      observer_s[k] += std::chrono::duration<double>(now - tick).count();
      tick = now;
    }
    if (stop)
      throw RunError(
          fmt::format("interrupted by signal {} at step {}; checkpoint written to {} (continue with "
                      "`rodpull resume {}`)",
                      stop_signal().load(), sim.step_count(), ckpt_path, dir.string()));
  }
  PullOutcome out;
  out.wall_s = seconds_since(t0);
  out.phases.emplace_back("steps", step_s);
  for (std::size_t k = 0; k < observers.size(); ++k) out.phases.emplace_back(observers[k].name, observer_s[k]);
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

/// result.json and run.json once timeseries.csv and final.h5 are complete.
void finish(const Scenario& s, const Simulation& final_sim, const fs::path& dir, const RunStart& start,
            const PullOutcome& po, std::uint64_t start_step) {
  const json res = run_results(s, io::read_state((dir / "bed.h5").string()).particles, dir, *po.fields);
  write_json(dir / "result.json", res);
  json run = provenance(s);
  const double ps = po.wall_s > 0
                        ? static_cast<double>(final_sim.particles().size()) * static_cast<double>(po.steps) / po.wall_s
                        : 0.0;
  json phases = json::object();
  for (const auto& [name, seconds] : po.phases) phases[name] = seconds;
  json resumes = json::array();
  if (fs::exists(dir / "run.json")) {
    const json old = json::parse(std::ifstream(dir / "run.json"), nullptr, false);
    if (old.is_object() && old.contains("resumes")) resumes = old["resumes"];
    if (old.is_object() && old.contains("bed_source")) run["bed_source"] = old["bed_source"];
  }
  run.update({{"command", start.command},
              {"status", "complete"},
              {"started", start.started},
              {"finished", io::utc_now()},
              {"wall_s", start.prep_wall_s + po.wall_s},
              {"withdrawal_wall_s", po.wall_s},
              {"withdrawal_phases_s", phases},
              {"steps", final_sim.step_count() - start_step},
              {"total_steps", final_sim.step_count()},
              {"particles", final_sim.particles().size()},
              {"particle_steps_per_s", ps},
              {"neighbor_rebuilds", final_sim.neighbors().rebuild_count()},
              {"peak_rss_bytes", io::peak_rss_bytes()},
              {"resumes", resumes}});
  write_json(dir / "run.json", run);
  log::summary(
      fmt::format("withdrawal: {} steps in {:.1f} s ({:.3g} particle-steps/s); <F> = {:.4e} N, mu_hydro = {:.3f}, "
                  "phi_global = {:.4f}; wrote {}",
                  po.steps, po.wall_s, ps, res["force_mean_N"].get<double>(), res["mu_hydro"].get<double>(),
                  res["phi_global"].get<double>(), dir.string()));
  const auto num = [](const json& j) { return j.is_number() ? j.get<double>() : std::nan(""); };
  log::summary(fmt::format(
      "jamming: N_jam = {:.4e} N, N_direct = {:.4e} N, mu_jam = {:.3f}, mu_direct = {:.3f}, jammed radius = "
      "{:.3g} m ({} depths), steady window {}",
      num(res["N_jam_N"]), num(res["N_direct_N"]), num(res["mu_jam"]), num(res["mu_direct"]), num(res["jam_radius_m"]),
      res["jam_depths_found"].get<std::size_t>(), res["steady_verdict"].get<std::string>()));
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

}  // namespace rodpull::run
