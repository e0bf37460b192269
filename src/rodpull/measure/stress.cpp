#include "rodpull/measure/stress.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"
#include "rodpull/geometry/container.hpp"

namespace rodpull::measure {
namespace {

/// sigma += s f (x) n, the outer product scaled.
void add_outer(Tensor3& t, double s, const Vec3& f, const Vec3& n) {
  const double fa[3] = {f.x, f.y, f.z};
  const double nb[3] = {n.x, n.y, n.z};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) t.c[3 * a + b] += s * fa[a] * nb[b];
}

/// A wall contact: the centre-to-contact vector is -(R - delta/2) n, n from the wall to the centre.
void add_wall(Tensor3& t, const WallContact& c, double radius, const Vec3& f) {
  if (!c.touching || c.r == 0.0) return;
  const double overlap = radius - c.r;
  add_outer(t, -(radius - 0.5 * overlap) / c.r, f, c.del);
}

}  // namespace

double sphere_volume(double radius) { return 4.0 / 3.0 * std::numbers::pi * radius * radius * radius; }

namespace {

/// The stress of Eq. (3) from any source of contacts: `for_each_pair(visit)` calls
/// visit(i, j, f) with the force f on i, `side(i)` and `floor(i)` give each particle's wall forces.
template <class Pairs, class Side, class Floor>
std::vector<Tensor3> accumulate_stress(const ParticleStore& p, const Container& box, const ContainerPose& pose,
                                       const StressOptions& o, Pairs&& for_each_pair, bool walls, Side&& side,
                                       Floor&& floor) {
  std::vector<Tensor3> s(p.size());
  for_each_pair([&](std::size_t i, std::size_t j, const Vec3& f) {
    if (f.x == 0.0 && f.y == 0.0 && f.z == 0.0) return;  // not touching at the last evaluation
    if (p.kinematic[i] && p.kinematic[j]) return;
    if (o.rod_only && !p.kinematic[i] && !p.kinematic[j]) return;
    const Vec3 del = p.x[i] - p.x[j];
    const double r = norm(del);
    const Vec3 n = (1.0 / r) * del;
    double a_i = 0.5 * r;
    switch (o.split) {
      case StressSplit::contact_point:
        a_i = p.radius[i] - 0.5 * (p.radius[i] + p.radius[j] - r);
        break;
      case StressSplit::radical_plane:
        a_i = (r * r + p.radius[i] * p.radius[i] - p.radius[j] * p.radius[j]) / (2.0 * r);
        break;
      case StressSplit::lammps:
        break;
    }
    // r_ij = -a_i n for i; j sees -f at r_ji = +a_j n, so both get -a f (x) n.
    if (!o.rod_only || p.kinematic[i]) add_outer(s[i], -a_i, f, n);
    if (!o.rod_only || p.kinematic[j]) add_outer(s[j], -(r - a_i), f, n);
  });
  if (o.include_walls && walls && !o.rod_only) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.kinematic[i]) continue;
      if (box.radius > 0.0) add_wall(s[i], side_contact(p.x[i], p.radius[i], box, pose), p.radius[i], side(i));
      if (box.has_floor) add_wall(s[i], floor_contact(p.x[i], p.radius[i], pose.floor_z), p.radius[i], floor(i));
    }
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (o.rod_only && !p.kinematic[i]) continue;
    if (o.include_kinetic) add_outer(s[i], -p.mass[i], p.v[i], p.v[i]);
    const double inv_v = 1.0 / sphere_volume(p.radius[i]);
    for (double& c : s[i].c) c *= inv_v;
  }
  return s;
}

std::vector<double> pressures(const std::vector<Tensor3>& s) {
  std::vector<double> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) out[i] = s[i].pressure();
  return out;
}

}  // namespace

std::vector<Tensor3> particle_stress(const Simulation& sim, const StressOptions& o) {
  sim.require_pair_results("particle_stress");
  const auto& pl = sim.neighbors().pairs();
  const auto& f_side = sim.wall_force_side();
  const auto& f_floor = sim.wall_force_floor();
  return accumulate_stress(
      sim.particles(), sim.config().container, sim.container_pose(), o,
      [&](auto&& visit) {
        for (std::size_t k = 0; k < pl.size(); ++k) visit(pl.first[k], pl.second[k], pl.force[k]);
      },
      true, [&](std::size_t i) { return f_side[i]; }, [&](std::size_t i) { return f_floor[i]; });
}

std::vector<double> particle_pressure(const Simulation& sim, const StressOptions& o) {
  return pressures(particle_stress(sim, o));
}

std::vector<Tensor3> particle_stress(const ParticleStore& p, const Container& box, const ContainerPose& pose,
                                     const ContactForces& c, const StressOptions& o) {
  const bool walls = !c.wall_side.empty() || !c.wall_floor.empty();
  if ((!c.wall_side.empty() && c.wall_side.size() != p.size()) ||
      (!c.wall_floor.empty() && c.wall_floor.size() != p.size()))
    throw RunError("particle_stress: wall forces do not match the particles");
  for (const PairForce& f : c.pairs)
    if (f.first >= p.size() || f.second >= p.size()) throw RunError("particle_stress: a pair index is out of range");
  const Vec3 zero{};
  return accumulate_stress(
      p, box, pose, o,
      [&](auto&& visit) {
        for (const PairForce& f : c.pairs) visit(f.first, f.second, f.force);
      },
      walls, [&](std::size_t i) { return c.wall_side.empty() ? zero : c.wall_side[i]; },
      [&](std::size_t i) { return c.wall_floor.empty() ? zero : c.wall_floor[i]; });
}

std::vector<double> particle_pressure(const ParticleStore& p, const Container& box, const ContainerPose& pose,
                                      const ContactForces& c, const StressOptions& o) {
  return pressures(particle_stress(p, box, pose, c, o));
}

const char* split_name(StressSplit s) {
  switch (s) {
    case StressSplit::contact_point:
      return "contact_point";
    case StressSplit::radical_plane:
      return "radical_plane";
    case StressSplit::lammps:
      return "lammps";
  }
  return "";
}

StressSplit split_from_name(const std::string& name) {
  for (StressSplit s : {StressSplit::contact_point, StressSplit::radical_plane, StressSplit::lammps})
    if (name == split_name(s)) return s;
  throw InputError(fmt::format("stress split '{}': allowed: \"contact_point\", \"radical_plane\", \"lammps\"", name));
}

}  // namespace rodpull::measure
