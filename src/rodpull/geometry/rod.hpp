#pragma once
/// \file The paper's rod: a stack of rings of small kinematic spheres (paper §2.2).
#include <vector>

#include "rodpull/core/vec3.hpp"

namespace rodpull {

/// Rod built of rings of spheres. Defaults are the paper's, in metres for d = 1 mm:
/// spheres of 0.25d on a circle of 0.875d, 11 per ring, a ring every 0.25d, so that the
/// effective diameter is D = 0.875d + 0.25d = 1.125d.
struct RodSpec {
  double sphere_diameter = 0.25e-3;  ///< [m]
  double ring_diameter = 0.875e-3;   ///< diameter of the circle through sphere centres [m]
  int spheres_per_ring = 11;
  double ring_spacing = 0.25e-3;  ///< vertical distance between rings [m]
  bool stagger = true;            ///< rotate alternate rings by half a sphere spacing
  double bottom_z = 0.0;          ///< lowest point of the rod (bottom of the lowest spheres) [m]
  double length = 0.0;            ///< total length [m]

  /// Effective (outer) diameter D = ring diameter + sphere diameter [m].
  [[nodiscard]] double effective_diameter() const { return ring_diameter + sphere_diameter; }
  /// Number of rings that fit in `length` (at least one).
  [[nodiscard]] int ring_count() const;
};

/// Centres of the rod spheres, ring by ring from the bottom, axis at x = y = 0.
std::vector<Vec3> rod_sphere_centres(const RodSpec& rod);

}  // namespace rodpull
