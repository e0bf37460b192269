#pragma once
/// \file LAMMPS data files, `atom_style sphere`, read into and written from a ParticleStore.
///
/// Lines of the `Atoms # sphere` section: `id type diameter density x y z [ix iy iz]`; of the
/// optional `Velocities` section: `id vx vy vz wx wy wz`. Type 1 is a grain, type 2 a rod sphere
/// (kinematic). SI throughout (the decks use `units si`). Contact history is not part of the
/// format: a run started from a data file starts with zero tangential springs in both engines.
#include <filesystem>
#include <string>

#include "rodpull/core/particles.hpp"
#include "rodpull/core/vec3.hpp"

namespace rodpull {

/// The simulation box of a data file [m]. With `boundary f f f` LAMMPS drops any atom that
/// leaves it, so a box written for a run must hold every particle for the whole run.
struct LammpsBox {
  Vec3 lo;
  Vec3 hi;
};

struct LammpsData {
  ParticleStore particles;  ///< in file order; ids preserved
  LammpsBox box;
  bool has_velocities = false;
};

/// Mass of a sphere exactly as LAMMPS computes it from a data line (same operations in the same
/// order, so both engines start with bit-identical masses) [kg].
inline double lammps_sphere_mass(double radius_m, double density_kg_m3) {
  constexpr double pi = 3.14159265358979323846;
  return density_kg_m3 * (4.0 * pi / 3.0 * radius_m * radius_m * radius_m);
}

/// Read a data file. Throws InputError naming the file and line on any malformed or
/// unsupported content (other atom styles, unknown sections, types other than 1 and 2,
/// duplicate or missing ids, a count that does not match the header).
LammpsData read_lammps_data(const std::filesystem::path& file);

/// Box enclosing all particles with `margin` added on every side, extended upward by `extra_top`
/// (room for the rod to be pulled) [m].
LammpsBox enclosing_box(const ParticleStore& p, double margin, double extra_top = 0.0);

/// Write a data file of `p` (every number with %.17g, so reading it back is exact). The density
/// written is mass / (4 pi r^3/3); LAMMPS recomputes the mass from it, which may differ from the
/// store's mass in the last bit: read the file back with read_lammps_data to start both engines
/// from identical bits. Throws RunError when the file cannot be written, InputError when a
/// particle lies outside `box` or an id is not a valid LAMMPS id. LAMMPS ids start at 1, rodpull
/// ids at 0: the file gets id + `id_shift` (history is keyed by id order, which a uniform shift
/// keeps, so physics is unchanged).
void write_lammps_data(const std::filesystem::path& file, const ParticleStore& p, const LammpsBox& box,
                       const std::string& title = "written by rodpull", ParticleId id_shift = 0);

}  // namespace rodpull
