#include "rodpull/geometry/rod.hpp"

#include <cmath>
#include <numbers>

namespace rodpull {

int RodSpec::ring_count() const {
  const double usable = length - sphere_diameter;
  const int n = static_cast<int>(std::floor(usable / ring_spacing + 1e-9)) + 1;
  return n < 1 ? 1 : n;
}

std::vector<Vec3> rod_sphere_centres(const RodSpec& rod) {
  std::vector<Vec3> out;
  const int rings = rod.ring_count();
  const double rr = 0.5 * rod.ring_diameter;
  const double dphi = 2.0 * std::numbers::pi / rod.spheres_per_ring;
  out.reserve(static_cast<std::size_t>(rings) * rod.spheres_per_ring);
  for (int k = 0; k < rings; ++k) {
    const double z = rod.bottom_z + 0.5 * rod.sphere_diameter + k * rod.ring_spacing;
    const double phase = (rod.stagger && (k % 2 == 1)) ? 0.5 * dphi : 0.0;
    for (int s = 0; s < rod.spheres_per_ring; ++s) {
      const double phi = phase + s * dphi;
      out.push_back({rr * std::cos(phi), rr * std::sin(phi), z});
    }
  }
  return out;
}

}  // namespace rodpull
