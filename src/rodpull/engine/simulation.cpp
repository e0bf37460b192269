#include "rodpull/engine/simulation.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "rodpull/core/parallel.hpp"
#include "rodpull/engine/pair_forces.hpp"
#include "rodpull/integrate/verlet.hpp"

namespace rodpull {

namespace {
/// Steps between two adjustments of the threads' particle ranges (FusedForces::rebalance).
constexpr std::uint64_t kBalancePeriod = 50;

template <class T>
void permute_vector(std::vector<T>& a, const std::vector<std::uint32_t>& perm) {
  std::vector<T> out(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) out[k] = a[perm[k]];
  a.swap(out);
}
}  // namespace

Simulation::Simulation(SimulationConfig config, ParticleStore particles)
    : cfg_(std::move(config)), p_(std::move(particles)), nl_(cfg_.skin) {
  x_ref_ = p_.x;
  wall_force_side_.assign(p_.size(), Vec3{});
  wall_force_floor_.assign(p_.size(), Vec3{});
}

Vec3 Simulation::kinematic_offset_at(std::uint64_t step) const {
  const double elapsed = static_cast<double>(step - motion_.origin_step) * cfg_.dt;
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
    p_.x[i] = integrate::placed(x_ref_[i], off);
    p_.v[i] = vel;
  }
}

void Simulation::set_wall_shear(std::vector<Vec3> side, std::vector<Vec3> floor) {
  forces_.set_wall_shear(std::move(side), std::move(floor));
}

void Simulation::apply_permutation(const std::vector<std::uint32_t>& perm) {
  ++particle_edits_;
  forces_.permute(perm, p_.size());
  p_.permute(perm);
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

void Simulation::reorder(const std::vector<std::uint32_t>& perm) {
  require_settled("reorder");
  const auto saved = nl_.save_history(p_);
  apply_permutation(perm);
  nl_.build(p_, saved);
}

void Simulation::setup() {
  // The grains left ahead are this step's state; the evaluation below recomputes F and T.
  if (ahead_) settle_rows();
  place_kinematic();
  if (!nl_.built() || nl_.needs_rebuild(p_)) rebuild_neighbors();
  evaluate_outside_step();
}

void Simulation::require_settled(const char* reader) const {
  if (ahead_)
    throw std::logic_error(std::string(reader) + ": step " + std::to_string(step_) +
                           " left the grains in the next step (Simulation::step(PairResults::skip)); step with "
                           "PairResults::store first");
}

bool Simulation::evaluate_in_step(StepStart start, PairResults results) {
  const RodPlacement drift = rod_at(step_);
  FusedForces::Request r;
  r.phase = FusedForces::Phase::step;
  r.drift = start == StepStart::kick_and_drift ? &drift : nullptr;
  r.results = results;
  r.rows_ready = start == StepStart::rows_ready;
  r.carry = results == PairResults::skip;
  // Where the next step puts the rod if its motion stays as it is (FusedForces::place_rod_after_carry).
  r.next = rod_at(step_ + 1);
  r.pose = container_pose();
  const FusedForces::Outcome outcome = forces_.evaluate(state(), r);
  if (!outcome.evaluated) return false;
  after_evaluation(outcome, results);
  return true;
}

void Simulation::evaluate_outside_step() {
  FusedForces::Request r;
  r.pose = container_pose();
  after_evaluation(forces_.evaluate(state(), r), PairResults::store);
}

void Simulation::after_evaluation(const FusedForces::Outcome& outcome, PairResults results) {
  pair_results_stale_ = results == PairResults::skip;
  ahead_ = outcome.carried;
  sum_kinematic_force();
}

void Simulation::settle_rows() {
  forces_.settle_rows(p_);
  ahead_ = false;
}

void Simulation::sum_kinematic_force() {
  // The rod's total in deterministic_sum's blocks and order; the other particles add exact zeros
  // there (a sum that starts at +0 is never -0, and x + 0 = x for every other x), so summing
  // over the rod's particles alone gives the same bits.
  Vec3 total{}, block_sum{};
  std::size_t block = 0;
  for (const std::uint32_t i : forces_.kinematic()) {
    if (i / kSumBlock != block) {
      total += block_sum;
      block_sum = {};
      block = i / kSumBlock;
    }
    block_sum += p_.force[i];
  }
  kinematic_force_ = total + block_sum;
}

void Simulation::require_pair_results(const char* reader) const {
  if (pair_results_stale_)
    throw std::logic_error(std::string(reader) + " reads the pairs' forces, but step " + std::to_string(step_) +
                           " skipped them (Simulation::step(PairResults::skip)); step with PairResults::store first");
}

void Simulation::step(PairResults results) {
  if (ahead_ && cfg_.dt != forces_.kick_dt())
    throw std::logic_error("Simulation::step: the time step changed after a step that left the grains in the next one");
  if (!nl_.built()) setup();
  ++step_;
  // Only who computes what; the evaluation derives the list's data and plans the ranges anew.
  if (step_ % kBalancePeriod == 0) forces_.rebalance(p_.size());
  // Kick, drift and forces in one parallel region; the rare step whose drift took some particle
  // beyond half the skin rebuilds the list and evaluates the forces at the drifted positions.
  // A step that nobody observes leaves its grains in the next step, in a bed whose pair pass
  // forms the sums (ahead_); one that is observed, or that rebuilds, finds them in the store.
  if (ahead_) {
    const double moved = forces_.place_rod_after_carry(state(), rod_at(step_));
    const bool rebuild = nl_.positions_at_build().size() != p_.size() || nl_.moved_beyond_half_skin(moved);
    // A bed whose sums are gathered (pair_sums_from raised since) reads its state from the store.
    if (rebuild || results == PairResults::store || p_.size() < cfg_.pair_sums_from) settle_rows();
    if (rebuild) rebuild_neighbors();
    evaluate_in_step(rebuild ? StepStart::store_ready : StepStart::rows_ready, results);
    return;
  }
  if (evaluate_in_step(StepStart::kick_and_drift, results)) return;
  rebuild_neighbors();
  evaluate_in_step(StepStart::store_ready, results);
}

void Simulation::run(std::uint64_t nsteps) {
  for (std::uint64_t s = 0; s < nsteps; ++s) step(s + 1 == nsteps ? PairResults::store : PairResults::skip);
}

}  // namespace rodpull
