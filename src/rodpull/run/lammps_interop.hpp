#pragma once
/// \file LAMMPS interoperability of the experiment: `export-lammps` (a scenario or a bed as a
/// LAMMPS run directory), `import-lammps` (a finished LAMMPS run as a rodpull run directory,
/// through rodpull's own measurements), and LAMMPS data files as beds for `pull --bed`.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/io/lammps/dump.hpp"
#include "rodpull/io/lammps/experiment.hpp"
#include "rodpull/io/lammps/log.hpp"
#include "rodpull/scenario/scenario.hpp"
#include "rodpull/scenario/withdraw.hpp"

namespace rodpull::run {

/// True when `path` starts with the HDF5 signature (a bed.h5 or checkpoint), false otherwise.
bool is_hdf5_file(const std::string& path);

/// The bed of `pull --bed` as a simulation ready for the withdrawal: a bed.h5 (contact history
/// included) or a LAMMPS data file (`atom_style sphere`, type 1 grains, type 2 rod spheres, no
/// contact history: the forces are evaluated once as LAMMPS's setup does, springs at zero; rodpull
/// id = LAMMPS id - 1). The
/// container comes from the scenario. Throws InputError when a grain lies outside the scenario's
/// container, the file has no rod or no grains, or its rod does not match the scenario (sphere
/// diameter, bottom at container.fill_height_m - rod.depth_m).
Simulation load_bed(const scenario::Scenario& s, const std::string& path);

/// A deposited bed from a LAMMPS data file (checked as for load_bed), set up at the preparation
/// time step and skin, for `prepare --bed` (scenario::relax_bed).
Simulation load_deposited_bed(const scenario::Scenario& s, const std::string& path);

struct ExportRequest {
  std::string input;              ///< SCENARIO.toml, BED.h5 (its own scenario), or empty (default scenario)
  std::string bed;                ///< optional bed (bed.h5 or LAMMPS data file) for the scenario
  std::vector<std::string> sets;  ///< --set overrides
  std::string out;                ///< directory to create (never overwritten)
  io::DeckDiagnostics diagnostics = io::DeckDiagnostics::standard;  ///< the deck's per-contact output
};

/// `export-lammps`: writes OUT/in.rodpull, the data file, scenario.toml and export.json. Exit 1
/// (InputError) before anything is written for what LAMMPS cannot express.
void export_lammps(const ExportRequest& request);

/// A finished LAMMPS run of an export, read and checked; nothing written yet.
struct LammpsImport {
  std::string dir;                        ///< the export directory LAMMPS ran in
  scenario::Scenario scenario;            ///< DIR/scenario.toml
  ParticleStore bed;                      ///< the bed before the withdrawal (bed.data or prepared.data)
  std::vector<scenario::Sample> samples;  ///< the rows of timeseries.csv, rodpull's step numbering
  std::uint64_t start_step = 0;           ///< rodpull step number of the withdrawal's start
  std::uint64_t steps = 0;                ///< withdrawal steps LAMMPS ran
  double dt = 0.0;                        ///< the time step the deck ran with (exact)
  io::LammpsLog log;
  nlohmann::json manifest;  ///< DIR/export.json
};

/// Reads DIR (written by export_lammps, then run by LAMMPS). Throws InputError naming the file for
/// a directory that is not an export, a run that did not finish, or a malformed record.
LammpsImport read_lammps_import(const std::string& dir);

/// The particle frames of the run (DIR/withdrawal.dump) in order, one at a time: positions, radii,
/// velocities, forces (of every atom, before fix freeze zeroes the rod's), stress/atom
/// [Pa m^3], masses from the bed (by id), rodpull ids (LAMMPS id - 1, as everywhere in rodpull),
/// and `step` in rodpull's numbering (as timeseries.csv).
/// The hook for per-particle measurements of imported runs (import_lammps writes its dumps
/// through it). Returns the number of frames.
std::size_t for_each_lammps_frame(const LammpsImport& run,
                                  const std::function<void(const io::ParticleFrame&)>& on_frame);

/// `import-lammps`: read_lammps_import, then the run directory OUT: scenario.toml, timeseries.csv,
/// result.json (rodpull's steady-force analysis, the keys of `run`), fields.h5, run.json, and
/// dumps/withdrawal.dump in rodpull's layout (pressure from stress/atom). The fields, N_jam and
/// the normal load on the rod come from the deck's per-contact dumps through rodpull's own
/// FieldAccumulator (io/lammps/contacts.hpp: normal forces of the force pass); each field frame
/// is checked against LAMMPS's stress/atom of the same forces (InputError, nothing written,
/// when they differ by more than rounding), and run.json's `contact_forces` records the check.
void import_lammps(const std::string& dir, const std::string& out, bool force);

}  // namespace rodpull::run
