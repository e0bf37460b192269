#pragma once
/// \file Particle frames of LAMMPS text dumps (`dump custom`), read by column name.
///
/// Columns understood (others are ignored): `id type radius|diameter x y z vx vy vz`, the force as
/// `fx fy fz` or as the first three per-atom values of a fix/compute (`f_NAME[1..3]`, e.g.
/// `fix store/force` before `fix freeze` zeroes the rod's forces), and the six components of
/// `compute stress/atom` (`c_NAME[1..6]`: xx yy zz xy xz yz of the per-atom stress times volume,
/// [Pa m^3]; LAMMPS splits each pair virial equally between the two atoms). Type 1 is a grain,
/// type 2 a rod sphere.
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "rodpull/core/particles.hpp"

namespace rodpull::io {

/// Names of the columns that hold the force and the stress/atom tensor.
struct DumpColumns {
  DumpColumns(std::string force = "f_fall", std::string stress = "c_stress", std::vector<std::string> more = {})
      : force_prefix(std::move(force)), stress_prefix(std::move(stress)), extra(std::move(more)) {}
  std::string force_prefix;        ///< `PREFIX[1..3]`; "fx" means the plain fx fy fz columns
  std::string stress_prefix;       ///< `PREFIX[1..6]`; empty: no stress columns expected
  std::vector<std::string> extra;  ///< further columns by exact name, all required (ParticleFrame::extra)
};

/// One frame: the particle state at `step` (store in file order: `dump_modify sort id` keeps ids
/// ascending). Masses are not in a dump: `particles.mass` is 0.
struct ParticleFrame {
  std::uint64_t step = 0;
  ParticleStore particles;                           ///< id, species, radius, x, v, force
  std::vector<std::array<double, 6>> stress_volume;  ///< per atom, stress/atom [Pa m^3]; empty if absent
  std::vector<double> extra;  ///< DumpColumns::extra of each atom: extra[atom * extra.size() + k]
};

/// One frame of a `dump local` file: `rows` x `columns.size()` values, row-major.
struct LocalFrame {
  std::uint64_t step = 0;
  std::vector<std::string> columns;  ///< the names of `ITEM: ENTRIES`
  std::vector<double> values;
  [[nodiscard]] std::size_t rows() const { return columns.empty() ? 0 : values.size() / columns.size(); }
  [[nodiscard]] double at(std::size_t row, std::size_t column) const { return values[row * columns.size() + column]; }
};

/// Frames of a `dump local` file, read one at a time on demand (to walk it beside another dump).
class LocalDumpReader {
 public:
  /// Throws InputError when the file cannot be opened.
  explicit LocalDumpReader(const std::filesystem::path& file);
  /// The next frame into `frame`; false at the end of the file. Throws InputError naming the
  /// file and line for a malformed frame.
  bool next(LocalFrame& frame);
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  std::ifstream in_;
  long long line_no_ = 0;
};

/// Calls `on_frame` for every frame of `file`, in order, holding one frame in memory at a time.
/// Throws InputError naming the file and line for a malformed frame or a missing column.
void for_each_dump_frame(const std::filesystem::path& file, const DumpColumns& columns,
                         const std::function<void(const ParticleFrame&)>& on_frame);

/// Pressure of each atom from its stress/atom tensor: P_i = -(S_xx + S_yy + S_zz) / (3 V_i),
/// V_i = 4/3 pi r_i^3 (> 0 in compression) [Pa].
std::vector<double> frame_pressure(const ParticleFrame& frame);

}  // namespace rodpull::io
