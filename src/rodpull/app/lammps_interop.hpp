#pragma once
/// \file LAMMPS interoperability of the experiment: `export-lammps` (a scenario or a bed as a
/// LAMMPS run directory), `import-lammps` (a finished LAMMPS run as a rodpull run directory,
/// through rodpull's own measurements), and LAMMPS data files as beds for `pull --bed`.
#include <string>
#include <vector>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/io/lammps_dump.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::app {

/// True when `path` starts with the HDF5 signature (a bed.h5 or checkpoint), false otherwise.
bool is_hdf5_file(const std::string& path);

/// The bed of `pull --bed` as a simulation ready for the withdrawal: a bed.h5 (contact history
/// included) or a LAMMPS data file (`atom_style sphere`, type 1 grains, type 2 rod spheres, no
/// contact history: the forces are evaluated once as LAMMPS's setup does, springs at zero). The
/// container comes from the scenario. Throws InputError when a grain lies outside the scenario's
/// container, the file has no rod or no grains, or its rod does not match the scenario (sphere
/// diameter, bottom at container.fill_height_m - rod.depth_m).
Simulation load_bed(const scenario::Scenario& s, const std::string& path);

/// A deposited bed from a LAMMPS data file (checked as for load_bed), set up at the preparation
/// time step and skin, for `prepare --bed` (scenario::relax_bed).
Simulation load_deposited_bed(const scenario::Scenario& s, const std::string& path);

struct ExportRequest {
  std::string input;               ///< SCENARIO.toml, BED.h5 (its own scenario), or empty (default scenario)
  std::string bed;                 ///< optional bed (bed.h5 or LAMMPS data file) for the scenario
  std::vector<std::string> sets;   ///< --set overrides
  std::string out;                 ///< directory to create (never overwritten)
};

/// `export-lammps`: writes OUT/in.rodpull, the data file, scenario.toml and export.json. Exit 1
/// (InputError) before anything is written for what LAMMPS cannot express.
void export_lammps(const ExportRequest& request);

/// `import-lammps`: reads DIR (written by export_lammps, then run by LAMMPS) and writes the run
/// directory OUT: scenario.toml, timeseries.csv, result.json (rodpull's steady-force analysis),
/// run.json, dumps/withdrawal.dump (rodpull's dump layout).
void import_lammps(const std::string& dir, const std::string& out, bool force);

/// The particle frames of an exported LAMMPS run (DIR/withdrawal.dump): positions, radii,
/// velocities, forces (before fix freeze zeroes the rod's) and stress/atom, with the step counted
/// from the start of the withdrawal. This is the hook for per-particle measurements of imported
/// runs: import_lammps writes the dumps through it.
void for_each_lammps_frame(const std::string& dir, const std::function<void(const io::ParticleFrame&)>& on_frame);

}  // namespace rodpull::app
