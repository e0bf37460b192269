#include "rodpull/io/dump.hpp"
#include "rodpull/io/files.hpp"

#include <algorithm>

#include <fmt/core.h>

namespace rodpull::io {

void write_dump_frame(AppendFile& out, std::uint64_t step, const ParticleStore& p, std::span<const double> pressure,
                      double container_radius, DumpRotation rotation) {
  double zmax = 0.0;
  for (const Vec3& x : p.x) zmax = std::max(zmax, x.z);
  out.write(fmt::format("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n", step, p.size()));
  out.write(fmt::format("{:.9e} {:.9e}\n{:.9e} {:.9e}\n{:.9e} {:.9e}\n", -container_radius, container_radius,
                        -container_radius, container_radius, 0.0, zmax + 1e-3));
  const bool spin = rotation == DumpRotation::with;
  out.write(spin ? "ITEM: ATOMS id type radius x y z vx vy vz fx fy fz pressure omegax omegay omegaz tqx tqy tqz\n"
                 : "ITEM: ATOMS id type radius x y z vx vy vz fx fy fz pressure\n");
  std::string line;
  for (std::size_t i = 0; i < p.size(); ++i) {
    line = fmt::format("{} {} {:.9e} {:.12e} {:.12e} {:.12e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e}",
                       p.id[i] + 1, p.species[i] == Species::rod ? 2 : 1, p.radius[i], p.x[i].x, p.x[i].y, p.x[i].z,
                       p.v[i].x, p.v[i].y, p.v[i].z, p.force[i].x, p.force[i].y, p.force[i].z, pressure[i]);
    if (spin)
      line += fmt::format(" {:.6e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e}", p.omega[i].x, p.omega[i].y, p.omega[i].z,
                          p.torque[i].x, p.torque[i].y, p.torque[i].z);
    line += '\n';
    out.write(line);
  }
}

}  // namespace rodpull::io
