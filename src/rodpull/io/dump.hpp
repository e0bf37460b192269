#pragma once
/// \file Particle frames in the LAMMPS text dump format, which Ovito reads:
/// `id type radius x y z vx vy vz fx fy fz pressure` (type 1 grain, 2 rod; SI).
#include <cstdint>
#include <span>
#include <string>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/measure/stress.hpp"

namespace rodpull::io {

/// Append one frame to `path`; the pressure column is P_i = -tr(sigma_i)/3 of paper Eq. (3) with
/// the given stress options (measure/stress.hpp) [Pa].
void append_dump_frame(const std::string& path, const Simulation& sim, double container_radius,
                       const measure::StressOptions& stress = {});

/// Write one frame of particles `p` at `step` with their pressures [Pa] to `out` (the layout of
/// append_dump_frame; import-lammps converts LAMMPS's frames with it).
void write_dump_frame(AppendFile& out, std::uint64_t step, const ParticleStore& p, std::span<const double> pressure,
                      double container_radius);

}  // namespace rodpull::io
