#include "rodpull/io/dump.hpp"
#include "rodpull/io/files.hpp"

#include <algorithm>

#include <fmt/core.h>

namespace rodpull::io {

void write_dump_frame(AppendFile& out, std::uint64_t step, const ParticleStore& p, std::span<const double> pressure,
                      double container_radius) {
  double zmax = 0.0;
  for (const Vec3& x : p.x) zmax = std::max(zmax, x.z);
  out.write(fmt::format("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n", step, p.size()));
  out.write(fmt::format("{:.9e} {:.9e}\n{:.9e} {:.9e}\n{:.9e} {:.9e}\n", -container_radius, container_radius,
                        -container_radius, container_radius, 0.0, zmax + 1e-3));
  out.write("ITEM: ATOMS id type radius x y z vx vy vz fx fy fz pressure\n");
  for (std::size_t i = 0; i < p.size(); ++i)
    out.write(fmt::format("{} {} {:.9e} {:.12e} {:.12e} {:.12e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e} {:.6e}\n",
                          p.id[i] + 1, p.species[i] == Species::rod ? 2 : 1, p.radius[i], p.x[i].x, p.x[i].y, p.x[i].z,
                          p.v[i].x, p.v[i].y, p.v[i].z, p.force[i].x, p.force[i].y, p.force[i].z, pressure[i]));
}

void append_dump_frame(const std::string& path, const Simulation& sim, double container_radius,
                       const measure::StressOptions& stress) {
  AppendFile out(path, false);
  write_dump_frame(out, sim.step_count(), sim.particles(), measure::particle_pressure(sim, stress), container_radius);
  out.close();
}

}  // namespace rodpull::io
