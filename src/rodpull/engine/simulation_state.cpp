// Simulation's state from outside a step: continuing from a saved state, and the observables
// of the grains (kinetic energies, contacts) and their quench.
#include <stdexcept>

#include "rodpull/core/parallel.hpp"
#include "rodpull/engine/simulation.hpp"

namespace rodpull {

void Simulation::restore_contacts(std::span<const SavedHistory> history, const Vec3& kinematic_force,
                                  std::uint64_t rebuilds) {
  require_settled("restore_contacts");
  nl_.set_skin(cfg_.skin);
  nl_.build(p_, history);
  nl_.set_rebuild_count(rebuilds);
  kinematic_force_ = kinematic_force;
  pair_results_stale_ = false;
}

void Simulation::restore_contacts_exact(PairList pairs, std::vector<Vec3> x_at_build, double list_skin,
                                        const Vec3& kinematic_force, std::uint64_t rebuilds) {
  require_settled("restore_contacts_exact");
  // The list keeps the skin it was built with until its next rebuild, as in the saved run.
  nl_.set_skin(list_skin);
  nl_.restore(p_, std::move(pairs), std::move(x_at_build), rebuilds);
  kinematic_force_ = kinematic_force;
  pair_results_stale_ = false;
}

void Simulation::restore_wall_forces(std::vector<Vec3> side, std::vector<Vec3> floor) {
  require_settled("restore_wall_forces");
  if (side.size() != p_.size() || floor.size() != p_.size())
    throw std::invalid_argument("restore_wall_forces: one force per particle expected");
  wall_force_side_ = std::move(side);
  wall_force_floor_ = std::move(floor);
}

double Simulation::kinetic_energy_translational() const {
  require_settled("kinetic_energy_translational");
  return 0.5 * deterministic_sum<double>(
                   p_.size(), [&](std::size_t i) { return p_.kinematic[i] ? 0.0 : p_.mass[i] * norm2(p_.v[i]); });
}

double Simulation::kinetic_energy_rotational() const {
  require_settled("kinetic_energy_rotational");
  return 0.5 * deterministic_sum<double>(p_.size(), [&](std::size_t i) {
           return p_.kinematic[i] ? 0.0 : sphere_inertia(p_.mass[i], p_.radius[i]) * norm2(p_.omega[i]);
         });
}

std::size_t Simulation::contact_count() const {
  require_pair_results("contact_count");
  const PairList& pl = nl_.pairs();
  return deterministic_sum<std::size_t>(pl.size(), [&](std::size_t k) -> std::size_t {
    const Vec3& f = pl.force[k];
    return (f.x != 0.0 || f.y != 0.0 || f.z != 0.0) ? 1 : 0;
  });
}

void Simulation::quench() {
  require_settled("quench");
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.kinematic[i]) continue;
    p_.v[i] = {};
    p_.omega[i] = {};
  }
}

}  // namespace rodpull
