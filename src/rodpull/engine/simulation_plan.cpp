// Simulation's plan of the work, derived when the pair list or the particles change: the
// per-pair constants and wall candidates of a list, the kick factors of a time step, and the
// threads' particle ranges (estimated from the work, then following the measured speeds).
#include <algorithm>
#include <numeric>

#include "rodpull/core/parallel.hpp"
#include "rodpull/engine/simulation.hpp"
#include "rodpull/integrate/verlet.hpp"

namespace rodpull {

void Simulation::derive_kick_factors() {
  const std::size_t n = p_.size();
  if (kick_.dt == cfg_.dt && kick_.edits == particle_edits_ && kick_.v.size() == n) return;
  kick_.v.resize(n);
  kick_.omega.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    kick_.v[i] = integrate::kick_factor(cfg_.dt, p_.mass[i]);
    kick_.omega[i] = integrate::spin_kick_factor(cfg_.dt, p_.mass[i], p_.radius[i]);
  }
  kick_.dt = cfg_.dt;
  kick_.edits = particle_edits_;
}

void Simulation::derive_from_list() {
  const Vibration& shaking = cfg_.container.vibration;
  if (derived_.generation == nl_.generation() && derived_.rule == cfg_.kinematic_mass &&
      derived_.vibration_reach == shaking.reach() && derived_.vibration_axis == shaking.axis)
    return;
  // The wall histories by particle (by the old candidates' indices, before the new ones replace
  // them), for the new candidates to take up below.
  std::vector<Vec3> side_history = wall_shear_side(), floor_history = wall_shear_floor();
  pending_side_.clear();
  pending_floor_.clear();
  const PairList& pl = nl_.pairs();
  const std::size_t npairs = pl.size();
  const bool infinite_kin = cfg_.kinematic_mass == KinematicMass::infinite;
  const auto& rad = p_.radius;
  const auto& mass = p_.mass;
  const auto& kin = p_.kinematic;
  derived_.m_eff.resize(npairs);
  derived_.reach = 0;
  for (std::size_t k = 0; k < npairs; ++k) {
    const std::uint32_t i = pl.first[k], j = pl.second[k];
    derived_.m_eff[k] = effective_mass(mass[i], mass[j], infinite_kin && kin[i], infinite_kin && kin[j]);
    derived_.reach = std::max(derived_.reach, j - i);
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
  // A vibrated container comes up to vibration.reach() closer along its axis than at home, where
  // the gaps below are measured: the candidates include that much more.
  const bool shaken_up = box.vibration.axis == VibrationAxis::vertical;
  const double side_reach = reach + (shaken_up ? 0.0 : box.vibration.reach());
  const double floor_reach = reach + (shaken_up ? box.vibration.reach() : 0.0);
  derived_.side_candidates.clear();
  derived_.floor_candidates.clear();
  // Work of each particle in a force evaluation, in rough units of a quarter pair: its pairs as
  // first partner (the pair pass), its own sums and kick, and its wall contacts. Threads get
  // ranges of equal work: in a half list sorted bottom to top, the grains near the free surface
  // have few partners above them, and an equal count of particles left one thread waiting
  // for the other for a third of the step (small bed, 2 threads).
  derived_.work_prefix.assign(n + 1, 0);
  // The wall forces of the others stay zero until the next build, and are not stored each step.
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = xb.size() == n ? xb[i] : p_.x[i];
    const double gap = box.radius - std::sqrt(x.x * x.x + x.y * x.y);
    const bool near_side = !kin[i] && box.radius > 0.0 && gap <= rad[i] + side_reach;
    const bool near_floor = !kin[i] && box.has_floor && std::fabs(x.z - box.floor_z) <= rad[i] + floor_reach;
    if (near_side)
      derived_.side_candidates.push_back(static_cast<std::uint32_t>(i));
    else
      wall_force_side_[i] = {};
    if (near_floor)
      derived_.floor_candidates.push_back(static_cast<std::uint32_t>(i));
    else
      wall_force_floor_[i] = {};
    const std::uint32_t first_pairs = pl.offset[i + 1] - pl.offset[i];
    derived_.work_prefix[i + 1] = derived_.work_prefix[i] + 4 * first_pairs + 8 + 2 * (near_side + near_floor);
  }
  const auto take_up = [](const std::vector<std::uint32_t>& candidates, const std::vector<Vec3>& by_particle,
                          std::vector<Vec3>& by_candidate) {
    by_candidate.resize(candidates.size());
    for (std::size_t c = 0; c < candidates.size(); ++c)
      by_candidate[c] = candidates[c] < by_particle.size() ? by_particle[candidates[c]] : Vec3{};
  };
  take_up(derived_.side_candidates, side_history, wall_shear_cand_side_);
  take_up(derived_.floor_candidates, floor_history, wall_shear_cand_floor_);
  wall_cf_side_.resize(derived_.side_candidates.size());
  wall_ncf_side_.resize(derived_.side_candidates.size());
  wall_cf_floor_.resize(derived_.floor_candidates.size());
  wall_ncf_floor_.resize(derived_.floor_candidates.size());
  derived_.ranges.clear();
  derived_.generation = nl_.generation();
  derived_.rule = cfg_.kinematic_mass;
  derived_.vibration_reach = shaking.reach();
  derived_.vibration_axis = shaking.axis;
}

void Simulation::rebalance_threads() {
  // The estimate of the work is rough, and the cores are not alike either: on this VM the
  // thread of the primary core ran the same range ~30 % slower than the other. So every
  // kBalancePeriod steps each thread's share of the work follows its measured speed. Only who
  // computes what changes, never a result.
  if (derived_.ranges.size() < 3) return;
  const std::size_t nt = derived_.ranges.size() - 1;
  if (thread_busy_.size() < nt || derived_.work_prefix.size() != p_.size() + 1) return;
  std::vector<double> speed(nt);
  double sum = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    const double work =
        static_cast<double>(derived_.work_prefix[derived_.ranges[t + 1]] - derived_.work_prefix[derived_.ranges[t]]);
    if (!(thread_busy_[t] > 0.0) || !(work > 0.0)) return;
    speed[t] = work / thread_busy_[t];
    sum += speed[t];
  }
  if (thread_share_.size() != nt) thread_share_.assign(nt, 1.0 / static_cast<double>(nt));
  // Half a step towards the measured speeds, and no share below a quarter of an even one: a
  // thread that lost its core for a while must not be starved for good.
  double total = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    thread_share_[t] = std::max(0.25 / static_cast<double>(nt), 0.5 * thread_share_[t] + 0.5 * speed[t] / sum);
    total += thread_share_[t];
  }
  for (double& share : thread_share_) share /= total;
  std::fill(thread_busy_.begin(), thread_busy_.end(), 0.0);
  derived_.ranges.clear();  // planned anew with the new shares
}

std::pair<std::size_t, std::size_t> Simulation::thread_particles(std::size_t t, std::size_t nt) const {
  const std::size_t n = p_.size();
  if (derived_.ranges.size() != nt + 1) return {n * t / nt, n * (t + 1) / nt};
  return {derived_.ranges[t], derived_.ranges[t + 1]};
}

void Simulation::plan_thread_ranges() {
  const std::size_t n = p_.size();
  const std::size_t nt = n >= kParallelMin ? static_cast<std::size_t>(thread_count()) : 1;
  if (derived_.ranges.size() == nt + 1 || derived_.work_prefix.size() != n + 1) return;
  derived_.ranges.assign(nt + 1, n);
  derived_.ranges[0] = 0;
  const std::uint64_t total = derived_.work_prefix[n];
  const bool measured = thread_share_.size() == nt;
  double cumulative = 0.0;
  for (std::size_t t = 1; t < nt; ++t) {
    cumulative += measured ? thread_share_[t - 1] : 1.0 / static_cast<double>(nt);
    const auto target = static_cast<std::uint64_t>(cumulative * static_cast<double>(total));
    derived_.ranges[t] =
        static_cast<std::size_t>(std::lower_bound(derived_.work_prefix.begin(), derived_.work_prefix.end(), target) -
                                 derived_.work_prefix.begin());
    derived_.ranges[t] = std::clamp(derived_.ranges[t], derived_.ranges[t - 1], n);
  }
}

}  // namespace rodpull
