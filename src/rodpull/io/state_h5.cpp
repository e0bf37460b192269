#include "rodpull/io/state_h5.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <unordered_set>

#include <fmt/core.h>
#include <hdf5.h>

#include "rodpull/core/error.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/io/h5_attributes.hpp"

namespace rodpull::io {
namespace {

// 1: history keyed by ids only; 2: also the exact pair list, positions at its build, and the
// withdrawal's output lengths and accumulators (checkpoints that resume bit for bit).
// 3: the particles (/particles), the rod's prescribed motion (/rod) and the engine's internals
// (/engine) in their own groups, every dataset with a unit and a description. 1 and 2 (one flat
// group) are still read.
constexpr int kFormatVersion = 3;

hid_t create_group(hid_t file, const char* name, const char* description) {
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, 0);
  const hid_t g = H5Gcreate2(file, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  h5::write_string_attr(g, "description", description);
  return g;
}

template <class T>
std::vector<T> read_ds(hid_t file, const char* name, hsize_t cols, const std::string& path) {
  const hid_t ds = H5Dopen2(file, name, H5P_DEFAULT);
  if (ds < 0) throw InputError(fmt::format("{}: not a rodpull state (dataset '{}' missing)", path, name));
  const hid_t space = H5Dget_space(ds);
  const int rank = H5Sget_simple_extent_ndims(space);
  hsize_t dims[2] = {0, 1};
  if (rank >= 1 && rank <= 2) H5Sget_simple_extent_dims(space, dims, nullptr);
  const hid_t type = H5Dget_type(ds);
  const H5T_class_t cls = H5Tget_class(type);
  H5Tclose(type);
  // A state written by another program may hold a dataset of another shape or kind (strings
  // where numbers belong): HDF5 would convert or read past it, so both are checked first.
  const bool numeric = cls == H5T_INTEGER || cls == H5T_FLOAT;
  const bool shaped = (rank == 1 && cols == 1) || (rank == 2 && dims[1] == cols);
  std::vector<T> out(shaped ? dims[0] * cols : 0);
  herr_t status = 0;
  if (numeric && shaped && dims[0] > 0)
    status = H5Dread(ds, h5::native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  H5Sclose(space);
  H5Dclose(ds);
  if (!numeric)
    throw InputError(
        fmt::format("{}: dataset '{}' does not hold numbers; allowed: an integer or float dataset", path, name));
  if (!shaped)
    throw InputError(fmt::format("{}: dataset '{}' has rank {} and {} columns; allowed: {} column(s)", path, name, rank,
                                 rank == 2 ? dims[1] : 1, cols));
  if (status < 0) throw InputError(fmt::format("{}: dataset '{}' cannot be read", path, name));
  return out;
}

std::vector<Vec3> read_vec3(hid_t file, const char* name, const std::string& path) {
  const auto flat = read_ds<double>(file, name, 3, path);
  std::vector<Vec3> out(flat.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return out;
}

void write_u64_attr(hid_t file, const char* name, std::uint64_t v) { h5::write_attr(file, name, v); }
void write_double_attr(hid_t file, const char* name, double v) { h5::write_attr(file, name, v); }
double read_double_attr(hid_t file, const char* name, const std::string& path) {
  return h5::read_attr<double>(file, name, path, "rodpull state");
}
std::uint64_t read_u64_attr(hid_t file, const char* name, const std::string& path) {
  return h5::read_attr<std::uint64_t>(file, name, path, "rodpull state");
}
void write_string_attr(hid_t file, const char* name, const std::string& s) { h5::write_string_attr(file, name, s); }

std::string read_string_attr(hid_t file, const char* name) {
  const hid_t at = H5Aopen(file, name, H5P_DEFAULT);
  if (at < 0) return {};
  const hid_t t = H5Aget_type(at);
  std::string s(H5Tget_size(t), '\0');
  H5Aread(at, t, s.data());
  H5Tclose(t);
  H5Aclose(at);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

}  // namespace

void write_state(const std::string& path, const Simulation& sim, const std::string& scenario_toml,
                 const WithdrawalCheckpoint* withdrawal) {
  // A resumed run continues from the list's last forces.
  sim.require_pair_results("write_state");
  const hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_obj_track_times(fcpl, 0);
  h5::MemoryFile file(path, fcpl);
  H5Pclose(fcpl);
  const hid_t f = file.id();
  const ParticleStore& p = sim.particles();
  const std::size_t n = p.size();
  std::vector<std::uint8_t> species(n), kin(n);
  for (std::size_t i = 0; i < n; ++i) {
    species[i] = static_cast<std::uint8_t>(p.species[i]);
    kin[i] = p.kinematic[i];
  }
  // What a user reads: the particles, in one group.
  const hid_t gp = create_group(f, "particles", "the particles: grains (species 0) and the rod's spheres (species 1)");
  h5::write_dataset(gp, "id", p.id.data(), n, 1, "1", "particle id (unique; the text dumps print id + 1)");
  h5::write_dataset(gp, "species", species.data(), n, 1, "1", "0 grain, 1 rod sphere");
  h5::write_dataset(gp, "kinematic", kin.data(), n, 1, "1", "1: position prescribed (the rod), never integrated");
  h5::write_particle_state(gp, p);
  H5Gclose(gp);
  const KinematicMotion& m = sim.kinematic_motion();
  const hid_t gr = create_group(f, "rod", "the rod's prescribed motion: x = reference_position + offset(step)");
  h5::write_vectors(gr, "reference_position", sim.kinematic_reference(), "m",
                    "position of each kinematic particle at offset 0 (zeros for the grains), same rows as /particles");
  h5::write_vectors(gr, "kinematic_motion", std::vector<Vec3>{m.base, m.velocity, sim.kinematic_force()}, "m, m/s, N",
                    "rows: offset at origin_step [m], velocity [m/s], total contact force on the rod [N]");
  write_u64_attr(gr, "origin_step", m.origin_step);
  H5Gclose(gr);
  // What the engine needs to continue with the same bits.
  const hid_t ge = create_group(f, "engine",
                                "engine internals for an exact continuation: contact history, pair "
                                "list, neighbour-build positions, wall history");
  h5::write_vectors(ge, "wall_shear_side", sim.wall_shear_side(), "m",
                    "tangential history with the side wall, per particle");
  h5::write_vectors(ge, "wall_shear_floor", sim.wall_shear_floor(), "m",
                    "tangential history with the floor, per particle");
  h5::write_vectors(ge, "wall_force_side", sim.wall_force_side(), "N",
                    "force of the side wall, last evaluation, per particle");
  h5::write_vectors(ge, "wall_force_floor", sim.wall_force_floor(), "N",
                    "force of the floor, last evaluation, per particle");
  const auto hist = sim.neighbors().save_history(p);
  std::vector<std::uint64_t> keys(hist.size());
  std::vector<Vec3> shear(hist.size());
  for (std::size_t k = 0; k < hist.size(); ++k) {
    keys[k] = hist[k].key;
    shear[k] = hist[k].shear;
  }
  h5::write_dataset(ge, "pair_key", keys.data(), keys.size(), 1, "1", "(lower id << 32) | higher id of each contact");
  h5::write_vectors(ge, "pair_shear", shear, "m", "tangential history of each contact, oriented from the lower id");
  // The list itself, in its order: a resumed run sums the forces in the same order and
  // rebuilds on the same steps (from the positions at the last build).
  const PairList& pl = sim.neighbors().pairs();
  h5::write_dataset(ge, "list_first", pl.first.data(), pl.size(), 1, "1",
                    "first particle of each listed pair (row of /particles)");
  h5::write_dataset(ge, "list_second", pl.second.data(), pl.size(), 1, "1",
                    "second particle of each listed pair (row)");
  h5::write_vectors(ge, "list_shear", pl.shear, "m",
                    "tangential history of each listed pair, oriented as the force on first");
  h5::write_vectors(ge, "list_force", pl.force, "N", "force on first of each listed pair, last evaluation");
  h5::write_vectors(ge, "list_n_cross_ft", pl.n_cross_ft, "N", "n x F_t of each listed pair, last evaluation");
  h5::write_vectors(ge, "position_at_build", sim.neighbors().positions_at_build(), "m",
                    "positions at the last list build");
  // The skin the list was built with decides the next rebuild (it takes a changed
  // configuration's skin only then).
  write_double_attr(ge, "list_skin_m", sim.neighbors().skin());
  write_u64_attr(ge, "neighbor_rebuilds", sim.neighbors().rebuild_count());
  if (withdrawal != nullptr) {
    write_u64_attr(ge, "withdrawal_start", withdrawal->start_step);
    write_u64_attr(ge, "withdrawal_done", withdrawal->done);
    write_u64_attr(ge, "timeseries_bytes", withdrawal->timeseries_bytes);
    write_u64_attr(ge, "dump_bytes", withdrawal->dump_bytes);
    const hid_t g =
        create_group(ge, "accumulators", "running sums of the withdrawal's measurements at this checkpoint");
    for (const auto& [name, values] : withdrawal->accumulators)
      h5::write_dataset(g, name.c_str(), values.data(), values.size(), 1, "1", "running sum");
    H5Gclose(g);
  }
  H5Gclose(ge);
  write_u64_attr(f, "format_version", kFormatVersion);
  write_u64_attr(f, "step", sim.step_count());
  write_u64_attr(f, "in_withdrawal", withdrawal != nullptr ? 1 : 0);
  write_string_attr(f, "scenario", scenario_toml);
  write_file_atomic(path, file.image());
}

void validate_particles(const ParticleStore& p, const std::string& source) {
  auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  std::unordered_set<ParticleId> ids;
  ids.reserve(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto where = [&] { return fmt::format("{}: particle id {} (row {})", source, p.id[i], i); };
    if (static_cast<std::uint8_t>(p.species[i]) > static_cast<std::uint8_t>(Species::rod))
      throw InputError(
          fmt::format("{}: species {}; allowed: 0 (grain) or 1 (rod)", where(), static_cast<int>(p.species[i])));
    if (!(std::isfinite(p.radius[i]) && p.radius[i] > 0.0))
      throw InputError(fmt::format("{}: radius {}; allowed: a finite value > 0", where(), p.radius[i]));
    if (!(std::isfinite(p.mass[i]) && p.mass[i] > 0.0))
      throw InputError(fmt::format("{}: mass {}; allowed: a finite value > 0", where(), p.mass[i]));
    const Vec3* vecs[] = {&p.x[i], i < p.v.size() ? &p.v[i] : nullptr, i < p.omega.size() ? &p.omega[i] : nullptr,
                          i < p.force.size() ? &p.force[i] : nullptr, i < p.torque.size() ? &p.torque[i] : nullptr};
    const char* names[] = {"position", "velocity", "angular velocity", "force", "torque"};
    for (int k = 0; k < 5; ++k)
      if (vecs[k] != nullptr && !finite(*vecs[k]))
        throw InputError(fmt::format("{}: {} ({}, {}, {}); allowed: finite values", where(), names[k], vecs[k]->x,
                                     vecs[k]->y, vecs[k]->z));
    if (!ids.insert(p.id[i]).second) throw InputError(fmt::format("{}: duplicate id; allowed: unique ids", where()));
  }
}

namespace {

/// Where format 3 keeps each part of a state (1 and 2 keep every dataset at the root).
struct StateLayout {
  hid_t f, rod, eng;
  std::string P, R, E;
  std::uint64_t format;
  bool grouped;
};

/// The particles (their own state) with the rod's reference positions and the wall histories.
void read_particles(const StateLayout& L, const std::string& path, SavedState& s) {
  const hid_t f = L.f;
  const std::string &P = L.P, &R = L.R, &E = L.E;
  const auto id = read_ds<std::uint32_t>(f, (P + "id").c_str(), 1, path);
  const auto species = read_ds<std::uint8_t>(f, (P + "species").c_str(), 1, path);
  const auto kin = read_ds<std::uint8_t>(f, (P + "kinematic").c_str(), 1, path);
  const auto radius = read_ds<double>(f, (P + "radius").c_str(), 1, path);
  const auto mass = read_ds<double>(f, (P + "mass").c_str(), 1, path);
  const auto x = read_vec3(f, (P + "position").c_str(), path);
  auto same_length = [&](std::size_t n, const char* name) {
    if (n != id.size())
      throw InputError(fmt::format("{}: dataset '{}' has {} rows for {} particles (dataset 'id'); allowed: {}", path,
                                   name, n, id.size(), id.size()));
  };
  same_length(species.size(), "species");
  same_length(kin.size(), "kinematic");
  same_length(radius.size(), "radius");
  same_length(mass.size(), "mass");
  same_length(x.size(), "position");
  ParticleStore& p = s.particles;
  for (std::size_t i = 0; i < id.size(); ++i)
    p.add_with_mass(id[i], static_cast<Species>(species[i]), radius[i], mass[i], x[i], kin[i] != 0);
  p.v = read_vec3(f, (P + "velocity").c_str(), path);
  p.omega = read_vec3(f, (P + "angular_velocity").c_str(), path);
  p.force = read_vec3(f, (P + "force").c_str(), path);
  p.torque = read_vec3(f, (P + "torque").c_str(), path);
  s.x_ref = read_vec3(f, (R + "reference_position").c_str(), path);
  s.shear_side = read_vec3(f, (E + "wall_shear_side").c_str(), path);
  s.shear_floor = read_vec3(f, (E + "wall_shear_floor").c_str(), path);
  same_length(p.v.size(), "velocity");
  same_length(p.omega.size(), "angular_velocity");
  same_length(p.force.size(), "force");
  same_length(p.torque.size(), "torque");
  same_length(s.x_ref.size(), "reference_position");
  same_length(s.shear_side.size(), "wall_shear_side");
  same_length(s.shear_floor.size(), "wall_shear_floor");
  validate_particles(p, path);
}

/// The pair history and list, the rod's motion, the step and the engine's counters.
void read_engine(const StateLayout& L, const std::string& path, SavedState& s) {
  const hid_t f = L.f, rod = L.rod, eng = L.eng;
  const std::string &R = L.R, &E = L.E;
  const std::uint64_t format = L.format;
  const bool grouped = L.grouped;
  const auto id_count = s.particles.size();
  auto same_length = [&](std::size_t n, const char* name) {
    if (n != id_count)
      throw InputError(fmt::format("{}: dataset '{}' has {} rows for {} particles (dataset 'id'); allowed: {}", path,
                                   name, n, id_count, id_count));
  };
  const auto keys = read_ds<std::uint64_t>(f, (E + "pair_key").c_str(), 1, path);
  const auto shear = read_vec3(f, (E + "pair_shear").c_str(), path);
  for (std::size_t k = 0; k < keys.size(); ++k) s.history.push_back({keys[k], shear[k]});
  const auto motion = read_vec3(f, (R + "kinematic_motion").c_str(), path);
  s.motion.base = motion.at(0);
  s.motion.velocity = motion.at(1);
  s.kinematic_force = motion.at(2);
  s.motion.origin_step =
      grouped ? read_u64_attr(rod, "origin_step", path) : read_u64_attr(f, "kinematic_origin_step", path);
  s.step = read_u64_attr(f, "step", path);
  s.rebuilds = read_u64_attr(eng, "neighbor_rebuilds", path);
  if (format >= 2) {
    s.pairs.first = read_ds<std::uint32_t>(f, (E + "list_first").c_str(), 1, path);
    s.pairs.second = read_ds<std::uint32_t>(f, (E + "list_second").c_str(), 1, path);
    s.pairs.shear = read_vec3(f, (E + "list_shear").c_str(), path);
    s.pairs.force = read_vec3(f, (E + "list_force").c_str(), path);
    s.pairs.n_cross_ft = read_vec3(f, (E + "list_n_cross_ft").c_str(), path);
    s.x_at_build = read_vec3(f, (E + "position_at_build").c_str(), path);
    s.list_skin = read_double_attr(eng, "list_skin_m", path);
    if (grouped) {
      s.wall_force_side = read_vec3(f, (E + "wall_force_side").c_str(), path);
      s.wall_force_floor = read_vec3(f, (E + "wall_force_floor").c_str(), path);
      same_length(s.wall_force_side.size(), "wall_force_side");
      same_length(s.wall_force_floor.size(), "wall_force_floor");
    }
    s.exact_pairs = true;
  }
}

/// A checkpoint's withdrawal progress, output lengths and accumulators.
void read_withdrawal(const StateLayout& L, const std::string& path, SavedState& s) {
  const hid_t f = L.f, eng = L.eng;
  const std::uint64_t format = L.format;
  if (read_u64_attr(f, "in_withdrawal", path) != 0) {
    WithdrawalCheckpoint w;
    w.start_step = read_u64_attr(eng, "withdrawal_start", path);
    w.done = read_u64_attr(eng, "withdrawal_done", path);
    if (format >= 2) {
      w.timeseries_bytes = read_u64_attr(eng, "timeseries_bytes", path);
      w.dump_bytes = read_u64_attr(eng, "dump_bytes", path);
      const hid_t g = H5Gopen2(eng, "accumulators", H5P_DEFAULT);
      if (g < 0) throw InputError(fmt::format("{}: not a rodpull state (group 'accumulators' missing)", path));
      H5G_info_t info{};
      H5Gget_info(g, &info);
      for (hsize_t k = 0; k < info.nlinks; ++k) {
        const ssize_t len = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
        std::string name(static_cast<std::size_t>(len) + 1, '\0');
        H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(), H5P_DEFAULT);
        name.resize(static_cast<std::size_t>(len));
        w.accumulators[name] = read_ds<double>(g, name.c_str(), 1, path);
      }
      H5Gclose(g);
    }
    s.withdrawal = std::move(w);
  }
}

}  // namespace

SavedState read_state(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(fmt::format("{}: no such file", path));
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw InputError(fmt::format("{}: not an HDF5 file", path));
  SavedState s;
  const std::uint64_t format = read_u64_attr(f, "format_version", path);
  if (format < 1 || format > kFormatVersion)
    throw InputError(
        fmt::format("{}: unsupported state format {} (this build reads 1 to {})", path, format, kFormatVersion));
  // Format 3 keeps the particles, the rod's motion and the engine's internals in groups; 1 and
  // 2 have every dataset at the root.
  const bool grouped = format >= 3;
  const std::string P = grouped ? "particles/" : "", R = grouped ? "rod/" : "", E = grouped ? "engine/" : "";
  const hid_t rod = grouped ? H5Gopen2(f, "rod", H5P_DEFAULT) : f;
  const hid_t eng = grouped ? H5Gopen2(f, "engine", H5P_DEFAULT) : f;
  if (rod < 0 || eng < 0)
    throw InputError(fmt::format("{}: not a rodpull state (group 'rod' or 'engine' missing)", path));
  const StateLayout layout{f, rod, eng, P, R, E, format, grouped};
  read_particles(layout, path, s);
  read_engine(layout, path, s);
  read_withdrawal(layout, path, s);
  if (grouped) {
    H5Gclose(rod);
    H5Gclose(eng);
  }
  s.scenario_toml = read_string_attr(f, "scenario");
  H5Fclose(f);
  return s;
}

Simulation restore(SavedState s, const SimulationConfig& config) {
  Simulation sim(config, std::move(s.particles));
  sim.set_wall_shear(std::move(s.shear_side), std::move(s.shear_floor));
  sim.kinematic_reference() = std::move(s.x_ref);
  sim.set_kinematic_motion(s.motion);
  sim.set_step_count(s.step);
  if (s.exact_pairs) {
    try {
      sim.restore_contacts_exact(std::move(s.pairs), std::move(s.x_at_build), s.list_skin, s.kinematic_force,
                                 s.rebuilds);
      if (!s.wall_force_side.empty())
        sim.restore_wall_forces(std::move(s.wall_force_side), std::move(s.wall_force_floor));
    } catch (const std::invalid_argument& e) {
      throw InputError(fmt::format("saved state: inconsistent pair list ({})", e.what()));
    }
  } else {
    sim.restore_contacts(s.history, s.kinematic_force, s.rebuilds);
  }
  return sim;
}

}  // namespace rodpull::io
