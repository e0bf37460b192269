#pragma once
/// \file Particle frames in the LAMMPS text dump format, which Ovito reads:
/// `id type radius x y z vx vy vz fx fy fz pressure` (type 1 grain, 2 rod; SI).
#include <string>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/measure/stress.hpp"

namespace rodpull::io {

/// Append one frame to `path`; the pressure column is P_i = -tr(sigma_i)/3 of paper Eq. (3) with
/// the given stress options (measure/stress.hpp) [Pa].
void append_dump_frame(const std::string& path, const Simulation& sim, double container_radius,
                       const measure::StressOptions& stress = {});

}  // namespace rodpull::io
