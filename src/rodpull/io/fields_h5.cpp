#include "rodpull/io/fields_h5.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

#include <fmt/core.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include "rodpull/core/error.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/io/h5_attributes.hpp"

namespace rodpull::io {
namespace {

// 2: counts and status codes as integers, depth_m and radius_m attached as dimension scales.
constexpr int kFieldsFormatVersion = 2;
constexpr int kFieldStateVersion = 1;  ///< checkpoints/fields_state-*.h5

void string_attr(hid_t obj, const char* name, const std::string& s) { h5::write_string_attr(obj, name, s); }
void number_attr(hid_t obj, const char* name, double v) { h5::write_attr(obj, name, v); }

/// Creation properties without modification times: the same fields give the same bytes (a
/// resumed run's fields.h5 is byte-identical to an uninterrupted one's).
hid_t untimed() {
  static const hid_t p = [] {
    const hid_t d = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(d, 0);
    return d;
  }();
  return p;
}

hid_t untimed_file() {
  const hid_t f = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_obj_track_times(f, 0);
  return f;
}

/// A double dataset of the given shape (1 to 3 dimensions) with unit and description.
void dataset(hid_t file, const char* name, const std::vector<double>& data, std::vector<hsize_t> dims, const char* unit,
             const std::string& what) {
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total != data.size())
    throw RunError(fmt::format("fields.h5: dataset '{}' has {} values for {} cells", name, data.size(), total));
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t ds = H5Dcreate2(file, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, untimed(), H5P_DEFAULT);
  if (total > 0) H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  string_attr(ds, "unit", unit);
  string_attr(ds, "description", what);
  H5Dclose(ds);
  H5Sclose(space);
}

/// Counts and status codes as integers (the accumulators hold them as doubles).
void integer_dataset(hid_t file, const char* name, const std::vector<double>& data, std::vector<hsize_t> dims,
                     hid_t type, const std::string& what) {
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total != data.size())
    throw RunError(fmt::format("fields.h5: dataset '{}' has {} values for {} cells", name, data.size(), total));
  std::vector<long long> v(data.size());
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = std::llround(data[k]);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t ds = H5Dcreate2(file, name, type, space, H5P_DEFAULT, untimed(), H5P_DEFAULT);
  if (total > 0) H5Dwrite(ds, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  string_attr(ds, "unit", "1");
  string_attr(ds, "description", what);
  H5Dclose(ds);
  H5Sclose(space);
}

/// Make `scale` a dimension scale and attach it to dimension `dim` of each dataset in `to`
/// (readers such as xarray and HDFView then know each axis's coordinates).
void attach_scale(hid_t file, const char* scale, const char* label,
                  std::initializer_list<std::pair<const char*, int>> to) {
  const hid_t s = H5Dopen2(file, scale, H5P_DEFAULT);
  H5DSset_scale(s, label);
  for (const auto& [name, dim] : to) {
    const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
    H5DSattach_scale(d, s, static_cast<unsigned>(dim));
    H5Dclose(d);
  }
  H5Dclose(s);
}

std::vector<double> centres(const measure::Windows& w) {
  std::vector<double> c(w.count);
  for (std::size_t k = 0; k < w.count; ++k) c[k] = w.centre(k);
  return c;
}

std::vector<double> edges(const measure::Windows& w) {
  std::vector<double> e(2 * w.count);
  for (std::size_t k = 0; k < w.count; ++k) {
    e[2 * k] = w.lo(k);
    e[2 * k + 1] = w.hi(k);
  }
  return e;
}

std::vector<double> read_doubles(hid_t loc, const char* name, const std::string& path) {
  const hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
  if (ds < 0) throw InputError(fmt::format("{}: not a rodpull field state (dataset '{}' missing)", path, name));
  const hid_t space = H5Dget_space(ds);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<double> out(static_cast<std::size_t>(n));
  if (n > 0) H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  H5Sclose(space);
  H5Dclose(ds);
  return out;
}

double read_number_attr(hid_t obj, const char* name, const std::string& path) {
  return h5::read_attr<double>(obj, name, path, "rodpull field state");
}

void write_blocks(hid_t file, const char* group, const measure::BlockAverage& avg) {
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, 0);
  const hid_t g = H5Gcreate2(file, group, H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  const auto& blocks = avg.blocks();
  const hsize_t nb = blocks.size(), size = avg.size();
  std::vector<double> t0, t1, nf, sum, count;
  for (const auto& b : blocks) {
    t0.push_back(b.t_first);
    t1.push_back(b.t_last);
    nf.push_back(static_cast<double>(b.frames));
    sum.insert(sum.end(), b.sums.sum.begin(), b.sums.sum.end());
    count.insert(count.end(), b.sums.count.begin(), b.sums.count.end());
  }
  dataset(g, "time_first_s", t0, {nb}, "s", "first frame of each block");
  dataset(g, "time_last_s", t1, {nb}, "s", "last frame of each block");
  dataset(g, "frames", nf, {nb}, "1", "frames in each block");
  dataset(g, "sum_Pa", sum, {nb, size}, "Pa", "sum of P_i per window");
  dataset(g, "count", count, {nb, size}, "1", "particles per window");
  number_attr(g, "frames_per_block", static_cast<double>(avg.frames_per_block()));
  number_attr(g, "size", static_cast<double>(size));
  H5Gclose(g);
}

void read_blocks(hid_t file, const char* group, measure::BlockAverage& avg, const std::string& path) {
  const hid_t g = H5Gopen2(file, group, H5P_DEFAULT);
  if (g < 0) throw InputError(fmt::format("{}: not a rodpull field state (group '{}' missing)", path, group));
  const auto size = static_cast<std::size_t>(read_number_attr(g, "size", path));
  if (size != avg.size())
    throw RunError(fmt::format("{}: field state for {} windows, this run has {}", path, size, avg.size()));
  const auto t0 = read_doubles(g, "time_first_s", path), t1 = read_doubles(g, "time_last_s", path);
  const auto nf = read_doubles(g, "frames", path);
  const auto sum = read_doubles(g, "sum_Pa", path), count = read_doubles(g, "count", path);
  if (t1.size() != t0.size() || nf.size() != t0.size() || sum.size() != t0.size() * size || count.size() != sum.size())
    throw RunError(fmt::format("{}: inconsistent field state in '{}'", path, group));
  std::vector<measure::BlockAverage::Block> blocks(t0.size());
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    blocks[b].t_first = t0[b];
    blocks[b].t_last = t1[b];
    blocks[b].frames = static_cast<std::size_t>(nf[b]);
    blocks[b].sums.sum.assign(sum.begin() + static_cast<long>(b * size),
                              sum.begin() + static_cast<long>((b + 1) * size));
    blocks[b].sums.count.assign(count.begin() + static_cast<long>(b * size),
                                count.begin() + static_cast<long>((b + 1) * size));
  }
  avg.restore(std::move(blocks), static_cast<std::size_t>(read_number_attr(g, "frames_per_block", path)));
  H5Gclose(g);
}

}  // namespace

void write_field_state(const std::string& path, const measure::FieldAccumulator& acc) {
  const hid_t fcpl = untimed_file();
  h5::MemoryFile file(path, fcpl);
  H5Pclose(fcpl);
  const hid_t f = file.id();
  write_blocks(f, "map", acc.map_blocks());
  write_blocks(f, "rod", acc.rod_blocks());
  number_attr(f, "field_state_version", kFieldStateVersion);
  write_file_atomic(path, file.image());
}

void read_field_state(const std::string& path, measure::FieldAccumulator& acc) {
  if (!std::filesystem::exists(path)) throw InputError(fmt::format("{}: no such file", path));
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw InputError(fmt::format("{}: not an HDF5 file", path));
  try {
    read_blocks(f, "map", acc.map_blocks(), path);
    read_blocks(f, "rod", acc.rod_blocks(), path);
  } catch (...) {
    H5Fclose(f);
    throw;
  }
  H5Fclose(f);
}

namespace {

/// The axes, P_hydro, the static and steady maps, R_jam and its crossings.
void write_maps(hid_t f, const measure::FieldAccumulator& acc, const measure::FieldSummary& s) {
  const measure::FieldSetup& setup = acc.setup();
  const auto& g = setup.grid;
  const hsize_t nz = g.depth.count, nr = g.radial.count;
  dataset(f, "depth_m", centres(g.depth), {nz}, "m", "centre of each depth window, below the free surface");
  dataset(f, "depth_edges_m", edges(g.depth), {nz, 2}, "m", "[lo, hi] of each depth window (windows overlap)");
  dataset(f, "radius_m", centres(g.radial), {nr}, "m",
          "centre r' of each radial window (origin: attribute radial_origin)");
  dataset(f, "radius_edges_m", edges(g.radial), {nr, 2}, "m", "[lo, hi] of each radial window (windows overlap)");
  dataset(f, "P_hydro_Pa", s.hydro_mean, {nz}, "Pa", "<P_hydro(z)>: mean P_i of the grains of the static bed");
  integer_dataset(f, "P_hydro_count", s.hydro_count, {nz}, H5T_STD_I64LE,
                  "grains in each depth window of the static bed");
  dataset(f, "P_static_Pa", s.static_map_mean, {nz, nr}, "Pa", "P(r', z) of the static bed, [depth][radius]");
  integer_dataset(f, "P_static_count", s.static_map_count, {nz, nr}, H5T_STD_I64LE,
                  "grains in each window of the static bed");
  dataset(f, "P_steady_Pa", s.steady_map_mean, {nz, nr}, "Pa",
          "<P(r', z)>: mean P_i of the grains over the frames of the steady window, [depth][radius]");
  integer_dataset(f, "P_steady_count", s.steady_map_count, {nz, nr}, H5T_STD_I64LE, "grain-frames in each window");
  dataset(f, "R_jam", s.r_jam, {nz, nr}, "1", "Eq. (4): <P(r', z)>/<P_hydro(z)> - 1, [depth][radius]");
  dataset(f, "jam_crossing_m", s.jam.crossing, {nz}, "m",
          "r' where R_jam first crosses zero at each depth (NaN: none)");
  auto statuses = [](const measure::JamRadius& j) {
    std::vector<double> v(j.status.size());
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = static_cast<double>(j.status[k]);
    return v;
  };
  const char* status_text =
      "0 crossing found, 1 no excess at the rod, 2 excess beyond the last window, 3 depth not used";
  integer_dataset(f, "jam_crossing_status", statuses(s.jam), {nz}, H5T_STD_U8LE, status_text);
  dataset(f, "jam_censored_at_m", s.jam.censored_at, {nz}, "m",
          "for a depth whose excess reaches past the last window (status 2): r' of that window, a lower bound");
  dataset(f, "R_jam_static", s.r_jam_static, {nz, nr}, "1",
          "the static bed's P_static(r', z)/<P_hydro(z)> - 1: stress locked in by the pouring, [depth][radius]");
  dataset(f, "R_jam_excess", s.r_jam_excess, {nz, nr}, "1",
          "pull-induced excess R_jam - R_jam_static = (<P> - P_static)/<P_hydro>, [depth][radius]");
  dataset(f, "jam_static_crossing_m", s.jam_static.crossing, {nz}, "m", "r' where R_jam_static first crosses zero");
  integer_dataset(f, "jam_static_crossing_status", statuses(s.jam_static), {nz}, H5T_STD_U8LE, status_text);
  dataset(f, "jam_excess_crossing_m", s.jam_excess.crossing, {nz}, "m", "r' where R_jam_excess first crosses zero");
  integer_dataset(f, "jam_excess_crossing_status", statuses(s.jam_excess), {nz}, H5T_STD_U8LE, status_text);
}

/// The rod's pressure per depth bin, and the map in blocks of consecutive frames.
void write_rod_and_blocks(hid_t f, const measure::FieldAccumulator& acc, const measure::FieldSummary& s) {
  const measure::FieldSetup& setup = acc.setup();
  const auto& g = setup.grid;
  const hsize_t nz = g.depth.count, nr = g.radial.count, nb = setup.rod_bins.count;
  std::vector<double> rod_edges(2 * nb);
  for (std::size_t k = 0; k < nb; ++k) {
    rod_edges[2 * k] = static_cast<double>(k) * setup.rod_bins.bin;
    rod_edges[2 * k + 1] = static_cast<double>(k + 1) * setup.rod_bins.bin;
  }
  dataset(f, "rod_depth_edges_m", rod_edges, {nb, 2}, "m", "[lo, hi] depth of each rod bin below the free surface");
  dataset(f, "rod_P_static_Pa", s.rod_static_mean, {nb}, "Pa", "mean P_i of the rod spheres per depth bin, static bed");
  dataset(f, "rod_P_steady_Pa", s.rod_steady_mean, {nb}, "Pa",
          "mean P_i of the rod spheres per depth bin over the steady window");

  // The map in blocks of consecutive frames: how the field evolved during the withdrawal.
  const auto& blocks = acc.map_blocks().blocks();
  const hsize_t nt = blocks.size();
  std::vector<double> t0(nt), t1(nt), nf(nt), pm;
  pm.reserve(nt * nz * nr);
  for (std::size_t b = 0; b < nt; ++b) {
    t0[b] = blocks[b].t_first;
    t1[b] = blocks[b].t_last;
    nf[b] = static_cast<double>(blocks[b].frames);
    const auto m = blocks[b].sums.mean();
    pm.insert(pm.end(), m.begin(), m.end());
  }
  dataset(f, "block_time_start_s", t0, {nt}, "s", "withdrawal time of the first frame of each block");
  dataset(f, "block_time_end_s", t1, {nt}, "s", "withdrawal time of the last frame of each block");
  integer_dataset(f, "block_frames", nf, {nt}, H5T_STD_I64LE, "frames averaged in each block");
  dataset(f, "block_P_Pa", pm, {nt, nz, nr}, "Pa", "mean P_i of the grains per block, [block][depth][radius]");
}

/// depth_m and radius_m as the dimension scales of every dataset that has those axes.
void attach_scales(hid_t f) {
  attach_scale(f, "depth_m", "depth below the free surface [m]",
               {{"depth_edges_m", 0},
                {"P_hydro_Pa", 0},
                {"P_hydro_count", 0},
                {"P_static_Pa", 0},
                {"P_static_count", 0},
                {"P_steady_Pa", 0},
                {"P_steady_count", 0},
                {"R_jam", 0},
                {"R_jam_static", 0},
                {"R_jam_excess", 0},
                {"jam_crossing_m", 0},
                {"jam_crossing_status", 0},
                {"jam_censored_at_m", 0},
                {"jam_static_crossing_m", 0},
                {"jam_static_crossing_status", 0},
                {"jam_excess_crossing_m", 0},
                {"jam_excess_crossing_status", 0},
                {"block_P_Pa", 1}});
  attach_scale(f, "radius_m", "r' [m]",
               {{"radius_edges_m", 0},
                {"P_static_Pa", 1},
                {"P_static_count", 1},
                {"P_steady_Pa", 1},
                {"P_steady_count", 1},
                {"R_jam", 1},
                {"R_jam_static", 1},
                {"R_jam_excess", 1},
                {"block_P_Pa", 2}});
}

void write_attributes(hid_t f, const measure::FieldAccumulator& acc, const measure::FieldSummary& s,
                      double steady_start_s, double steady_end_s) {
  const measure::FieldSetup& setup = acc.setup();
  const auto& g = setup.grid;
  number_attr(f, "format_version", kFieldsFormatVersion);
  number_attr(f, "surface_z_m", g.surface_z);
  number_attr(f, "radial_origin_m", g.radial_origin);
  string_attr(f, "radial_origin", setup.radial_origin);
  number_attr(f, "depth_halfwidth_m", g.depth.half_width);
  number_attr(f, "radial_halfwidth_m", g.radial.half_width);
  number_attr(f, "rod_bin_m", setup.rod_bins.bin);
  number_attr(f, "rod_diameter_m", setup.rod_diameter);
  string_attr(f, "stress_split", measure::split_name(setup.stress.split));
  number_attr(f, "stress_walls", setup.stress.include_walls ? 1.0 : 0.0);
  number_attr(f, "steady_start_s", steady_start_s);
  number_attr(f, "steady_end_s", steady_end_s);
  number_attr(f, "average_start_s", s.average_start_s);
  number_attr(f, "average_end_s", s.average_end_s);
  number_attr(f, "frames_averaged", static_cast<double>(s.frames_averaged));
  number_attr(f, "buried_depth_m", s.buried_depth);
  number_attr(f, "jam_radius_m", s.jam.mean);
  number_attr(f, "jam_radius_spread_m", s.jam.spread);
  number_attr(f, "jam_radius_stderr_m", s.jam.standard_error);
  number_attr(f, "jam_radius_lower_bound_m", s.jam.lower_bound);
  string_attr(f, "jam_radius_status", s.jam.status_text);
  number_attr(f, "jam_excess_radius_m", s.jam_excess.mean);
  string_attr(f, "jam_excess_radius_status", s.jam_excess.status_text);
}

}  // namespace

void write_fields(const std::string& path, const measure::FieldAccumulator& acc, const measure::FieldSummary& s,
                  double steady_start_s, double steady_end_s) {
  const hid_t fcpl = untimed_file();
  h5::MemoryFile file(path, fcpl);
  H5Pclose(fcpl);
  const hid_t f = file.id();
  write_maps(f, acc, s);
  write_rod_and_blocks(f, acc, s);
  attach_scales(f);
  write_attributes(f, acc, s, steady_start_s, steady_end_s);
  write_file_atomic(path, file.image());
}

}  // namespace rodpull::io
