#pragma once
/// \file Particle frames in the LAMMPS text dump format, which Ovito reads:
/// `id type radius x y z vx vy vz fx fy fz pressure` (type 1 grain, 2 rod; SI).
#include <string>
#include <vector>

#include "rodpull/engine/simulation.hpp"

namespace rodpull::io {

/// Per-particle pressure P_i = (1/(3 V_i)) sum_j a_ij (f_ij . n_ij), a_ij = R_i - delta/2, from
/// the pair contacts (paper Eq. 3 trace, spec §2.2; wall contacts are not included here) [Pa].
std::vector<double> pair_pressure(const Simulation& sim);

/// Append one frame to `path`.
void append_dump_frame(const std::string& path, const Simulation& sim, double container_radius);

}  // namespace rodpull::io
