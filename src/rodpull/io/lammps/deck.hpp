#pragma once
/// \file A LAMMPS input deck that runs the same physics as rodpull's Simulation.
///
/// The deck reads a data file (write_lammps_data) and sets up, in SI units:
///   pair gran/hertz/history (Kn Kt gamma_n gamma_t mu, dampflag 1), newton off,
///   fix wall/gran hertz/history zcylinder Rc and zplane floor NULL on the grains,
///   fix gravity and fix nve/sphere on the grains, fix move linear on the rod, and
///   fix freeze on the rod for KinematicMass::infinite (pair gran then uses m_eff = m_grain).
/// It runs `-var steps N` steps (default LammpsDeckOptions::default_steps), writes per-atom dumps
/// `dump.<step>.txt` (`id type x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz`,
/// %.17g, sorted by id) at chosen steps, and the total contact force on the rod to a text file
/// (`step fx fy fz` [N]). Things LAMMPS cannot express the same way throw InputError instead of
/// exporting something different.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rodpull/engine/simulation.hpp"

namespace rodpull {

struct LammpsDeckOptions {
  std::string data_file = "state.data";   ///< data file as the deck names it (relative to the run dir)
  std::uint64_t default_steps = 1000;     ///< steps when `-var steps` is not given
  Vec3 kinematic_velocity{};              ///< velocity of the rod [m/s] (fix move linear)
  std::vector<std::uint64_t> dump_steps;  ///< steps (counted from the data file) of per-atom dumps
  std::uint64_t rod_force_every = 0;      ///< interval of the rod-force record; 0: none
  std::string rod_force_file = "rodforce.txt";
  std::uint64_t thermo_every = 1000;  ///< thermo output interval
};

/// The `wiggle` keyword of fix wall/gran that moves the container as `v` does (" wiggle z A
/// period", empty when v is not enabled), for a deck whose fixes are defined at the vibration's
/// first step and that runs `steps` steps. Throws InputError, naming `what` (the scenario keys or
/// the configuration) and why, where LAMMPS cannot express it:
///   - a horizontal vibration: fix wall/gran wiggles a zcylinder only along its axis;
///   - a vibration that starts after the deck's first step or stops before its last: wiggle
///     starts when its fix is defined and never stops, and a fix defined anew loses the wall
///     contacts' history.
std::string lammps_wiggle(const Vibration& v, std::uint64_t deck_first_step, std::uint64_t steps,
                          const std::string& what);

/// The deck as text. Throws InputError for a configuration LAMMPS cannot reproduce:
///   - `drag` > 0: rodpull's drag is F = -drag m v (a rate); fix viscous applies F = -gamma v
///     with one gamma [kg/s] per type, which differs for polydisperse grains;
///   - non-positive dt, negative skin, coefficients outside pair gran's accepted ranges;
///   - a vibration lammps_wiggle cannot write (its first step must be 0, the data file's).
std::string lammps_deck(const SimulationConfig& config, const LammpsDeckOptions& options);

/// Write lammps_deck() to `file`; throws RunError when it cannot be written.
void write_lammps_deck(const std::filesystem::path& file, const SimulationConfig& config,
                       const LammpsDeckOptions& options);

}  // namespace rodpull
