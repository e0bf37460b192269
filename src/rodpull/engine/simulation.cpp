#include "rodpull/engine/simulation.hpp"

#include <algorithm>
#include <utility>

#include "rodpull/core/parallel.hpp"
#include "rodpull/engine/pair_forces.hpp"

namespace rodpull {

namespace {
template <class T>
void permute_vector(std::vector<T>& a, const std::vector<std::uint32_t>& perm) {
  std::vector<T> out(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) out[k] = a[perm[k]];
  a.swap(out);
}
}  // namespace

Simulation::Simulation(SimulationConfig config, ParticleStore particles)
    : cfg_(std::move(config)), p_(std::move(particles)), nl_(cfg_.skin) {
  shear_side_.assign(p_.size(), Vec3{});
  shear_floor_.assign(p_.size(), Vec3{});
  x_ref_ = p_.x;
  wall_force_side_.assign(p_.size(), Vec3{});
  wall_force_floor_.assign(p_.size(), Vec3{});
}

Vec3 Simulation::kinematic_offset() const {
  const double elapsed = static_cast<double>(step_ - motion_.origin_step) * cfg_.dt;
  return motion_.base + elapsed * motion_.velocity;
}

void Simulation::set_kinematic_velocity(const Vec3& v) {
  motion_.base = kinematic_offset();
  motion_.velocity = v;
  motion_.origin_step = step_;
  const std::size_t n = p_.size();
  for (std::size_t i = 0; i < n; ++i)
    if (p_.kinematic[i]) p_.v[i] = v;
}

void Simulation::place_kinematic() {
  const Vec3 off = kinematic_offset();
  const Vec3 vel = motion_.velocity;
  const std::size_t n = p_.size();
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t i = 0; i < n; ++i) {
    if (!p_.kinematic[i]) continue;
    p_.x[i] = x_ref_[i] + off;
    p_.v[i] = vel;
  }
}

void Simulation::apply_permutation(const std::vector<std::uint32_t>& perm) {
  p_.permute(perm);
  permute_vector(shear_side_, perm);
  permute_vector(shear_floor_, perm);
  permute_vector(x_ref_, perm);
  permute_vector(wall_force_side_, perm);
  permute_vector(wall_force_floor_, perm);
}

void Simulation::rebuild_neighbors() {
  nl_.set_skin(cfg_.skin);
  const auto saved = nl_.save_history(p_);
  if (cfg_.sort_on_rebuild) apply_permutation(nl_.spatial_order(p_));
  nl_.build(p_, saved);
}

void Simulation::restore_contacts(std::span<const SavedHistory> history, const Vec3& kinematic_force,
                                  std::uint64_t rebuilds) {
  nl_.set_skin(cfg_.skin);
  nl_.build(p_, history);
  nl_.set_rebuild_count(rebuilds);
  kinematic_force_ = kinematic_force;
}

void Simulation::restore_contacts_exact(PairList pairs, std::vector<Vec3> x_at_build, double list_skin,
                                        const Vec3& kinematic_force, std::uint64_t rebuilds) {
  // The list keeps the skin it was built with until its next rebuild, as in the saved run.
  nl_.set_skin(list_skin);
  nl_.restore(p_, std::move(pairs), std::move(x_at_build), rebuilds);
  kinematic_force_ = kinematic_force;
}

void Simulation::reorder(const std::vector<std::uint32_t>& perm) {
  const auto saved = nl_.save_history(p_);
  apply_permutation(perm);
  nl_.build(p_, saved);
}

void Simulation::setup() {
  place_kinematic();
  if (!nl_.built() || nl_.needs_rebuild(p_)) rebuild_neighbors();
  compute_forces(false);
}

void Simulation::derive_from_list() {
  if (derived_.generation == nl_.generation() && derived_.rule == cfg_.kinematic_mass) return;
  const PairList& pl = nl_.pairs();
  const std::size_t npairs = pl.size();
  const bool infinite_kin = cfg_.kinematic_mass == KinematicMass::infinite;
  const auto& rad = p_.radius;
  const auto& mass = p_.mass;
  const auto& kin = p_.kinematic;
  derived_.m_eff.resize(npairs);
  for (std::size_t k = 0; k < npairs; ++k) {
    const std::uint32_t i = pl.first[k], j = pl.second[k];
    derived_.m_eff[k] = effective_mass(mass[i], mass[j], infinite_kin && kin[i], infinite_kin && kin[j]);
  }
  derived_.kinematic.clear();
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (kin[i]) derived_.kinematic.push_back(static_cast<std::uint32_t>(i));

  // A grain whose gap to a wall at the build exceeds its radius by more than the skin cannot
  // touch that wall before the next rebuild; it is not touching now either, so its history with
  // that wall is the zero a lost contact leaves.
  const std::size_t n = p_.size();
  const std::vector<Vec3>& xb = nl_.positions_at_build();
  const Container& box = cfg_.container;
  const double reach = nl_.skin();
  derived_.near_side.assign(n, 0);
  derived_.near_floor.assign(n, 0);
  // The wall forces of the others stay zero until the next build, and are not stored each step.
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = xb.size() == n ? xb[i] : p_.x[i];
    const double gap = box.radius - std::sqrt(x.x * x.x + x.y * x.y);
    derived_.near_side[i] = !kin[i] && box.radius > 0.0 && gap <= rad[i] + reach;
    derived_.near_floor[i] = !kin[i] && box.has_floor && std::fabs(x.z - box.floor_z) <= rad[i] + reach;
    if (!derived_.near_side[i]) shear_side_[i] = wall_force_side_[i] = {};
    if (!derived_.near_floor[i]) shear_floor_[i] = wall_force_floor_[i] = {};
  }
  derived_.generation = nl_.generation();
  derived_.rule = cfg_.kinematic_mass;
}

void Simulation::compute_forces(bool update_history, bool second_kick) {
  derive_from_list();
  PairList& pl = nl_.pairs();
  const double dt = cfg_.dt;
  const double half_dt = 0.5 * dt;
  const auto& x = p_.x;
  const auto& v = p_.v;
  const auto& om = p_.omega;
  const auto& rad = p_.radius;
  const auto& mass = p_.mass;
  const auto& kin = p_.kinematic;

  const std::size_t n = p_.size();
  packed_.resize(n);
  const PairPass pass{pl.first.data(), pl.second.data(), derived_.m_eff.data(), packed_.position_radius.data(),
                      packed_.velocity.data(), packed_.spin_radius.data(), pl.shear.data(), pl.force.data(),
                      pl.n_cross_ft.data(), cfg_.contact, dt};
  const Container& box = cfg_.container;
  const Vec3 g = cfg_.gravity;
  const double drag = cfg_.drag;
  // Particle i's sums, its wall contacts and gravity, and its second half-kick.
  const auto finish_particle = [&](std::size_t i) {
    Vec3 f{}, t{};
    for (std::uint32_t k = pl.offset[i]; k < pl.offset[i + 1]; ++k) {
      f += pl.force[k];
      t += pl.n_cross_ft[k];
    }
    for (std::uint32_t r = pl.rev_offset[i]; r < pl.rev_offset[i + 1]; ++r) {
      const std::uint32_t k = pl.rev_pair[r];
      f -= pl.force[k];
      t += pl.n_cross_ft[k];
    }
    Vec3 torque = -rad[i] * t;
    if (!kin[i]) {
      // Between rebuilds only the wall candidates can touch a wall; an evaluation outside a step
      // (setup, a refresh after the state was edited) checks every grain.
      const bool side = box.radius > 0.0 && (!update_history || derived_.near_side[i]);
      const bool floor = box.has_floor && (!update_history || derived_.near_floor[i]);
      if (side) {
        const WallContact c = cylinder_contact(x[i], rad[i], box.radius);
        const ContactForce cf = wall_force(c, rad[i], mass[i], v[i], om[i], shear_side_[i],
                                           box.wall, dt, update_history);
        wall_force_side_[i] = cf.force;
        f += cf.force;
        torque -= rad[i] * cf.n_cross_ft;
      }
      if (floor) {
        const WallContact c = floor_contact(x[i], rad[i], box.floor_z);
        const ContactForce cf = wall_force(c, rad[i], mass[i], v[i], om[i], shear_floor_[i],
                                           box.wall, dt, update_history);
        wall_force_floor_[i] = cf.force;
        f += cf.force;
        torque -= rad[i] * cf.n_cross_ft;
      }
      f += mass[i] * g;
      if (drag > 0.0) f -= (drag * mass[i]) * v[i];
    }
    p_.force[i] = f;
    p_.torque[i] = torque;
    // The second half-kick of velocity Verlet, in the same pass: particle i's wall forces above
    // used its half-step velocity, and nothing later in this pass reads v or omega.
    if (second_kick && !kin[i]) {
      p_.v[i] += (half_dt / mass[i]) * f;
      p_.omega[i] += (half_dt / sphere_inertia(mass[i], rad[i])) * torque;
    }
  };

  // One parallel region for the whole evaluation: on this VM each region costs a few
  // microseconds to start, as much as a barrier, and a step of a small bed takes ~150 us.
#pragma omp parallel if (n >= kParallelMin)
  {
    // Each thread owns one contiguous range of particles, the same in every pass, and the pairs
    // whose first partner is in it: most of what a pass reads was then written by the same
    // core, and on this VM a cache line that moves between cores costs more than its work.
    // Each pair and each particle is independent, so the split changes nothing but who
    // computes what.
    const std::size_t lo = thread_range_begin(n), hi = thread_range_begin(n, 1);
    for (std::size_t i = lo; i < hi; ++i) packed_.set(i, x[i], rad[i], v[i], om[i]);
#pragma omp barrier
    evaluate_pairs(pass, pl.offset[lo], pl.offset[hi], update_history);
#pragma omp barrier
    for (std::size_t i = lo; i < hi; ++i) finish_particle(i);
  }
  // The rod's total in deterministic_sum's blocks and order; the other particles add exact zeros
  // there (a sum that starts at +0 is never -0, and x + 0 = x for every other x), so summing
  // over the rod's particles alone gives the same bits.
  Vec3 total{}, block_sum{};
  std::size_t block = 0;
  for (const std::uint32_t i : derived_.kinematic) {
    if (i / kSumBlock != block) {
      total += block_sum;
      block_sum = {};
      block = i / kSumBlock;
    }
    block_sum += p_.force[i];
  }
  kinematic_force_ = total + block_sum;
}

void Simulation::step() {
  if (!nl_.built()) setup();
  const double half = 0.5 * cfg_.dt;
  const double dt = cfg_.dt;
  const std::size_t n = p_.size();
  auto& x = p_.x;
  auto& v = p_.v;
  auto& om = p_.omega;

  // One pass for the first half-kick and drift, the rod's placement at the new step and the
  // largest displacement since the neighbour build: every parallel region is a barrier, and
  // on a busy machine each barrier can stall (the result is the same as with separate passes).
  ++step_;
  const Vec3 off = kinematic_offset();
  const Vec3 vel = motion_.velocity;
  const std::vector<Vec3>& x_build = nl_.positions_at_build();
  const bool can_check = x_build.size() == n;
  double max_d2 = 0.0;
  // The same particle ranges as the force evaluation (see there).
#pragma omp parallel reduction(max : max_d2) if (n >= kParallelMin)
  for (std::size_t i = thread_range_begin(n), end = thread_range_begin(n, 1); i < end; ++i) {
    if (p_.kinematic[i]) {
      x[i] = x_ref_[i] + off;
      v[i] = vel;
    } else {
      const double dtfm = half / p_.mass[i];
      v[i] += dtfm * p_.force[i];
      x[i] += dt * v[i];
      const double dtirot = half / sphere_inertia(p_.mass[i], p_.radius[i]);
      om[i] += dtirot * p_.torque[i];
    }
    if (can_check) max_d2 = std::max(max_d2, norm2(x[i] - x_build[i]));
  }
  if (!can_check || nl_.moved_beyond_half_skin(max_d2)) rebuild_neighbors();
  compute_forces(true, true);  // with the second half-kick
}

void Simulation::run(std::uint64_t nsteps) {
  for (std::uint64_t s = 0; s < nsteps; ++s) step();
}

double Simulation::kinetic_energy_translational() const {
  return 0.5 * deterministic_sum<double>(p_.size(), [&](std::size_t i) {
           return p_.kinematic[i] ? 0.0 : p_.mass[i] * norm2(p_.v[i]);
         });
}

double Simulation::kinetic_energy_rotational() const {
  return 0.5 * deterministic_sum<double>(p_.size(), [&](std::size_t i) {
           return p_.kinematic[i] ? 0.0
                                  : sphere_inertia(p_.mass[i], p_.radius[i]) * norm2(p_.omega[i]);
         });
}

std::size_t Simulation::contact_count() const {
  const PairList& pl = nl_.pairs();
  return deterministic_sum<std::size_t>(pl.size(), [&](std::size_t k) -> std::size_t {
    const Vec3& f = pl.force[k];
    return (f.x != 0.0 || f.y != 0.0 || f.z != 0.0) ? 1 : 0;
  });
}

void Simulation::quench() {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.kinematic[i]) continue;
    p_.v[i] = {};
    p_.omega[i] = {};
  }
}

}  // namespace rodpull
