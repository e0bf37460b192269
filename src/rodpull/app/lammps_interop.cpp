#include "rodpull/app/lammps_interop.hpp"

#include <cerrno>
#include <cstring>
#include <algorithm>
#include <cmath>
#include <cstdio>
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

#include "rodpull/app/experiment.hpp"
#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"
#include "rodpull/core/version.hpp"
#include "rodpull/io/dump.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/io/lammps_contacts.hpp"
#include "rodpull/io/lammps_data.hpp"
#include "rodpull/io/lammps_experiment.hpp"
#include "rodpull/io/lammps_log.hpp"
#include "rodpull/io/state_h5.hpp"
#include "rodpull/scenario/prepare.hpp"

namespace rodpull::app {
namespace fs = std::filesystem;
using nlohmann::json;
using scenario::Scenario;
namespace files = io::lammps_files;

bool is_hdf5_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::string(sig, 8) == std::string("\x89HDF\r\n\x1a\n", 8);
}

namespace {

/// LAMMPS ids start at 1, rodpull's at 0: rodpull id = LAMMPS id - 1 everywhere (a uniform shift
/// keeps the order of every pair's ids, hence the orientation of its history), so rodpull's dumps
/// (which print id + 1) and LAMMPS's name each particle alike.
constexpr ParticleId kLammpsIdShift = 1;

void to_rodpull_ids(ParticleStore& p) {
  for (ParticleId& id : p.id) id -= kLammpsIdShift;
}

/// A LAMMPS data file checked against the scenario: the bed LAMMPS and rodpull both start from.
LammpsData read_data_bed(const Scenario& s, const std::string& path) {
  if (!fs::exists(path)) throw InputError("bed file " + path + ": " + std::strerror(ENOENT));
  LammpsData data = read_lammps_data(path);
  const ParticleStore& p = data.particles;
  io::validate_particles(p, path);
  std::size_t grains = 0, rods = 0;
  double rod_bottom = std::numeric_limits<double>::infinity();
  const double r_rod = 0.5 * s.rod.sphere_diameter;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kinematic[i]) {
      ++rods;
      rod_bottom = std::min(rod_bottom, p.x[i].z - p.radius[i]);
      if (std::fabs(p.radius[i] - r_rod) > 1e-9 * r_rod)
        throw InputError(fmt::format("{}: rod sphere id {} has diameter {:.9g} m, but the scenario's "
                                     "rod.sphere_diameter_m = {:.9g} m",
                                     path, p.id[i], 2.0 * p.radius[i], s.rod.sphere_diameter));
      continue;
    }
    ++grains;
    const double rxy = std::hypot(p.x[i].x, p.x[i].y);
    if (rxy > s.container_radius || p.x[i].z < 0.0)
      throw InputError(fmt::format("{}: grain id {} at (r = {:.6g} m, z = {:.6g} m) lies outside the scenario's "
                                   "container (container.diameter_m = {:.6g} m, floor at z = 0): the container is "
                                   "not in a data file; set container.diameter_m to the bed's",
                                   path, p.id[i], rxy, p.x[i].z, 2.0 * s.container_radius));
  }
  if (grains == 0 || rods == 0)
    throw InputError(fmt::format("{}: a bed needs grains (type 1) and rod spheres (type 2); found {} and {}", path,
                                 grains, rods));
  const double bottom = s.fill_height - s.depth;
  if (std::fabs(rod_bottom - bottom) > 1e-6 * s.rod.sphere_diameter)
    throw InputError(fmt::format("{}: the rod's lowest point is at z = {:.9g} m, but the scenario puts it at "
                                 "container.fill_height_m - rod.depth_m = {:.9g} m; set rod.depth_m = {:.9g} "
                                 "(depth and N_hydro are computed from it)",
                                 path, rod_bottom, bottom, s.fill_height - rod_bottom));
  to_rodpull_ids(data.particles);
  return data;
}

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read " + path.string() + ": " + std::strerror(errno));
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path.string() + ": not valid JSON: " + e.what());
  }
}

/// Box of the data file: the container, the floor and room above the highest particle for the
/// rod to be pulled out completely (with boundary f f f LAMMPS loses any atom leaving it).
LammpsBox export_box(const Scenario& s, const ParticleStore& p) {
  const double margin = 5.0 * s.grain_diameter;
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.x[i].z + p.radius[i]);
  const double half = s.container_radius + margin;
  return {{-half, -half, -margin}, {half, half, top + s.depth + margin}};
}

/// Radius about the axis inside which every grain touching the rod has its centre: the rod's
/// reach plus the largest grain radius, plus a margin of at least the skin (the deck's per-row
/// contact zone: with MPI, a grain entering it is seen by the other ranks only from the next
/// reneighbouring on, which comes before it can move a skin/2 further).
double rod_zone_radius(const ParticleStore& p, double skin) {
  double reach = 0.0, largest = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kinematic[i]) reach = std::max(reach, std::hypot(p.x[i].x, p.x[i].y) + p.radius[i]);
    else largest = std::max(largest, p.radius[i]);
  }
  return reach + largest + std::max(0.1 * largest, skin);
}

}  // namespace

/// The keys that shape a bed and that a withdrawal from it must share: a withdrawal with another
/// depth, container or grain size than its bed measures something else than it says (a rod
/// "5 mm deep" in a bed prepared 15 mm deep gave mu_hydro 2.1 instead of 0.23).
constexpr const char* kBedKeys[] = {
    "container.diameter_m", "container.fill_height_m", "grains.diameter_m", "grains.polydispersity",
    "grains.distribution",  "material.density_kg_m3", "rod.depth_m",       "rod.above_m",
    "rod.ring_diameter_m",  "rod.ring_spacing_m",     "rod.sphere_diameter_m", "rod.spheres_per_ring"};

/// A bed.h5 against the scenario of the withdrawal: the keys of its own scenario, and its grains
/// inside the container. InputError naming the key, both values and what is allowed.
void check_bed_against_scenario(const Scenario& s, const io::SavedState& bed, const std::string& path) {
  if (!bed.scenario_toml.empty()) {
    const scenario::Values own = scenario::parse(bed.scenario_toml, path + " (its scenario)");
    for (const char* key : kBedKeys) {
      const std::string a = scenario::render_value(own.all().at(key)), b = scenario::render_value(s.values.all().at(key));
      if (a != b)
        throw InputError(fmt::format("{}: key '{}' = {} in the scenario, but the bed was prepared with {}; allowed: {} "
                                     "(withdraw with the bed's own scenario.toml, or prepare a bed for this one)",
                                     s.source, key, b, path, a, a));
    }
  }
  const ParticleStore& p = bed.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kinematic[i]) continue;
    const double rxy = std::hypot(p.x[i].x, p.x[i].y);
    // Centres, as for a data file: a grain pressed into the floor or the wall overlaps it by up
    // to a few per cent of its radius in a deep bed (the paper's bed: 34 um at the floor's edge).
    if (rxy > s.container_radius || p.x[i].z < 0.0)
      throw InputError(fmt::format("{}: grain id {} at (r = {:.6g} m, z = {:.6g} m) lies outside the scenario's "
                                   "container (container.diameter_m = {:.6g} m, floor at z = 0)",
                                   path, p.id[i], rxy, p.x[i].z, 2.0 * s.container_radius));
  }
}

Simulation load_bed(const Scenario& s, const std::string& path) {
  if (is_hdf5_file(path)) {
    io::SavedState bed = io::read_state(path);
    check_bed_against_scenario(s, bed, path);
    return io::restore(std::move(bed), scenario::withdrawal_config(s));
  }
  LammpsData data = read_data_bed(s, path);
  Simulation sim(scenario::withdrawal_config(s), std::move(data.particles));
  // As LAMMPS's setup: pair list and forces at the file's state, springs at zero, not advanced.
  sim.setup();
  return sim;
}

Simulation load_deposited_bed(const Scenario& s, const std::string& path) {
  if (is_hdf5_file(path))
    throw InputError(path + " is a bed.h5, already prepared: `prepare --bed` relaxes a LAMMPS data file");
  LammpsData data = read_data_bed(s, path);
  SimulationConfig cfg = scenario::withdrawal_config(s);
  cfg.dt = s.dt * s.values.real("preparation.time_step_factor");
  cfg.skin = s.values.real("preparation.skin_m");
  Simulation sim(cfg, std::move(data.particles));
  sim.setup();
  return sim;
}

void export_lammps(const ExportRequest& rq) {
  // Everything is read and checked before the directory is created.
  Scenario s;
  std::string bed = rq.bed;
  std::string scenario_source;
  if (!rq.input.empty() && is_hdf5_file(rq.input)) {
    if (!bed.empty()) throw InputError("give either a bed (BED.h5) or a scenario with --bed, not both");
    bed = rq.input;
  } else if (!rq.input.empty() && !fs::exists(rq.input)) {
    throw InputError("input " + rq.input + ": " + std::strerror(ENOENT) + " (expected SCENARIO.toml or BED.h5)");
  }
  json not_carried = json::array();
  ParticleStore particles;
  std::uint64_t start_step = 0;
  std::string variant;
  if (!bed.empty() && is_hdf5_file(bed)) {
    io::SavedState st = io::read_state(bed);
    if (st.withdrawal.has_value())
      throw InputError(bed + " is a checkpoint taken during a withdrawal; export a bed (bed.h5 of prepare or run)");
    s = rq.input == bed ? scenario::resolve(scenario::parse(st.scenario_toml, bed + " (its scenario)", rq.sets),
                                            bed + " (its scenario)")
                        : load_scenario(rq.input, rq.sets);
    if (norm(st.motion.velocity) != 0.0)
      throw InputError(bed + ": the rod is moving in this state; export a bed with the rod at rest");
    std::size_t springs = 0, wall_springs = 0;
    for (const auto& h : st.history) springs += norm(h.shear) != 0.0 ? 1 : 0;
    for (std::size_t i = 0; i < st.shear_side.size(); ++i)
      wall_springs += (norm(st.shear_side[i]) != 0.0 ? 1 : 0) + (norm(st.shear_floor[i]) != 0.0 ? 1 : 0);
    if (springs + wall_springs > 0)
      not_carried.push_back(fmt::format(
          "contact history: {} pair and {} wall tangential springs of {} are not expressible in a LAMMPS data file "
          "(only LAMMPS's own binary restarts hold them); LAMMPS starts the withdrawal with zero springs, exactly as "
          "`rodpull pull --bed {}/{}` does",
          springs, wall_springs, bed, rq.out, files::bed));
    particles = std::move(st.particles);
    start_step = st.step;
    variant = "bed";
  } else if (!bed.empty()) {
    s = load_scenario(rq.input, rq.sets);
    particles = std::move(read_data_bed(s, bed).particles);
    variant = "bed";
  } else {
    s = load_scenario(rq.input, rq.sets);
    scenario::PreparationReport rep;
    particles = scenario::initial_state(s, &rep).particles();
    variant = "scenario";
  }
  const bool prepare = variant == "scenario";
  const double rod_zone = rod_zone_radius(particles, s.skin);
  const std::string deck = io::lammps_experiment_deck(s, prepare, rod_zone);  // throws for what LAMMPS cannot express
  const LammpsBox box = export_box(s, particles);
  if (prepare) {
    not_carried.push_back(
        "the preparation is rodpull's protocol run by LAMMPS from the same poured grains; every phase boundary is a "
        "new LAMMPS `run` (a setup force evaluation), so the prepared bed is statistically, not bitwise, rodpull's");
  }

  io::create_output_dir(rq.out, false);
  const fs::path dir(rq.out);
  const std::string data_name = prepare ? files::initial : files::bed;
  write_lammps_data(dir / data_name, particles, box,
                        fmt::format("rodpull export-lammps of {}", bed.empty() ? s.source : bed), kLammpsIdShift);
  io::write_file_atomic((dir / files::deck).string(), deck);
  const std::string scenario_text = scenario::render(s.values, true);
  io::write_file_atomic((dir / "scenario.toml").string(), scenario_text);
  std::size_t grains = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) grains += particles.kinematic[i] ? 0 : 1;
  const json manifest = {
      {"written_by", fmt::format("rodpull {} (commit {})", version(), git_commit())},
      {"exported", io::utc_now()},
      {"variant", variant},
      {"scenario", s.source},
      // The scenario the deck was made from: import-lammps interprets the run with it, so an
      // edited scenario.toml beside the run is refused rather than read.
      {"scenario_toml", scenario_text},
      {"bed", bed},
      {"data_file", data_name},
      {"deck", files::deck},
      {"start_step", start_step},
      {"particles", particles.size()},
      {"grains", grains},
      {"rod_spheres", particles.size() - grains},
      {"withdrawal_steps", s.withdrawal_steps},
      {"time_step_s", s.dt},
      {"rod_mass_rule", s.values.text("rod.mass_rule")},
      {"rod_zone_radius_m", rod_zone},
      {"not_carried", not_carried},
      {"run", {fmt::format("cd {} && lmp -in {}", rq.out, files::deck),
               fmt::format("cd {} && mpirun -np 2 lmp -in {}", rq.out, files::deck)}},
      {"import", fmt::format("rodpull import-lammps {} --out RUNDIR", rq.out)}};
  io::write_file_atomic((dir / files::manifest).string(), manifest.dump(2) + "\n");
  fmt::print("exported {} ({} particles, {} withdrawal steps{}) to {}\n", bed.empty() ? s.source : bed,
             particles.size(), s.withdrawal_steps, prepare ? ", preparation included" : "", rq.out);
  for (const auto& n : not_carried) fmt::print(stderr, "rodpull: note: {}\n", n.get<std::string>());
  fmt::print("run:    cd {} && lmp -in {}   (or mpirun -np N lmp -in {}; -var steps N to change the length)\n",
             rq.out, files::deck, files::deck);
  fmt::print("import: rodpull import-lammps {} --out RUNDIR\n", rq.out);
}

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
      throw InputError(fmt::format("{}: differs from the scenario the deck was exported with ({}); the LAMMPS run "
                                   "was made with that one: restore scenario.toml (its text is the manifest's "
                                   "scenario_toml) or export again",
                                   (dir / "scenario.toml").string(), changed));
    }
  }
  run.scenario = scenario::resolve(scenario::parse_file((dir / "scenario.toml").string()),
                                   (dir / "scenario.toml").string());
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
  for (const auto& [step, r] : rows) {
    scenario::Sample x;
    x.step = run.start_step + step;
    x.time = static_cast<double>(step) * run.dt;
    x.displacement = r.dz;
    x.depth = s.depth - r.dz;
    x.force = -r.fz;
    x.normal_force = r.fn;
    x.kinetic_energy = r.ke;
    x.force_x = r.fx;
    x.force_y = r.fy;
    // The contact count comes as sum(dist)/ave(dist): an integer up to rounding.
    x.rod_contacts = static_cast<std::size_t>(std::max(0LL, std::llround(r.contacts)));
    run.samples.push_back(x);
  }
  return run;
}

std::size_t for_each_lammps_frame(const LammpsImport& run, const std::function<void(const io::ParticleFrame&)>& on_frame) {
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
/// native withdrawal) from the deck's per-contact dumps (io/lammps_contacts.hpp): the static
/// reference and the map frames from the field dumps, N_jam of each timeseries row from the
/// rod-zone dumps. `check`: how well the contact forces reproduce LAMMPS's own stress/atom.
struct ImportedFields {
  std::unique_ptr<measure::FieldAccumulator> acc;
  std::map<std::uint64_t, double> n_jam;        ///< by LAMMPS step
  std::map<std::uint64_t, measure::NJamBySplit> n_jam_by_split;  ///< by LAMMPS step
  std::map<std::uint64_t, double> normal_load;  ///< sum of |F_n| of the grain-rod contacts, by LAMMPS step [N]
  json check;
};

/// Largest deviation allowed between LAMMPS's stress/atom pressure and the one of Eq. (3) with
/// its split from the dumped contact forces, relative to the frame's largest pressure: both sum
/// the same forces, so beyond rounding a deviation means a missing contact or normal forces that
/// are not those of LAMMPS's force pass.
constexpr double kStressAtomTolerance = 1e-9;

/// The grain-rod contacts of a frame: their number and the sum of |F_n|, as rodpull's Withdrawal
/// sums the normal load on the rod (scenario/withdraw.cpp).
std::pair<std::size_t, double> rod_normal_load(const ParticleStore& p, const measure::ContactForces& c) {
  std::size_t n = 0;
  double load = 0.0;
  for (const measure::PairForce& f : c.pairs) {
    if (p.kinematic[f.first] == p.kinematic[f.second]) continue;
    const Vec3 del = p.x[f.first] - p.x[f.second];
    load += std::fabs(dot(f.force, del)) / norm(del);
    ++n;
  }
  return {n, load};
}

ImportedFields measure_fields(const LammpsImport& run) {
  const Scenario& s = run.scenario;
  const fs::path dir(run.dir);
  for (const char* f : {files::field_atoms, files::field_pairs, files::rod_atoms, files::rod_pairs})
    if (!fs::exists(dir / f))
      throw InputError(fmt::format("{}: no {} (the per-contact output of the field measurements): the deck was "
                                   "written by an older rodpull; export and run it again",
                                   run.dir, f));
  if (!run.manifest.contains("rod_zone_radius_m"))
    throw InputError(run.dir + "/" + files::manifest + ": no rod_zone_radius_m; export and run it again");
  const double zone = run.manifest.at("rod_zone_radius_m").get<double>();
  const measure::FieldSetup setup = field_setup(s, run.bed);
  const Container box = scenario::withdrawal_config(s).container;
  const io::LammpsContactLaw law{s.values.real("material.kn_pa"), s.values.real("material.gamma_n"), run.dt,
                                 s.mass_rule == KinematicMass::infinite};
  measure::StressOptions as_lammps;
  as_lammps.split = measure::StressSplit::lammps;
  as_lammps.include_walls = false;
  as_lammps.include_kinetic = false;

  ImportedFields out;
  double worst_stress = 0.0, worst_half_step = 0.0;
  std::map<std::uint64_t, std::pair<std::size_t, double>> full_rod_load;  // grain-rod contacts of the field frames
  std::size_t field_frames = 0;
  io::for_each_contact_frame(
      dir / files::field_atoms, dir / files::field_pairs, run.bed, kLammpsIdShift, law, true, {},
      [&](const io::ContactFrame& f) {
        const ParticleStore& p = *f.particles;
        for (std::size_t i = 0; i < p.size(); ++i)
          if (!f.present[i])
            throw InputError(fmt::format("{}: particle id {} is missing at step {} (LAMMPS lost it?)",
                                         (dir / files::field_atoms).string(), p.id[i] + kLammpsIdShift, f.step));
        for (const measure::PairForce& c : f.contacts.pairs) {
          if (p.kinematic[c.first] == p.kinematic[c.second]) continue;
          const std::uint32_t g = p.kinematic[c.first] ? c.second : c.first;
          if (std::hypot(p.x[g].x, p.x[g].y) >= zone)
            throw InputError(fmt::format("{}: grain id {} touches the rod at step {} outside the rod zone ({:.6g} m "
                                         "from the axis): the per-row dumps miss its contact",
                                         run.dir, p.id[g] + kLammpsIdShift, f.step, zone));
        }
        // Self-check against LAMMPS's own per-atom virial of the same forces.
        measure::ContactForces pairs_only;
        pairs_only.pairs = f.contacts.pairs;
        const auto pl = measure::particle_pressure(p, box, pairs_only, as_lammps);
        double scale = 0.0, dev = 0.0;
        for (std::size_t i = 0; i < p.size(); ++i) {
          scale = std::max(scale, std::fabs(f.lammps_pressure[i]));
          dev = std::max(dev, std::fabs(pl[i] - f.lammps_pressure[i]));
        }
        const double rel = scale > 0.0 ? dev / scale : dev;
        if (!(rel <= kStressAtomTolerance))
          throw InputError(fmt::format("{}: at step {} the contact forces of {} give pressures {:.3g} (relative) away "
                                       "from LAMMPS's stress/atom (allowed {:.1g})",
                                       run.dir, f.step, files::field_pairs, rel, kStressAtomTolerance));
        worst_stress = std::max(worst_stress, rel);
        worst_half_step = std::max(worst_half_step, f.max_half_step_effect);
        const auto pressure = measure::particle_pressure(p, box, f.contacts, setup.stress);
        full_rod_load[f.step] = rod_normal_load(p, f.contacts);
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
        const auto pressure = measure::particle_pressure(p, box, f.contacts, setup.stress);
        out.n_jam[f.step] = out.acc->rod(p, pressure).n_jam;
        out.n_jam_by_split[f.step] = out.acc->n_jam_by_split(p, box, f.contacts);
        // The normal load from the force pass's normal forces (the record's sum is pair single()'s,
        // end-of-step); where a field frame has the same step, the zone must have all the rod's contacts.
        const auto [contacts, load] = rod_normal_load(p, f.contacts);
        const auto full = full_rod_load.find(f.step);
        if (full != full_rod_load.end() &&
            (full->second.first != contacts || std::fabs(full->second.second - load) > 1e-10 * full->second.second))
          throw InputError(fmt::format("{}: at step {} the rod-zone dumps hold {} grain-rod contacts (normal load "
                                       "{:.9e} N), the field dumps {} ({:.9e} N)",
                                       run.dir, f.step, contacts, load, full->second.first, full->second.second));
        out.normal_load[f.step] = load;
      });
  for (const auto& [step, unused] : dz)
    if (!out.n_jam.contains(step))
      throw InputError(fmt::format("{}: no frame at step {}, a row of the rod-force record",
                                   (dir / files::rod_atoms).string(), step));
  out.check = {{"field_frames", field_frames},
               {"rod_frames", rod_frames},
               {"pressure_vs_stress_atom_max_relative", worst_stress},
               {"half_step_effect_max_relative", worst_half_step},
               {"convention", "pair normal forces by pair gran/hertz/history's normal law from the dumped state, "
                              "with the force pass's (half-step) velocities, checked against LAMMPS's stress/atom; "
                              "wall forces of fix wall/gran contacts; see io/lammps_contacts.hpp"}};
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
      throw InputError(fmt::format("{}: the LAMMPS run recorded {} sample(s) of the rod force ({} steps of the "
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
    x.normal_force = fields.normal_load.at(x.step - run.start_step);
    ts += timeseries_row(x, force_unit, fields.n_jam.at(x.step - run.start_step),
                         fields.n_jam_by_split.at(x.step - run.start_step));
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
  const double ps = pull.loop_time_s > 0 ? static_cast<double>(pull.atoms) * static_cast<double>(pull.steps) /
                                               pull.loop_time_s
                                         : 0.0;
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
  log::summary(fmt::format("imported the LAMMPS run {} ({} steps, {} frames): <F> = {:.4e} N, mu_hydro = {:.3f}, "
                           "phi_global = {:.4f}; wrote {}",
                           run.dir, run.steps, frames, res["force_mean_N"].get<double>(), res["mu_hydro"].get<double>(),
                           res["phi_global"].get<double>(), out));
}

}  // namespace rodpull::app
