#include "rodpull/run/lammps_ids.hpp"
#include "rodpull/run/lammps_interop.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <utility>

#include <fmt/core.h>
#include <fmt/os.h>
#include <nlohmann/json.hpp>

#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"
#include "rodpull/core/version.hpp"
#include "rodpull/io/dump.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/io/lammps/contacts.hpp"
#include "rodpull/io/lammps/data.hpp"
#include "rodpull/io/lammps/experiment.hpp"
#include "rodpull/io/lammps/log.hpp"
#include "rodpull/io/state_h5.hpp"
#include "rodpull/run/columns.hpp"
#include "rodpull/run/results.hpp"
#include "rodpull/run/run_dir.hpp"
#include "rodpull/scenario/prepare.hpp"

namespace rodpull::run {
namespace fs = std::filesystem;
using nlohmann::json;
using scenario::Scenario;
namespace files = io::lammps_files;
using lammps::kLammpsIdShift;
using lammps::read_json;
using lammps::to_rodpull_ids;

namespace {

/// One line of rodforce.txt: step fx fy fz rod_displacement kinetic_energy normal_force rod_contacts (SI).
struct RecordRow {
  double fx = 0, fy = 0, fz = 0, dz = 0, ke = 0, fn = 0, contacts = 0;
};

void read_record(const fs::path& file, std::map<std::uint64_t, RecordRow>& rows) {
  std::ifstream in(file);
  if (!in) throw InputError("missing LAMMPS record " + file.string() + " (did the LAMMPS run start?)");
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream w(line);
    std::uint64_t step;
    RecordRow r;
    if (!(w >> step >> r.fx >> r.fy >> r.fz >> r.dz >> r.ke >> r.fn >> r.contacts))
      throw InputError(fmt::format("{}:{}: expected 'step fx fy fz dz ke normal_force rod_contacts', got '{}'",
                                   file.string(), line_no, line));
    rows[step] = r;
  }
}

const io::DumpColumns kDumpColumns{"f_fall", "c_stress"};

}  // namespace

LammpsImport read_lammps_import(const std::string& dir_in) {
  const fs::path dir(dir_in);
  if (!fs::exists(dir / files::manifest))
    throw InputError(dir_in + " is not a directory written by `rodpull export-lammps` (no " + files::manifest + ")");
  LammpsImport run;
  run.dir = dir_in;
  run.manifest = read_json(dir / files::manifest);
  if (run.manifest.contains("scenario_toml")) {
    std::ifstream in(dir / "scenario.toml");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text != run.manifest["scenario_toml"].get<std::string>()) {
      // Name the first key that changed, so the user sees what was edited.
      std::string changed = "its text";
      try {
        const scenario::Values now = scenario::parse(text, "scenario.toml");
        const scenario::Values then = scenario::parse(run.manifest["scenario_toml"].get<std::string>(), "manifest");
        for (const auto& [key, value] : then.all())
          if (scenario::render_value(now.all().at(key)) != scenario::render_value(value)) {
            changed = fmt::format("key '{}' = {}, exported as {}", key, scenario::render_value(now.all().at(key)),
                                  scenario::render_value(value));
            break;
          }
      } catch (const std::exception&) {
      }
      throw InputError(
          fmt::format("{}: differs from the scenario the deck was exported with ({}); the LAMMPS run "
                      "was made with that one: restore scenario.toml (its text is the manifest's "
                      "scenario_toml) or export again",
                      (dir / "scenario.toml").string(), changed));
    }
  }
  run.scenario =
      scenario::resolve(scenario::parse_file((dir / "scenario.toml").string()), (dir / "scenario.toml").string());
  const Scenario& s = run.scenario;
  run.log = io::read_lammps_log(dir / files::log);
  const auto start = io::marker_values(run.log, "withdrawal_start");
  const auto done = io::marker_values(run.log, "withdrawal_done");
  if (start.empty() || done.empty()) {
    std::string why = run.log.errors.empty() ? "" : " (" + run.log.errors.back() + ")";
    throw InputError(fmt::format("{}: the LAMMPS run did not finish its withdrawal{}; run it in {} with `lmp -in {}`",
                                 (dir / files::log).string(), why, dir_in, files::deck));
  }
  if (run.log.runs.empty()) throw InputError((dir / files::log).string() + ": no 'Loop time' line");
  run.steps = std::stoull(start[0]);
  // scenario.toml prints 10 digits; the deck ran with the exact time step, which the manifest keeps.
  run.dt = run.manifest.at("time_step_s").get<double>();
  const bool prepared = run.manifest.at("variant") == "scenario";
  run.start_step = run.manifest.at("start_step").get<std::uint64_t>();
  if (prepared) {
    const auto prep = io::marker_values(run.log, "prepared");
    if (prep.empty()) throw InputError((dir / files::log).string() + ": no 'RODPULL: prepared' line");
    run.start_step = std::stoull(prep[0]);
  }
  run.bed = read_lammps_data(dir / (prepared ? files::prepared : files::bed)).particles;
  to_rodpull_ids(run.bed);
  std::map<std::uint64_t, RecordRow> rows;
  read_record(dir / files::record, rows);
  read_record(dir / files::record_last, rows);
  if (rows.empty() || rows.begin()->first != 0 || rows.rbegin()->first != run.steps)
    throw InputError(fmt::format("{}: the record must run from step 0 to step {} (the withdrawal's length)",
                                 (dir / files::record).string(), run.steps));
  // The walls' wiggle: the scenario's vibration, its steps counted from the deck's step 0.
  Container box = scenario::withdrawal_config(s).container;
  box.vibration = s.vibration;
  for (const auto& [step, r] : rows) {
    scenario::Sample x;
    x.step = run.start_step + step;
    x.time = static_cast<double>(step) * run.dt;
    x.displacement = r.dz;
    x.depth = s.depth - r.dz;
    x.force = -r.fz;
    x.rod.normal_N = r.fn;
    x.kinetic_energy = r.ke;
    x.force_x = r.fx;
    x.force_y = r.fy;
    // The contact count comes as sum(dist)/ave(dist): an integer up to rounding.
    x.rod.contacts = static_cast<std::size_t>(std::max(0LL, std::llround(r.contacts)));
    const ContainerPose pose = box.pose_at(step, run.dt);
    x.container_displacement = box.displacement(pose);
    x.container_phase = Container::phase_in_period(pose);
    run.samples.push_back(x);
  }
  return run;
}

std::size_t for_each_lammps_frame(const LammpsImport& run,
                                  const std::function<void(const io::ParticleFrame&)>& on_frame) {
  const fs::path file = fs::path(run.dir) / files::dump;
  if (!fs::exists(file)) return 0;
  std::map<ParticleId, double> mass;
  for (std::size_t i = 0; i < run.bed.size(); ++i) mass[run.bed.id[i]] = run.bed.mass[i];
  std::size_t frames = 0;
  io::for_each_dump_frame(file, kDumpColumns, [&](const io::ParticleFrame& f) {
    io::ParticleFrame g = f;
    g.step += run.start_step;
    to_rodpull_ids(g.particles);
    for (std::size_t i = 0; i < g.particles.size(); ++i) {
      const auto it = mass.find(g.particles.id[i]);
      if (it == mass.end())
        throw InputError(fmt::format("{}: atom id {} at step {} is not in the bed", file.string(),
                                     g.particles.id[i] + kLammpsIdShift, f.step));
      g.particles.mass[i] = it->second;
    }
    on_frame(g);
    ++frames;
  });
  return frames;
}

namespace {

/// The field measurements of a LAMMPS run, by rodpull's code (the same FieldAccumulator as a
/// native withdrawal) from the deck's per-contact dumps (io/lammps/contacts.hpp): the static
/// reference and the map frames from the field dumps, N_jam of each timeseries row from the
/// rod-zone dumps. `check`: how well the contact forces reproduce LAMMPS's own stress/atom.
struct ImportedFields {
  std::unique_ptr<measure::FieldAccumulator> acc;
  std::map<std::uint64_t, double> n_jam;                         ///< by LAMMPS step
  std::map<std::uint64_t, measure::NJamBySplit> n_jam_by_split;  ///< by LAMMPS step
  std::map<std::uint64_t, measure::RodLoad> rod_load;            ///< the grain-rod contacts, by LAMMPS step
  json check;
};

/// Largest deviation allowed between LAMMPS's stress/atom pressure and the one of Eq. (3) with
/// its split from the dumped contact forces, relative to the frame's largest pressure: both sum
/// the same forces, so beyond rounding a deviation means a missing contact or normal forces that
/// are not those of LAMMPS's force pass.
constexpr double kStressAtomTolerance = 1e-9;

/// A field frame holds every particle, and every grain touching the rod lies in the rod zone
/// (whose per-row dumps must see all the rod's contacts).
void check_field_frame(const LammpsImport& run, const io::ContactFrame& f, double zone) {
  const ParticleStore& p = *f.particles;
  const fs::path dir(run.dir);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!f.present[i])
      throw InputError(fmt::format("{}: particle id {} is missing at step {} (LAMMPS lost it?)",
                                   (dir / files::field_atoms).string(), p.id[i] + kLammpsIdShift, f.step));
  for (const measure::PairForce& c : f.contacts.pairs) {
    if (p.kinematic[c.first] == p.kinematic[c.second]) continue;
    const std::uint32_t g = p.kinematic[c.first] ? c.second : c.first;
    if (std::hypot(p.x[g].x, p.x[g].y) >= zone)
      throw InputError(
          fmt::format("{}: grain id {} touches the rod at step {} outside the rod zone ({:.6g} m "
                      "from the axis): the per-row dumps miss its contact",
                      run.dir, p.id[g] + kLammpsIdShift, f.step, zone));
  }
}

/// The self-check against LAMMPS's own per-atom virial of the same forces: the largest deviation
/// of Eq. (3)'s pressure with LAMMPS's split from stress/atom, relative to the largest pressure.
double stress_atom_deviation(const io::ContactFrame& f, const Container& box) {
  measure::StressOptions as_lammps;
  as_lammps.split = measure::StressSplit::lammps;
  as_lammps.include_walls = false;
  as_lammps.include_kinetic = false;
  const ParticleStore& p = *f.particles;
  measure::ContactForces pairs_only;
  pairs_only.pairs = f.contacts.pairs;
  const auto pl = measure::particle_pressure(p, box, box.home(), pairs_only, as_lammps);  // no walls
  double scale = 0.0, dev = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    scale = std::max(scale, std::fabs(f.lammps_pressure[i]));
    dev = std::max(dev, std::fabs(pl[i] - f.lammps_pressure[i]));
  }
  return scale > 0.0 ? dev / scale : dev;
}

ImportedFields measure_fields(const LammpsImport& run) {
  const Scenario& s = run.scenario;
  const fs::path dir(run.dir);
  for (const char* f : {files::field_atoms, files::field_pairs, files::rod_atoms, files::rod_pairs})
    if (!fs::exists(dir / f))
      throw InputError(
          fmt::format("{}: no {} (the per-contact output of the field measurements): the deck was "
                      "written by an older rodpull; export and run it again",
                      run.dir, f));
  if (!run.manifest.contains("rod_zone_radius_m"))
    throw InputError(run.dir + "/" + files::manifest + ": no rod_zone_radius_m; export and run it again");
  const double zone = run.manifest.at("rod_zone_radius_m").get<double>();
  const measure::FieldSetup setup = field_setup(s, run.bed);
  Container box = scenario::withdrawal_config(s).container;
  // The deck's walls wiggle from its step 0, the withdrawal's first, as the scenario's vibration
  // (whose steps count from there).
  box.vibration = s.vibration;
  const auto pose_at = [&](std::uint64_t step) { return box.pose_at(step, run.dt); };
  const double mu = scenario::withdrawal_config(s).contact.mu;
  const io::LammpsContactLaw law{s.values.real("material.kn_pa"), s.values.real("material.gamma_n"), run.dt,
                                 s.mass_rule == KinematicMass::infinite};
  ImportedFields out;
  double worst_stress = 0.0, worst_half_step = 0.0;
  std::map<std::uint64_t, measure::RodLoad> full_rod_load;  // grain-rod contacts of the field frames
  std::size_t field_frames = 0;
  io::for_each_contact_frame(
      dir / files::field_atoms, dir / files::field_pairs, run.bed, kLammpsIdShift, law, true, {},
      [&](const io::ContactFrame& f) {
        const ParticleStore& p = *f.particles;
        check_field_frame(run, f, zone);
        const double rel = stress_atom_deviation(f, box);
        if (!(rel <= kStressAtomTolerance))
          throw InputError(
              fmt::format("{}: at step {} the contact forces of {} give pressures {:.3g} (relative) away "
                          "from LAMMPS's stress/atom (allowed {:.1g})",
                          run.dir, f.step, files::field_pairs, rel, kStressAtomTolerance));
        worst_stress = std::max(worst_stress, rel);
        worst_half_step = std::max(worst_half_step, f.max_half_step_effect);
        const auto pressure = measure::particle_pressure(p, box, pose_at(f.step), f.contacts, setup.stress);
        full_rod_load[f.step] = measure::rod_load(p, f.contacts.pairs, mu);
        if (!out.acc) {
          if (f.step != 0)
            throw InputError(fmt::format("{}: the first frame is at step {}; the static reference needs step 0",
                                         (dir / files::field_atoms).string(), f.step));
          out.acc = std::make_unique<measure::FieldAccumulator>(setup, p, pressure);
        } else {
          out.acc->frame(static_cast<double>(f.step) * run.dt, p, pressure);
        }
        ++field_frames;
      });
  if (!out.acc) throw InputError((dir / files::field_atoms).string() + ": no frames");

  std::map<std::uint64_t, double> dz;
  for (const scenario::Sample& x : run.samples) dz[x.step - run.start_step] = x.displacement;
  // The rod of the rod-zone frames: displaced as the record says, moving as fix move prescribes
  // (the deck's schedule: at rest up to withdrawal.rest_steps, then the pull speed), and at the
  // setup (step 0) with the data file's velocity.
  double bed_rod_vz = 0.0;
  for (std::size_t i = 0; i < run.bed.size(); ++i)
    if (run.bed.kinematic[i]) bed_rod_vz = run.bed.v[i].z;
  const std::size_t rod_frames = io::for_each_contact_frame(
      dir / files::rod_atoms, dir / files::rod_pairs, run.bed, kLammpsIdShift, law, false,
      [&](std::uint64_t step) {
        const auto it = dz.find(step);
        if (it == dz.end())
          throw InputError(fmt::format("{}: a frame at step {}, which is not a row of the rod-force record",
                                       (dir / files::rod_atoms).string(), step));
        const double vz = step == 0 ? bed_rod_vz : step > s.rest_steps ? s.pull_speed : 0.0;
        return io::RodPlacement{it->second, vz};
      },
      [&](const io::ContactFrame& f) {
        worst_half_step = std::max(worst_half_step, f.max_half_step_effect);
        const ParticleStore& p = *f.particles;
        const auto pressure = measure::particle_pressure(p, box, pose_at(f.step), f.contacts, setup.stress);
        out.n_jam[f.step] = out.acc->rod(p, pressure).n_jam;
        out.n_jam_by_split[f.step] = out.acc->n_jam_by_split(p, box, f.contacts);
        // The normal load from the force pass's normal forces (the record's sum is pair single()'s,
        // end-of-step); where a field frame has the same step, the zone must have all the rod's contacts.
        const measure::RodLoad load = measure::rod_load(p, f.contacts.pairs, mu);
        const auto full = full_rod_load.find(f.step);
        if (full != full_rod_load.end() &&
            (full->second.contacts != load.contacts ||
             std::fabs(full->second.normal_N - load.normal_N) > 1e-10 * full->second.normal_N))
          throw InputError(
              fmt::format("{}: at step {} the rod-zone dumps hold {} grain-rod contacts (normal load "
                          "{:.9e} N), the field dumps {} ({:.9e} N)",
                          run.dir, f.step, load.contacts, load.normal_N, full->second.contacts, full->second.normal_N));
        out.rod_load[f.step] = load;
      });
  for (const auto& [step, unused] : dz)
    if (!out.n_jam.contains(step))
      throw InputError(fmt::format("{}: no frame at step {}, a row of the rod-force record",
                                   (dir / files::rod_atoms).string(), step));
  // The rod zone is a dynamic group updated every rod_zone_update_every steps: each row's frame
  // must hold every grain-rod contact that LAMMPS counted over all pairs at that step.
  for (const scenario::Sample& x : run.samples) {
    const std::size_t in_zone = out.rod_load.at(x.step - run.start_step).contacts;
    if (in_zone != x.rod.contacts)
      throw InputError(fmt::format(
          "{}: at step {} the rod-zone dumps hold {} grain-rod contacts, the rod-force record {}: a grain reached "
          "the rod between two updates of the deck's rod zone (every {} steps); export again with --diagnostics full",
          run.dir, x.step - run.start_step, in_zone, x.rod.contacts, run.manifest.value("rod_zone_update_every", 1)));
  }
  out.check = {{"field_frames", field_frames},
               {"rod_frames", rod_frames},
               {"pressure_vs_stress_atom_max_relative", worst_stress},
               {"half_step_effect_max_relative", worst_half_step},
               {"convention",
                "pair normal forces by pair gran/hertz/history's normal law from the dumped state, "
                "with the force pass's (half-step) velocities, checked against LAMMPS's stress/atom; "
                "wall forces of fix wall/gran contacts; see io/lammps/contacts.hpp"}};
  return out;
}

}  // namespace

void import_lammps(const std::string& dir_in, const std::string& out, bool force) {
  const LammpsImport run = read_lammps_import(dir_in);  // read and checked before anything is written
  const Scenario& s = run.scenario;
  const ImportedFields fields = measure_fields(run);  // also before anything is written
  // The particle frames too, read once before anything is written (they are converted below): a
  // truncated dump or a non-finite value is refused now, not after result.json was written.
  const std::string dump_source = (fs::path(run.dir) / files::dump).string();
  const std::size_t frames_checked = for_each_lammps_frame(run, [&](const io::ParticleFrame& f) {
    io::validate_particles(f.particles, fmt::format("{} (step {})", dump_source, f.step));
  });
  const io::LammpsRun& pull = run.log.runs.back();  // the withdrawal is the deck's last run
  // The steady-force rule needs at least 2 samples in its last window, as for a scenario (a run
  // shortened with `-var steps 200` has 3): refused before anything is written.
  {
    const double fraction = s.values.real("output.steady_window_fraction");
    const auto needed = static_cast<std::size_t>(std::ceil(1.0 / std::max(fraction, 1e-12)) + 1.0);
    if (run.samples.size() < needed)
      throw InputError(
          fmt::format("{}: the LAMMPS run recorded {} sample(s) of the rod force ({} steps of the "
                      "withdrawal); allowed: at least {} (output.steady_window_fraction = {:.6g} needs "
                      "2 in its window): run the deck longer",
                      run.dir, run.samples.size(), run.steps, needed, fraction));
  }
  const std::string started = io::utc_now();
  io::create_output_dir(out, force);
  io::lock_run_dir(out);
  log::attach((fs::path(out) / "rodpull.log").string(), 1);
  const fs::path rd(out);
  io::write_file_atomic((rd / "scenario.toml").string(), scenario::render(s.values, true));
  const double force_unit = s.density * s.gravity * 1e-9;  // rho g d^3 with d = 1 mm, as `run`
  std::string ts = timeseries_header();
  for (scenario::Sample x : run.samples) {
    // The load from the dumps' forces; the contact count stays the record's (LAMMPS's own).
    const std::size_t contacts = x.rod.contacts;
    x.rod = fields.rod_load.at(x.step - run.start_step);
    x.rod.contacts = contacts;
    x.rod.sliding_known = false;
    ts += timeseries_row(
        {x, force_unit, fields.n_jam.at(x.step - run.start_step), fields.n_jam_by_split.at(x.step - run.start_step)});
  }
  io::write_file_atomic((rd / "timeseries.csv").string(), ts);
  const json res = run_results(s, run.bed, out, *fields.acc);
  io::write_file_atomic((rd / "result.json").string(), res.dump(2) + "\n");

  // Particle frames in rodpull's dump layout; pressure from LAMMPS's stress/atom (equal split).
  fs::create_directories(rd / "dumps");
  const std::string path = (rd / "dumps" / "withdrawal.dump").string();
  std::size_t frames = 0;
  {
    io::AppendFile o(path, true);
    frames = for_each_lammps_frame(run, [&](const io::ParticleFrame& f) {
      io::write_dump_frame(o, f.step, f.particles, io::frame_pressure(f), s.container_radius);
    });
    o.close();
  }
  if (frames != frames_checked)
    throw RunError(fmt::format("{}: {} frames when checked, {} when converted (changed meanwhile?)", dump_source,
                               frames_checked, frames));
  const double ps =
      pull.loop_time_s > 0 ? static_cast<double>(pull.atoms) * static_cast<double>(pull.steps) / pull.loop_time_s : 0.0;
  json rj = {{"version", version()},
             {"git_commit", git_commit()},
             {"compiler", compiler()},
             {"engine", "LAMMPS " + run.log.version},
             {"imported_from", fs::absolute(run.dir).string()},
             {"mpi_ranks", pull.procs},
             {"threads", 1},
             {"seed", s.values.integer("simulation.seed")},
             {"started", started},
             {"finished", io::utc_now()},
             {"wall_s", run.log.total_wall_s},
             {"withdrawal_wall_s", pull.loop_time_s},
             {"steps", run.steps},
             {"total_steps", run.start_step + run.steps},
             {"particles", pull.atoms},
             {"particle_steps_per_s", ps},
             {"neighbor_rebuilds", pull.neighbor_builds},
             {"dump_frames", frames},
             {"contact_forces", fields.check},
             {"not_carried", run.manifest.value("not_carried", json::array())}};
  io::write_file_atomic((rd / "run.json").string(), rj.dump(2) + "\n");
  log::summary(
      fmt::format("imported the LAMMPS run {} ({} steps, {} frames): <F> = {:.4e} N, mu_hydro = {:.3f}, "
                  "phi_global = {:.4f}; wrote {}",
                  run.dir, run.steps, frames, res["force_mean_N"].get<double>(), res["mu_hydro"].get<double>(),
                  res["phi_global"].get<double>(), out));
}

}  // namespace rodpull::run
