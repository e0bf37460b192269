#pragma once
/// \file The rod-withdrawal experiment of a scenario as one LAMMPS input deck (`export-lammps`).
///
/// The deck reads a data file and runs, in SI units, the physics of rodpull's Simulation with
/// the scenario's values: pair gran/hertz/history (Kn Kt gamma_n gamma_t mu dampflag), fix
/// wall/gran hertz/history zcylinder and zplane on the grains, gravity and nve/sphere on the
/// grains, the rod moved by fix move (linear, or variable when the scenario rests it first) and,
/// for the default m_eff rule (rod.mass_rule = infinite, physics.md §1.6), fix freeze on the rod: pair
/// gran then uses m_eff = m_grain in grain-rod contacts, as rodpull does.
///
/// Two variants:
///  - from a bed: the data file is the bed; the deck runs the withdrawal;
///  - from a scenario: the data file holds rodpull's poured grains (scenario::initial_state) and
///    the deck first runs rodpull's preparation protocol (scenario/prepare.hpp), phase by phase:
///    drag-limited sedimentation with mu_prep (drag F = -c m v as fix addforce of atom-style
///    variables), trim at the fill height, mu restored, quenched relaxation blocks, final steps at
///    the withdrawal time step; it writes the bed (`prepared.data`) and then withdraws.
///
/// Output (in the directory LAMMPS runs in): `rodforce.txt` every output.sample_every steps and
/// `rodforce_last.txt` at the last step (`step fx fy fz rod_displacement kinetic_energy normal_force
/// rod_contacts`, SI; fx..fz the total contact force of the grains on the rod; normal_force the sum
/// of the grain-rod normal forces, from pair single() at the end of the step), `withdrawal.dump` (id type radius x y z
/// vx vy vz, f_fall[1..3] = each atom's force before fix freeze zeroes the rod's, c_stress[1..6] = compute stress/atom
/// NULL pair), the per-contact dumps of the field measurements (field_atoms, field_pairs, rod_atoms, rod_pairs: see
/// contacts.hpp) and `RODPULL:` lines in the log that `import-lammps` reads. The withdrawal's step counter
/// starts at 0 (steps are counted from the start of the withdrawal).
#include <cstdint>
#include <string>

#include "rodpull/scenario/scenario.hpp"

namespace rodpull::io {

/// File names shared by export-lammps and import-lammps.
namespace lammps_files {
inline constexpr const char* deck = "in.rodpull";
inline constexpr const char* bed = "bed.data";            ///< the bed (bed export)
inline constexpr const char* initial = "initial.data";    ///< the poured grains (scenario export)
inline constexpr const char* prepared = "prepared.data";  ///< the bed LAMMPS prepared (scenario export)
inline constexpr const char* record = "rodforce.txt";
inline constexpr const char* record_last = "rodforce_last.txt";
inline constexpr const char* dump = "withdrawal.dump";
inline constexpr const char* manifest = "export.json";
inline constexpr const char* field_atoms = "field_atoms.dump";  ///< every atom, every measure.field_every steps
inline constexpr const char* field_pairs = "field_pairs.dump";  ///< every touching pair, same steps
inline constexpr const char* rod_atoms = "rod_atoms.dump";      ///< grains near the rod, every timeseries row
inline constexpr const char* rod_pairs = "rod_pairs.dump";      ///< pairs near the rod, same steps
inline constexpr const char* log = "log.lammps";
}  // namespace lammps_files

/// What the deck writes besides the rod-force record, and how often (`export-lammps --diagnostics`).
/// Full per-contact output is what makes the exported deck dearer than a bare withdrawal deck:
/// every atom and every touching pair each measure.field_every steps, and the rod zone's dynamic
/// group updated every step.
struct DeckOutputs {
  std::uint64_t field_every = 0;  ///< steps between field frames (every atom and pair); 0: first and last only
  std::uint64_t zone_every = 1;   ///< steps between updates of the rod zone's dynamic group
};

/// `standard` (the default): the rod zone updated on the record's own rows (every
/// output.sample_every steps: its frames come at those steps, and import-lammps checks every
/// row's contact count against the record's), field frames at most kStandardFieldFrames per
/// withdrawal on multiples of measure.field_every. `full`: the zone every step, a field frame
/// every measure.field_every steps, as rodpull's own withdrawal measures its fields.
enum class DeckDiagnostics { standard, full };
inline constexpr std::uint64_t kStandardFieldFrames = 20;
DeckOutputs deck_outputs(const scenario::Scenario& s, DeckDiagnostics diagnostics);

/// The deck as text. `prepare`: the scenario variant (reads lammps_files::initial), otherwise
/// the bed variant (reads lammps_files::bed). `rod_zone_radius` [m]: the distance from the axis
/// within which every grain that touches the rod has its centre (the rod's reach plus the largest
/// grain radius, with a margin): the zone of the per-row contact output. Throws InputError, with the reason, for what
/// LAMMPS cannot run as rodpull does instead of writing a different experiment:
///   - withdrawal.mode = force (the creep meter advances the rod only while the measured force
///     is below R t: the rod's path depends on the force history, and fix move prescribes the
///     motion as a function of time only).
std::string lammps_experiment_deck(const scenario::Scenario& s, bool prepare, double rod_zone_radius,
                                   const DeckOutputs& outputs);

}  // namespace rodpull::io
