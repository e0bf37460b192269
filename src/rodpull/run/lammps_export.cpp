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

bool is_hdf5_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  return in.gcount() == 8 && std::string(sig, 8) == std::string("\x89HDF\r\n\x1a\n", 8);
}

namespace {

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
        throw InputError(
            fmt::format("{}: rod sphere id {} has diameter {:.9g} m, but the scenario's "
                        "rod.sphere_diameter_m = {:.9g} m",
                        path, p.id[i], 2.0 * p.radius[i], s.rod.sphere_diameter));
      continue;
    }
    ++grains;
    const double rxy = std::hypot(p.x[i].x, p.x[i].y);
    if (rxy > s.container_radius || p.x[i].z < 0.0)
      throw InputError(
          fmt::format("{}: grain id {} at (r = {:.6g} m, z = {:.6g} m) lies outside the scenario's "
                      "container (container.diameter_m = {:.6g} m, floor at z = 0): the container is "
                      "not in a data file; set container.diameter_m to the bed's",
                      path, p.id[i], rxy, p.x[i].z, 2.0 * s.container_radius));
  }
  if (grains == 0 || rods == 0)
    throw InputError(
        fmt::format("{}: a bed needs grains (type 1) and rod spheres (type 2); found {} and {}", path, grains, rods));
  const double bottom = s.fill_height - s.depth;
  if (std::fabs(rod_bottom - bottom) > 1e-6 * s.rod.sphere_diameter)
    throw InputError(
        fmt::format("{}: the rod's lowest point is at z = {:.9g} m, but the scenario puts it at "
                    "container.fill_height_m - rod.depth_m = {:.9g} m; set rod.depth_m = {:.9g} "
                    "(depth and N_hydro are computed from it)",
                    path, rod_bottom, bottom, s.fill_height - rod_bottom));
  to_rodpull_ids(data.particles);
  return data;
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
    if (p.kinematic[i])
      reach = std::max(reach, std::hypot(p.x[i].x, p.x[i].y) + p.radius[i]);
    else
      largest = std::max(largest, p.radius[i]);
  }
  return reach + largest + std::max(0.1 * largest, skin);
}

}  // namespace

/// The keys that shape a bed and that a withdrawal from it must share: a withdrawal with another
/// depth, container or grain size than its bed measures something else than it says (a rod
/// "5 mm deep" in a bed prepared 15 mm deep gave mu_hydro 2.1 instead of 0.23).
constexpr const char* kBedKeys[] = {
    "container.diameter_m", "container.fill_height_m", "grains.diameter_m",     "grains.polydispersity",
    "grains.distribution",  "material.density_kg_m3",  "rod.depth_m",           "rod.above_m",
    "rod.ring_diameter_m",  "rod.ring_spacing_m",      "rod.sphere_diameter_m", "rod.spheres_per_ring"};

/// A bed.h5 against the scenario of the withdrawal: the keys of its own scenario, and its grains
/// inside the container. InputError naming the key, both values and what is allowed.
void check_bed_against_scenario(const Scenario& s, const io::SavedState& bed, const std::string& path) {
  if (!bed.scenario_toml.empty()) {
    const scenario::Values own = scenario::parse(bed.scenario_toml, path + " (its scenario)");
    for (const char* key : kBedKeys) {
      const std::string a = scenario::render_value(own.all().at(key)),
                        b = scenario::render_value(s.values.all().at(key));
      if (a != b)
        throw InputError(
            fmt::format("{}: key '{}' = {} in the scenario, but the bed was prepared with {}; allowed: {} "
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
      throw InputError(
          fmt::format("{}: grain id {} at (r = {:.6g} m, z = {:.6g} m) lies outside the scenario's "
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
  const io::DeckOutputs outputs = io::deck_outputs(s, rq.diagnostics);
  // Throws for what LAMMPS cannot express.
  const std::string deck = io::lammps_experiment_deck(s, prepare, rod_zone, outputs);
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
  const json manifest = {{"written_by", fmt::format("rodpull {} (commit {})", version(), git_commit())},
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
                         {"diagnostics", rq.diagnostics == io::DeckDiagnostics::full ? "full" : "standard"},
                         {"field_frame_every", outputs.field_every},
                         {"rod_zone_update_every", outputs.zone_every},
                         {"not_carried", not_carried},
                         {"run",
                          {fmt::format("cd {} && lmp -in {}", rq.out, files::deck),
                           fmt::format("cd {} && mpirun -np 2 lmp -in {}", rq.out, files::deck)}},
                         {"import", fmt::format("rodpull import-lammps {} --out RUNDIR", rq.out)}};
  io::write_file_atomic((dir / files::manifest).string(), manifest.dump(2) + "\n");
  fmt::print("exported {} ({} particles, {} withdrawal steps{}) to {}\n", bed.empty() ? s.source : bed,
             particles.size(), s.withdrawal_steps, prepare ? ", preparation included" : "", rq.out);
  for (const auto& n : not_carried) fmt::print(stderr, "rodpull: note: {}\n", n.get<std::string>());
  fmt::print("run:    cd {} && lmp -in {}   (or mpirun -np N lmp -in {}; -var steps N to change the length)\n", rq.out,
             files::deck, files::deck);
  fmt::print("import: rodpull import-lammps {} --out RUNDIR\n", rq.out);
}

}  // namespace rodpull::run
