#pragma once
/// \file Particle frames in the LAMMPS text dump format, which Ovito reads:
/// `id type radius x y z vx vy vz fx fy fz pressure [omegax omegay omegaz tqx tqy tqz]` (type 1
/// grain, 2 rod; SI).
#include <cstdint>
#include <span>
#include <string>

#include "rodpull/core/particles.hpp"
#include "rodpull/io/files.hpp"

namespace rodpull::io {

/// Whether a frame carries angular velocity and torque (`omegax omegay omegaz tqx tqy tqz` after
/// `pressure`): rodpull's own runs do; frames converted from a LAMMPS run whose dump has neither
/// do not (rather than zeros that would read as a state at rest).
enum class DumpRotation { without, with };

/// Write one frame of particles `p` at `step` with their pressures [Pa] to `out` (the layout of
/// FrameOutput, frames.hpp; import-lammps converts LAMMPS's frames with it).
void write_dump_frame(AppendFile& out, std::uint64_t step, const ParticleStore& p, std::span<const double> pressure,
                      double container_radius, DumpRotation rotation = DumpRotation::without);

}  // namespace rodpull::io
