#pragma once
/// \file Non-overlapping initial placement of grains in the container (before pouring/settling).
#include <cstdint>
#include <vector>

#include "rodpull/core/rng.hpp"
#include "rodpull/core/vec3.hpp"

namespace rodpull {

/// Grain-size distribution of the paper's "10% polydispersity" (physics.md §4.1 item 5).
enum class SizeDistribution {
  uniform,   ///< diameter uniform in [1 - w, 1 + w] Dg (LAMMPS `diam range`), the default
  gaussian,  ///< Gaussian with sigma/mean = w, truncated at +-3 sigma
};

struct LatticeFill {
  double container_radius = 0.0;  ///< [m]
  double exclusion_radius = 0.0;  ///< no grain centre closer than this to the axis (the rod) [m]
  double z_bottom = 0.0;          ///< lowest grain centre at least this high [m]
  double mean_diameter = 0.0;     ///< Dg [m]
  double polydispersity = 0.1;    ///< w
  SizeDistribution distribution = SizeDistribution::uniform;
  double spacing_factor = 1.2;  ///< lattice spacing / largest diameter
  double jitter = 0.04;         ///< random displacement, in units of Dg (kept overlap-free)
  double speed = 0.0;           ///< each velocity component uniform in +-speed [m/s]
  std::size_t count = 0;        ///< grains to place
  std::uint64_t seed = 1;
};

struct PlacedGrain {
  Vec3 x;
  Vec3 v;
  double diameter;
};

/// Largest diameter the distribution can produce.
double max_diameter(double mean, double w, SizeDistribution d);
/// Draw one diameter.
double draw_diameter(Rng& rng, double mean, double w, SizeDistribution d);

/// Simple-cubic lattice, layer by layer from z_bottom, inside the cylinder and outside the
/// exclusion radius, until `count` grains are placed. Throws InputError if nothing fits.
std::vector<PlacedGrain> lattice_fill(const LatticeFill& spec);

}  // namespace rodpull
