#pragma once
/// \file The grains' load on the rod through its contacts: their number and the sum of their
/// normal forces, N_direct (paper §3.3: the friction coefficient F / N_direct is read beside
/// F / N_jam). One rule for a native run (the pair list's stored forces) and for an imported
/// LAMMPS run (the forces of its per-contact dumps).
#include <cmath>
#include <cstddef>
#include <vector>

#include "rodpull/core/particles.hpp"
#include "rodpull/core/vec3.hpp"
#include "rodpull/engine/simulation.hpp"
#include "rodpull/measure/stress.hpp"

namespace rodpull::measure {

/// The load of one state. Built with the Coulomb coefficient of the grain-rod contacts, the
/// limit that each contact's tangential force is judged against.
struct RodLoad {
  double mu = 0.0;           ///< Coulomb coefficient of the grain-rod contacts
  std::size_t contacts = 0;  ///< grain-rod contacts that carry a force
  double normal_N = 0.0;     ///< sum of |F_n| over them [N]
  /// Of them, those at the Coulomb limit, |F_t| = mu |F_n|: sliding on the rod rather than
  /// held by their tangential spring (the law caps |F_t| at mu |F_n| with damping included, so
  /// a capped contact sits on the limit to rounding).
  std::size_t sliding = 0;
  /// Whether the forces had their tangential parts: an imported LAMMPS run's contact forces
  /// are its normal law's only (io/lammps/contacts.hpp), so its `sliding` means nothing.
  bool sliding_known = true;

  /// One grain-rod contact: `del` from the second partner's centre to the first's, `f` the
  /// force on the first. A listed pair that does not touch has no force and is not a contact.
  void add(const Vec3& del, const Vec3& f) {
    if (f.x == 0.0 && f.y == 0.0 && f.z == 0.0) return;
    const double fn = std::fabs(dot(f, del)) / norm(del);
    normal_N += fn;
    ++contacts;
    const Vec3 ft = f - (dot(f, del) / dot(del, del)) * del;
    if (norm(ft) >= (1.0 - 1e-9) * mu * fn) ++sliding;
  }
};

/// The load of the present pair forces of `sim` (its pairs' results must be current).
inline RodLoad rod_load(const Simulation& sim) {
  sim.require_pair_results("rod_load");
  const ParticleStore& p = sim.particles();
  const PairList& pl = sim.neighbors().pairs();
  RodLoad load{sim.config().contact.mu};
  for (std::size_t k = 0; k < pl.size(); ++k) {
    const auto i = pl.first[k], j = pl.second[k];
    if (p.kinematic[i] != p.kinematic[j]) load.add(p.x[i] - p.x[j], pl.force[k]);
  }
  return load;
}

/// The load of explicit contact forces (an imported frame), in their order; `mu` as the
/// contact law's.
inline RodLoad rod_load(const ParticleStore& p, const std::vector<PairForce>& pairs, double mu) {
  RodLoad load{mu};
  for (const PairForce& c : pairs)
    if (p.kinematic[c.first] != p.kinematic[c.second]) load.add(p.x[c.first] - p.x[c.second], c.force);
  return load;
}

}  // namespace rodpull::measure
