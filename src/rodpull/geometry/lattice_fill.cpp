#include "rodpull/geometry/lattice_fill.hpp"

#include <cmath>
#include <string>

#include "rodpull/core/error.hpp"

namespace rodpull {

double max_diameter(double mean, double w, SizeDistribution d) {
  return d == SizeDistribution::uniform ? mean * (1.0 + w) : mean * (1.0 + 3.0 * w);
}

double draw_diameter(Rng& rng, double mean, double w, SizeDistribution d) {
  if (d == SizeDistribution::uniform) return mean * rng.uniform(1.0 - w, 1.0 + w);
  for (;;) {
    const double z = rng.normal();
    if (std::fabs(z) <= 3.0) return mean * (1.0 + w * z);
  }
}

std::vector<PlacedGrain> lattice_fill(const LatticeFill& s) {
  Rng rng(s.seed);
  const double dmax = max_diameter(s.mean_diameter, s.polydispersity, s.distribution);
  const double a = s.spacing_factor * dmax;
  // Jitter cannot close the gap a - dmax between lattice neighbours.
  const double jit = std::min(s.jitter * s.mean_diameter, 0.49 * (a - dmax));
  const double r_out = s.container_radius - 0.5 * dmax - jit;
  const double r_in = s.exclusion_radius + jit;
  if (r_out <= r_in) throw InputError("lattice fill: no room between the rod and the container wall");
  const int nside = static_cast<int>(std::floor(r_out / a));
  std::vector<std::pair<double, double>> sites;
  for (int iy = -nside; iy <= nside; ++iy)
    for (int ix = -nside; ix <= nside; ++ix) {
      const double x = ix * a, y = iy * a;
      const double rr = std::sqrt(x * x + y * y);
      if (rr <= r_out && rr >= r_in) sites.emplace_back(x, y);
    }
  if (sites.empty()) throw InputError("lattice fill: the container is too narrow for one grain");

  std::vector<PlacedGrain> out;
  out.reserve(s.count);
  double z = s.z_bottom + 0.5 * dmax + jit;
  while (out.size() < s.count) {
    for (const auto& [x, y] : sites) {
      if (out.size() == s.count) break;
      PlacedGrain g;
      g.diameter = draw_diameter(rng, s.mean_diameter, s.polydispersity, s.distribution);
      g.x = {x + rng.uniform(-jit, jit), y + rng.uniform(-jit, jit), z + rng.uniform(-jit, jit)};
      const double rr = std::sqrt(g.x.x * g.x.x + g.x.y * g.x.y);
      if (rr > s.container_radius - 0.5 * g.diameter) {
        const double scale = (s.container_radius - 0.5 * g.diameter) / rr;
        g.x.x *= scale;
        g.x.y *= scale;
      }
      g.v = {rng.uniform(-s.speed, s.speed), rng.uniform(-s.speed, s.speed), rng.uniform(-s.speed, s.speed)};
      out.push_back(g);
    }
    z += a;
  }
  return out;
}

}  // namespace rodpull
