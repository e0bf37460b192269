#include "rodpull/io/dump.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/os.h>

namespace rodpull::io {

std::vector<double> pair_pressure(const Simulation& sim) {
  const auto& p = sim.particles();
  const auto& pl = sim.neighbors().pairs();
  std::vector<double> out(p.size(), 0.0);
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const Vec3& f = pl.force[k];
    if (f.x == 0.0 && f.y == 0.0 && f.z == 0.0) continue;
    const auto i = pl.first[k], j = pl.second[k];
    const Vec3 del = p.x[i] - p.x[j];
    const double r = norm(del);
    const double fn = dot(f, del) / r;  // > 0 when repulsive
    const double half_overlap = 0.5 * (p.radius[i] + p.radius[j] - r);
    out[i] += (p.radius[i] - half_overlap) * fn;
    out[j] += (p.radius[j] - half_overlap) * fn;
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    out[i] /= 3.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3);
  return out;
}

void append_dump_frame(const std::string& path, const Simulation& sim, double container_radius) {
  const auto& p = sim.particles();
  const auto pressure = pair_pressure(sim);
  double zmax = 0.0;
  for (const Vec3& x : p.x) zmax = std::max(zmax, x.z);
  auto out = fmt::output_file(path, fmt::file::WRONLY | fmt::file::CREATE | fmt::file::APPEND);
  out.print("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n", sim.step_count(), p.size());
  out.print("{:.9e} {:.9e}\n{:.9e} {:.9e}\n{:.9e} {:.9e}\n", -container_radius, container_radius, -container_radius,
            container_radius, 0.0, zmax + 1e-3);
  out.print("ITEM: ATOMS id type radius x y z vx vy vz fx fy fz pressure\n");
  for (std::size_t i = 0; i < p.size(); ++i)
    out.print("{} {} {:.9e} {:.12e} {:.12e} {:.12e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e}\n", p.id[i] + 1,
              p.species[i] == Species::rod ? 2 : 1, p.radius[i], p.x[i].x, p.x[i].y, p.x[i].z, p.v[i].x, p.v[i].y,
              p.v[i].z, p.force[i].x, p.force[i].y, p.force[i].z, pressure[i]);
}

}  // namespace rodpull::io
