#pragma once
/// \file Complete simulation states in HDF5 (bed.h5, checkpoints): particles, wall histories,
/// rod reference positions and motion, and every pair's tangential history keyed by ids.
#include <cstdint>
#include <string>
#include <vector>

#include "rodpull/engine/simulation.hpp"

namespace rodpull::io {

struct SavedState {
  ParticleStore particles;
  std::vector<Vec3> shear_side, shear_floor, x_ref;
  std::vector<SavedHistory> history;
  KinematicMotion motion;
  Vec3 kinematic_force;
  std::uint64_t step = 0;
  std::uint64_t rebuilds = 0;
  std::string scenario_toml;           ///< the resolved scenario that produced the state
  std::uint64_t withdrawal_start = 0;  ///< withdrawal progress (checkpoints); 0 for a bed
  std::uint64_t withdrawal_done = 0;
  bool in_withdrawal = false;
};

/// Write the state atomically to `path`.
void write_state(const std::string& path, const Simulation& sim, const std::string& scenario_toml,
                 bool in_withdrawal = false, std::uint64_t withdrawal_start = 0, std::uint64_t withdrawal_done = 0);

/// Read a state written by write_state. Throws InputError naming the file if it is not one.
SavedState read_state(const std::string& path);

/// A simulation continuing the saved state with the given configuration.
Simulation restore(SavedState state, const SimulationConfig& config);

}  // namespace rodpull::io
