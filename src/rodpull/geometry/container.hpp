#pragma once
/// \file The container: the inside of a vertical cylinder and a floor, moving together as one
/// rigid body when it is vibrated (issue 29), otherwise at rest with its axis at x = y = 0.
/// Walls use the pair law with the wall rules of physics.md §1.8 (LAMMPS `fix wall/gran`
/// `zcylinder` and `zplane`): the wall is infinitely heavy and does not spin; a moving wall
/// enters the law through its velocity in the relative velocity (LAMMPS `wiggle`).
#include <cmath>
#include <cstdint>
#include <numbers>

#include "rodpull/contact/hertz_history.hpp"
#include "rodpull/core/vec3.hpp"

namespace rodpull {

/// The direction in which the container is shaken.
enum class VibrationAxis {
  vertical,    ///< along z: the floor moves, the side wall slides along itself
  horizontal,  ///< along x: the side wall moves, the floor slides under the grains
};

/// A sinusoidal vibration of the whole container, displacement A (1 - cos w t) along its axis
/// and velocity A w sin w t, t counted from first_step, with w = 2 pi / period. This is the
/// motion of LAMMPS `fix wall/gran ... wiggle` (its time origin the step the fix is defined),
/// written in LAMMPS's order of operations so that an exported deck moves its walls with the
/// same bits. The (1 - cos) form starts and ends (at whole periods) at rest at home, so neither
/// switching it on nor off gives the grains a jump in wall velocity.
struct Vibration {
  double amplitude = 0.0;  ///< A [m]; 0: no vibration
  double period = 0.0;     ///< 1/f [s]
  VibrationAxis axis = VibrationAxis::vertical;
  std::uint64_t first_step = 0;  ///< the step of t = 0
  std::uint64_t end_step = 0;    ///< from this step on the container rests at home again

  [[nodiscard]] bool enabled() const { return amplitude > 0.0 && period > 0.0; }
  [[nodiscard]] bool active_at(std::uint64_t step) const { return enabled() && step >= first_step && step < end_step; }
  /// w = 2 pi / period, as LAMMPS forms it.
  [[nodiscard]] double angular_frequency() const { return 2.0 * std::numbers::pi / period; }
  /// w t at `step`, as LAMMPS forms it: (w * steps since the origin) * dt.
  [[nodiscard]] double phase_at(std::uint64_t step, double dt) const {
    return angular_frequency() * static_cast<double>(step - first_step) * dt;
  }
  /// The farthest the container gets from home along its axis [m].
  [[nodiscard]] double reach() const { return enabled() ? 2.0 * amplitude : 0.0; }
};

/// Where the container is at one instant, and how fast it moves.
struct ContainerPose {
  double axis_x = 0.0, axis_y = 0.0;  ///< the cylinder's axis [m]
  double floor_z = 0.0;               ///< the floor's height [m]
  Vec3 velocity{};                    ///< of the walls [m/s]
  double phase = 0.0;                 ///< w t of the vibration, 0 when at rest [rad]
};

struct Container {
  double radius = 0.0;   ///< inner radius Rc [m]; <= 0 disables the side wall
  double floor_z = 0.0;  ///< floor height at home [m]
  bool has_floor = true;
  ContactParams wall;  ///< wall law (same Kn, Kt, gammas as the grains; own mu)
  Vibration vibration;

  /// The container at rest at home.
  [[nodiscard]] ContainerPose home() const {
    ContainerPose p;
    p.floor_z = floor_z;
    return p;
  }
  /// The container at `step` of a run with time step dt.
  [[nodiscard]] ContainerPose pose_at(std::uint64_t step, double dt) const {
    ContainerPose p = home();
    if (!vibration.active_at(step)) return p;
    const double a = vibration.amplitude;
    const double arg = vibration.phase_at(step, dt);
    // LAMMPS: lo + A - A cos(arg) for the wall whose own axis it is, A w sin(arg) for all.
    const double speed = a * vibration.angular_frequency() * std::sin(arg);
    if (vibration.axis == VibrationAxis::vertical) {
      p.floor_z = floor_z + a - a * std::cos(arg);
      p.velocity.z = speed;
    } else {
      p.axis_x = 0.0 + a - a * std::cos(arg);
      p.velocity.x = speed;
    }
    p.phase = arg;
    return p;
  }
  /// How far `pose` is from home along the vibration's axis [m] (the timeseries' column).
  [[nodiscard]] double displacement(const ContainerPose& pose) const {
    return vibration.axis == VibrationAxis::vertical ? pose.floor_z - floor_z : pose.axis_x;
  }
  /// The vibration's phase at `pose`, modulo 2 pi [rad]; 0 at rest.
  [[nodiscard]] static double phase_in_period(const ContainerPose& pose) {
    return std::fmod(pose.phase, 2.0 * std::numbers::pi);
  }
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

/// Side-wall contact from inside (`zcylinder`), x relative to the cylinder's axis: R_eff =
/// R_i r_w/(r_w + R_i) with r_w = -2 Rc inside and +2 Rc outside (physics.md §1.8), i.e.
/// ~ R_i (1 + R_i/(2 Rc)) for a concave wall.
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

/// The side-wall contact of a grain at x with the container posed as `pose`.
inline WallContact side_contact(const Vec3& x, double radius, const Container& box, const ContainerPose& pose) {
  return cylinder_contact({x.x - pose.axis_x, x.y - pose.axis_y, x.z}, radius, box.radius);
}

/// Force of one wall on a particle; `shear` is that particle's history with this wall and is
/// reset when the contact is lost, as in LAMMPS. v_wall: the wall's velocity.
inline ContactForce wall_force(const WallContact& c, double radius, double mass, const Vec3& v, const Vec3& omega,
                               Vec3& shear, const ContactParams& p, double dt, bool update, const Vec3& v_wall = {}) {
  if (!c.touching || c.r == 0.0) {
    shear = {};
    return {};
  }
  return hertz_history(c.del, c.r, radius - c.r, c.r_eff, v - v_wall, radius * omega, mass, shear, p, dt, update);
}

}  // namespace rodpull
