#pragma once
/// \file Per-particle stress of the paper's Eq. (3) and the LAMMPS `compute stress/atom` split
/// (physics.md §2.1-2.2), from the last force evaluation of a Simulation.
///
///   sigma_i = (1/V_i) sum_j f_ij (x) r_ij,  r_ij = c_ij - x_i,  V_i = pi D_i^3 / 6
///   P_i     = -tr(sigma_i) / 3   (tension-positive tensor, so P_i > 0 in compression)
///
/// Component (a, b) of f (x) r is f_a r_b. Every split puts the contact point on the line of
/// centres at a_i from x_i and a_j from x_j with a_i + a_j = r, so sum_i V_i sigma_i over the
/// pairs is sum_pairs f_ij (x) (x_j - x_i) whatever the split (physics.md T8). LAMMPS's S_i / V_i is the
/// transpose of sigma_i in the lammps split (it stores del (x) F).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "rodpull/engine/simulation.hpp"

namespace rodpull::measure {

/// Where each partner's lever arm ends on the line of centres.
enum class StressSplit {
  contact_point,  ///< paper Eq. (3), a_i = R_i - delta/2 (physics.md §2.2): the default
  radical_plane,  ///< a_i = (r^2 + R_i^2 - R_j^2) / (2 r): exact for the lens of unequal spheres
  lammps,         ///< LAMMPS compute stress/atom: a_i = a_j = r/2
};

struct StressOptions {
  StressSplit split = StressSplit::contact_point;
  /// Container contacts enter sigma_i with a_i = R_i - delta/2 toward the wall; LAMMPS leaves
  /// them out, which shows as a spurious pressure drop next to the walls (physics.md §2.2).
  bool include_walls = true;
  /// The kinetic term -m v (x) v / V_i (LAMMPS's default; Eq. 3 has none).
  bool include_kinetic = false;
  /// Only the kinematic (rod) particles' stress, from their contacts (N_jam of another split
  /// without the cost of every grain's tensor); the grains' entries are left zero.
  bool rod_only = false;
};

/// A 3x3 tensor, c[3 a + b] = component (a, b) [Pa].
struct Tensor3 {
  std::array<double, 9> c{};
  [[nodiscard]] double operator()(int a, int b) const { return c[3 * a + b]; }
  double& operator()(int a, int b) { return c[3 * a + b]; }
  [[nodiscard]] double trace() const { return c[0] + c[4] + c[8]; }
  /// -tr/3 [Pa], positive in compression.
  [[nodiscard]] double pressure() const { return -trace() / 3.0; }
};

/// Solid volume pi D^3 / 6 of a sphere of radius r [m^3].
double sphere_volume(double radius);

/// sigma_i of every particle (same index as sim.particles()). Rod-rod pairs never contribute
/// (the rod is one rigid body).
std::vector<Tensor3> particle_stress(const Simulation& sim, const StressOptions& opts = {});

/// P_i = -tr(sigma_i)/3 of every particle [Pa].
std::vector<double> particle_pressure(const Simulation& sim, const StressOptions& opts = {});

/// One contact of a state whose forces come from elsewhere than a Simulation (an imported
/// LAMMPS run): the force on particle `first` from particle `second` [N] (indices).
struct PairForce {
  std::uint32_t first = 0, second = 0;
  Vec3 force;
};

/// The contact forces of one state given explicitly: the pairs, and each particle's force from
/// the side wall and from the floor [N] (same index as the particles; empty: no wall forces).
struct ContactForces {
  std::vector<PairForce> pairs;
  std::vector<Vec3> wall_side, wall_floor;
};

/// sigma_i from explicit contact forces, by the same rule as for a Simulation: `box` where it
/// stood (`pose`: a vibrated container moves) gives the wall geometry (the lever of each wall
/// contact); pairs with zero force and rod-rod pairs are
/// skipped.
std::vector<Tensor3> particle_stress(const ParticleStore& p, const Container& box, const ContainerPose& pose,
                                     const ContactForces& c, const StressOptions& opts = {});
/// P_i = -tr(sigma_i)/3 from explicit contact forces [Pa].
std::vector<double> particle_pressure(const ParticleStore& p, const Container& box, const ContainerPose& pose,
                                      const ContactForces& c, const StressOptions& opts = {});

/// Name of a split as scenario keys and files spell it ("contact_point", "radical_plane", "lammps").
const char* split_name(StressSplit s);
/// The split of that name; throws InputError for any other.
StressSplit split_from_name(const std::string& name);

}  // namespace rodpull::measure
