#include "rodpull/io/fields_vtk.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"
#include "rodpull/io/files.hpp"

namespace rodpull::io {
namespace {

/// Legacy VTK binary data is big-endian.
void append_big_endian(std::string& out, double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  if constexpr (std::endian::native == std::endian::little) bits = __builtin_bswap64(bits);
  char bytes[sizeof bits];
  std::memcpy(bytes, &bits, sizeof bits);
  out.append(bytes, sizeof bits);
}

void append_values(std::string& out, const std::vector<double>& v) {
  for (double x : v) append_big_endian(out, x);
  out += '\n';
}

}  // namespace

void write_fields_vtk(const std::string& path, const measure::FieldAccumulator& acc, const measure::FieldSummary& s) {
  const auto& g = acc.setup().grid;
  const std::size_t nz = g.depth.count, nr = g.radial.count;
  std::vector<double> x(nr), y(nz), z{0.0};
  for (std::size_t j = 0; j < nr; ++j) x[j] = g.radial.centre(j);
  // Coordinates must ascend: the deepest window first.
  for (std::size_t k = 0; k < nz; ++k) y[k] = -g.depth.centre(nz - 1 - k);
  std::string out = "# vtk DataFile Version 3.0\n";
  out += fmt::format("rodpull fields: pressure around the rod, x = r' (origin {}), y = -depth below the surface [m]\n",
                     acc.setup().radial_origin);
  out += "BINARY\nDATASET RECTILINEAR_GRID\n";
  out += fmt::format("DIMENSIONS {} {} 1\n", nr, nz);
  out += fmt::format("X_COORDINATES {} double\n", nr);
  append_values(out, x);
  out += fmt::format("Y_COORDINATES {} double\n", nz);
  append_values(out, y);
  out += "Z_COORDINATES 1 double\n";
  append_values(out, z);
  out += fmt::format("POINT_DATA {}\n", nr * nz);
  const std::pair<const char*, const std::vector<double>*> fields[] = {{"P_static_Pa", &s.static_map_mean},
                                                                       {"P_steady_Pa", &s.steady_map_mean},
                                                                       {"R_jam", &s.r_jam},
                                                                       {"R_jam_static", &s.r_jam_static},
                                                                       {"R_jam_excess", &s.r_jam_excess},
                                                                       {"P_steady_count", &s.steady_map_count}};
  for (const auto& [name, data] : fields) {
    if (data->size() != nz * nr)
      throw RunError(fmt::format("fields.vtk: '{}' has {} values for {} windows", name, data->size(), nz * nr));
    std::vector<double> v(nz * nr);
    // fields.h5 stores [depth][radius]; the grid runs x (radius) fastest, y (height) upwards.
    for (std::size_t k = 0; k < nz; ++k)
      for (std::size_t j = 0; j < nr; ++j) v[k * nr + j] = (*data)[(nz - 1 - k) * nr + j];
    out += fmt::format("SCALARS {} double 1\nLOOKUP_TABLE default\n", name);
    append_values(out, v);
  }
  write_file_atomic(path, out);
}

}  // namespace rodpull::io
