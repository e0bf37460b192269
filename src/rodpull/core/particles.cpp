#include "rodpull/core/particles.hpp"

#include <algorithm>
#include <numbers>

namespace rodpull {

std::size_t ParticleStore::add(ParticleId pid, Species s, double radius_m, double density_kg_m3, const Vec3& position,
                               bool is_kinematic) {
  const double m = density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * radius_m * radius_m * radius_m;
  return add_with_mass(pid, s, radius_m, m, position, is_kinematic);
}

std::size_t ParticleStore::add_with_mass(ParticleId pid, Species s, double radius_m, double mass_kg,
                                         const Vec3& position, bool is_kinematic) {
  id.push_back(pid);
  species.push_back(s);
  kinematic.push_back(is_kinematic ? 1 : 0);
  radius.push_back(radius_m);
  mass.push_back(mass_kg);
  x.push_back(position);
  v.push_back({});
  omega.push_back({});
  force.push_back({});
  torque.push_back({});
  return id.size() - 1;
}

namespace {
template <class T>
void apply(std::vector<T>& a, std::span<const std::uint32_t> perm) {
  // perm may be shorter than a: that drops the particles it does not name.
  std::vector<T> out(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) out[k] = a[perm[k]];
  a.swap(out);
}
}  // namespace

void ParticleStore::permute(std::span<const std::uint32_t> perm) {
  apply(id, perm);
  apply(species, perm);
  apply(kinematic, perm);
  apply(radius, perm);
  apply(mass, perm);
  apply(x, perm);
  apply(v, perm);
  apply(omega, perm);
  apply(force, perm);
  apply(torque, perm);
}

ParticleId ParticleStore::next_id() const { return id.empty() ? 0 : *std::max_element(id.begin(), id.end()) + 1; }

void ParticleStore::reserve(std::size_t n) {
  id.reserve(n);
  species.reserve(n);
  kinematic.reserve(n);
  radius.reserve(n);
  mass.reserve(n);
  x.reserve(n);
  v.reserve(n);
  omega.reserve(n);
  force.reserve(n);
  torque.reserve(n);
}

}  // namespace rodpull
