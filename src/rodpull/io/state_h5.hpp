#pragma once
/// \file Complete simulation states in HDF5 (bed.h5, checkpoints): particles, wall histories,
/// rod reference positions and motion, and every pair's tangential history keyed by ids.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "rodpull/engine/simulation.hpp"

namespace rodpull::io {

/// Where a withdrawal stood at a checkpoint: what a resumed run needs beyond the simulation
/// itself to go on as if it had never been interrupted.
struct WithdrawalCheckpoint {
  std::uint64_t start_step = 0;        ///< step count when the withdrawal phase began
  std::uint64_t done = 0;              ///< steps of the phase done
  std::uint64_t timeseries_bytes = 0;  ///< length of timeseries.csv.partial at the checkpoint
  std::uint64_t dump_bytes = 0;        ///< length of the withdrawal dump at the checkpoint
  /// Running sums of measurements taken during the withdrawal, by name (e.g. time-averaged
  /// fields): saved bit for bit so that their averages do not change with a resume.
  std::map<std::string, std::vector<double>> accumulators;
};

struct SavedState {
  ParticleStore particles;
  std::vector<Vec3> shear_side, shear_floor, x_ref;
  std::vector<SavedHistory> history;  ///< every contact's history keyed by ids
  /// The pair list as it was (order, history, last forces) and the positions at its build;
  /// present in states of format 2 (exact_pairs), which continue bit for bit.
  PairList pairs;
  std::vector<Vec3> x_at_build;
  double list_skin = 0.0;  ///< skin the list was built with [m]
  /// The walls' forces of the last evaluation (format 3; empty in older files).
  std::vector<Vec3> wall_force_side, wall_force_floor;
  bool exact_pairs = false;
  KinematicMotion motion;
  Vec3 kinematic_force;
  std::uint64_t step = 0;
  std::uint64_t rebuilds = 0;
  std::string scenario_toml;                       ///< the resolved scenario that produced the state
  std::optional<WithdrawalCheckpoint> withdrawal;  ///< set in withdrawal checkpoints only
};

/// Refuse (InputError naming the source, the particle, the value and what is allowed) a particle
/// state that no simulation can start from: an unknown species, a radius or mass that is not
/// finite and positive, a non-finite position, velocity, angular velocity, force or torque, or a
/// duplicate id. read_state calls it; so do the readers of LAMMPS data files and dumps.
void validate_particles(const ParticleStore& p, const std::string& source);

/// Write the state atomically to `path` (temporary + rename); with `withdrawal`, a checkpoint
/// of a withdrawal. The same state gives the same bytes (no time stamps in the file).
void write_state(const std::string& path, const Simulation& sim, const std::string& scenario_toml,
                 const WithdrawalCheckpoint* withdrawal = nullptr);

/// Read a state written by write_state. Throws InputError naming the file if it is not one.
SavedState read_state(const std::string& path);

/// A simulation continuing the saved state with the given configuration: bit for bit as the
/// saved one would have gone on when the state has its exact pair list (format 2).
Simulation restore(SavedState state, const SimulationConfig& config);

}  // namespace rodpull::io
