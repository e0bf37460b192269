#pragma once
/// \file The container: the inside of a vertical cylinder (axis x = y = 0) and a floor.
/// Walls use the pair law with the wall rules of physics.md §1.8 (LAMMPS `fix wall/gran`
/// `zcylinder` and `zplane`): the wall is infinitely heavy and does not move or spin.
#include <cmath>

#include "rodpull/contact/hertz_history.hpp"
#include "rodpull/core/vec3.hpp"

namespace rodpull {

struct Container {
  double radius = 0.0;   ///< inner radius Rc [m]; <= 0 disables the side wall
  double floor_z = 0.0;  ///< floor height [m]
  bool has_floor = true;
  ContactParams wall;  ///< wall law (same Kn, Kt, gammas as the grains; own mu)
};

/// Geometry of one wall contact: del points from the contact point to the centre.
struct WallContact {
  bool touching = false;
  Vec3 del;
  double r = 0.0;      ///< |del|
  double r_eff = 0.0;  ///< radius in the sqrt(delta R_eff) prefactor
};

/// Floor contact (`zplane`): R_eff = R_i.
inline WallContact floor_contact(const Vec3& x, double radius, double floor_z) {
  const double dz = x.z - floor_z;
  WallContact c;
  if (dz * dz > radius * radius) return c;
  c.touching = true;
  c.del = {0.0, 0.0, dz};
  c.r = std::fabs(dz);
  c.r_eff = radius;
  return c;
}

/// Side-wall contact from inside (`zcylinder`): R_eff = R_i r_w/(r_w + R_i) with r_w = -2 Rc
/// inside and +2 Rc outside (physics.md §1.8), i.e. ~ R_i (1 + R_i/(2 Rc)) for a concave wall.
inline WallContact cylinder_contact(const Vec3& x, double radius, double cyl_radius) {
  WallContact c;
  const double rho = std::sqrt(x.x * x.x + x.y * x.y);
  const double gap = cyl_radius - rho;
  if (gap > radius || rho == 0.0) return c;
  const double s = -gap / rho;
  c.del = {s * x.x, s * x.y, 0.0};
  c.r = std::fabs(gap);
  if (c.r * c.r > radius * radius) return c;
  c.touching = true;
  const double r_wall = rho < cyl_radius ? -2.0 * cyl_radius : 2.0 * cyl_radius;
  c.r_eff = radius * r_wall / (r_wall + radius);
  return c;
}

/// Force of one wall on a particle; `shear` is that particle's history with this wall and is
/// reset when the contact is lost, as in LAMMPS.
inline ContactForce wall_force(const WallContact& c, double radius, double mass, const Vec3& v, const Vec3& omega,
                               Vec3& shear, const ContactParams& p, double dt, bool update) {
  if (!c.touching || c.r == 0.0) {
    shear = {};
    return {};
  }
  return hertz_history(c.del, c.r, radius - c.r, c.r_eff, v, radius * omega, mass, shear, p, dt, update);
}

}  // namespace rodpull
