#pragma once
/// \file A bed of grains released from a lattice around the paper's rod in the container, with
/// Table 1 physics. Used by the engine demonstration and by the tests that need a realistic,
/// many-contact state; the scenario layer prepares production beds.
#include <cstdint>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/geometry/rod.hpp"

namespace rodpull {

struct SettlingBedSpec {
  std::size_t grains = 2000;
  double container_diameter = 20.0e-3;  ///< [m]
  double grain_diameter = 1.6e-3;       ///< mean Dg [m]
  double rod_bottom = 10.0e-3;          ///< [m]
  double rod_length = 40.0e-3;          ///< [m]
  double skin = 0.2e-3;                 ///< [m]
  double initial_speed = 0.03;          ///< random velocity components +- this [m/s]
  double lattice_spacing = 1.2;         ///< lattice spacing / largest grain diameter
  std::uint64_t seed = 4928459;
};

/// The bed just released (not yet settled), with `setup()` not yet called.
Simulation make_settling_bed(const SettlingBedSpec& spec);

}  // namespace rodpull
