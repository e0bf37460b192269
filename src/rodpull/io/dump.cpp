#include "rodpull/io/dump.hpp"
#include "rodpull/io/files.hpp"
#include "rodpull/io/text_rows.hpp"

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
  const auto rows = [&](std::size_t begin, std::size_t end, std::string& text) {
    for (std::size_t i = begin; i < end; ++i) {
      // "{} {} {:.9e} {:.12e} x3 {:.6e} x7 [{:.6e} x6]": the columns of the ITEM line above.
      append_integer(text, p.id[i] + 1);
      text += p.species[i] == Species::rod ? " 2 " : " 1 ";
      append_scientific(text, p.radius[i], 9);
      for (const double c : {p.x[i].x, p.x[i].y, p.x[i].z}) {
        text += ' ';
        append_scientific(text, c, 12);
      }
      for (const double c : {p.v[i].x, p.v[i].y, p.v[i].z, p.force[i].x, p.force[i].y, p.force[i].z, pressure[i]}) {
        text += ' ';
        append_scientific(text, c, 6);
      }
      if (spin)
        for (const double c : {p.omega[i].x, p.omega[i].y, p.omega[i].z, p.torque[i].x, p.torque[i].y, p.torque[i].z}) {
          text += ' ';
          append_scientific(text, c, 6);
        }
      text += '\n';
    }
    return end - begin;
  };
  out.write(rows_in_parallel(p.size(), rows).text);
}

}  // namespace rodpull::io
