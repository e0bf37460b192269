// FusedForces' plan of the work, derived when the pair list or the particles change: the
// per-pair constants and wall candidates of a list, the kick factors of a time step, and the
// threads' particle ranges (estimated from the work, then following the measured speeds).
#include <algorithm>
#include <numeric>

#include "rodpull/core/parallel.hpp"
#include "rodpull/engine/fused_forces.hpp"
#include "rodpull/integrate/verlet.hpp"

namespace rodpull {

void FusedForces::derive_kick_factors(const EngineState& s) {
  const ParticleStore& p = s.p;
  const double dt = s.cfg.dt;
  const std::size_t n = p.size();
  if (kick_.dt == dt && kick_.edits == s.particle_edits && kick_.v.size() == n) return;
  kick_.v.resize(n);
  kick_.omega.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    kick_.v[i] = integrate::kick_factor(dt, p.mass[i]);
    kick_.omega[i] = integrate::spin_kick_factor(dt, p.mass[i], p.radius[i]);
  }
  kick_.dt = dt;
  kick_.edits = s.particle_edits;
}

void FusedForces::derive_from_list(const EngineState& s) {
  const SimulationConfig& cfg = s.cfg;
  const ParticleStore& p = s.p;
  const NeighborList& nl = s.nl;
  const Vibration& shaking = cfg.container.vibration;
  if (plan_.generation == nl.generation() && plan_.rule == cfg.kinematic_mass &&
      plan_.vibration_reach == shaking.reach() && plan_.vibration_axis == shaking.axis)
    return;
  // The wall histories by particle (by the old candidates' indices, before the new ones replace
  // them), for the new candidates to take up below.
  std::vector<Vec3> side_history = wall_shear_side(p.size()), floor_history = wall_shear_floor(p.size());
  pending_side_.clear();
  pending_floor_.clear();
  const PairList& pl = nl.pairs();
  const std::size_t npairs = pl.size();
  const bool infinite_kin = cfg.kinematic_mass == KinematicMass::infinite;
  const auto& rad = p.radius;
  const auto& mass = p.mass;
  const auto& kin = p.kinematic;
  plan_.m_eff.resize(npairs);
  plan_.reach = 0;
  for (std::size_t k = 0; k < npairs; ++k) {
    const std::uint32_t i = pl.first[k], j = pl.second[k];
    plan_.m_eff[k] = effective_mass(mass[i], mass[j], infinite_kin && kin[i], infinite_kin && kin[j]);
    plan_.reach = std::max(plan_.reach, j - i);
  }
  plan_.kinematic.clear();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (kin[i]) plan_.kinematic.push_back(static_cast<std::uint32_t>(i));

  // A grain whose gap to a wall at the build exceeds its radius by more than the skin cannot
  // touch that wall before the next rebuild; it is not touching now either, so its history with
  // that wall is the zero a lost contact leaves.
  const std::size_t n = p.size();
  const std::vector<Vec3>& xb = nl.positions_at_build();
  const Container& box = cfg.container;
  const double reach = nl.skin();
  // A vibrated container comes up to vibration.reach() closer along its axis than at home, where
  // the gaps below are measured: the candidates include that much more.
  const bool shaken_up = box.vibration.axis == VibrationAxis::vertical;
  const double side_reach = reach + (shaken_up ? 0.0 : box.vibration.reach());
  const double floor_reach = reach + (shaken_up ? box.vibration.reach() : 0.0);
  plan_.side_candidates.clear();
  plan_.floor_candidates.clear();
  // Work of each particle in a force evaluation, in rough units of a quarter pair: its pairs as
  // first partner (the pair pass), its own sums and kick, and its wall contacts. Threads get
  // ranges of equal work: in a half list sorted bottom to top, the grains near the free surface
  // have few partners above them, and an equal count of particles left one thread waiting
  // for the other for a third of the step (small bed, 2 threads).
  plan_.work_prefix.assign(n + 1, 0);
  // The wall forces of the others stay zero until the next build, and are not stored each step.
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = xb.size() == n ? xb[i] : p.x[i];
    const double gap = box.radius - std::sqrt(x.x * x.x + x.y * x.y);
    const bool near_side = !kin[i] && box.radius > 0.0 && gap <= rad[i] + side_reach;
    const bool near_floor = !kin[i] && box.has_floor && std::fabs(x.z - box.floor_z) <= rad[i] + floor_reach;
    if (near_side)
      plan_.side_candidates.push_back(static_cast<std::uint32_t>(i));
    else
      s.wall_force_side[i] = {};
    if (near_floor)
      plan_.floor_candidates.push_back(static_cast<std::uint32_t>(i));
    else
      s.wall_force_floor[i] = {};
    const std::uint32_t first_pairs = pl.offset[i + 1] - pl.offset[i];
    plan_.work_prefix[i + 1] = plan_.work_prefix[i] + 4 * first_pairs + 8 + 2 * (near_side + near_floor);
  }
  const auto take_up = [](const std::vector<std::uint32_t>& candidates, const std::vector<Vec3>& by_particle,
                          std::vector<Vec3>& by_candidate) {
    by_candidate.resize(candidates.size());
    for (std::size_t c = 0; c < candidates.size(); ++c)
      by_candidate[c] = candidates[c] < by_particle.size() ? by_particle[candidates[c]] : Vec3{};
  };
  take_up(plan_.side_candidates, side_history, shear_side_);
  take_up(plan_.floor_candidates, floor_history, shear_floor_);
  cf_side_.resize(plan_.side_candidates.size());
  ncf_side_.resize(plan_.side_candidates.size());
  cf_floor_.resize(plan_.floor_candidates.size());
  ncf_floor_.resize(plan_.floor_candidates.size());
  plan_.ranges.clear();
  plan_.generation = nl.generation();
  plan_.rule = cfg.kinematic_mass;
  plan_.vibration_reach = shaking.reach();
  plan_.vibration_axis = shaking.axis;
}

void FusedForces::rebalance(std::size_t particles) {
  // The estimate of the work is rough, and the cores are not alike either: on this VM the
  // thread of the primary core ran the same range ~30 % slower than the other. So every
  // kBalancePeriod steps each thread's share of the work follows its measured speed. Only who
  // computes what changes, never a result.
  if (plan_.ranges.size() < 3) return;
  const std::size_t nt = plan_.ranges.size() - 1;
  if (thread_busy_.size() < nt || plan_.work_prefix.size() != particles + 1) return;
  std::vector<double> speed(nt);
  double sum = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    const double work =
        static_cast<double>(plan_.work_prefix[plan_.ranges[t + 1]] - plan_.work_prefix[plan_.ranges[t]]);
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
  plan_.ranges.clear();  // planned anew with the new shares
}

std::pair<std::size_t, std::size_t> FusedForces::thread_particles(std::size_t t, std::size_t nt, std::size_t n) const {
  if (plan_.ranges.size() != nt + 1) return {n * t / nt, n * (t + 1) / nt};
  return {plan_.ranges[t], plan_.ranges[t + 1]};
}

void FusedForces::plan_thread_ranges(std::size_t n) {
  const std::size_t nt = n >= kParallelMin ? static_cast<std::size_t>(thread_count()) : 1;
  if (plan_.ranges.size() == nt + 1 || plan_.work_prefix.size() != n + 1) return;
  plan_.ranges.assign(nt + 1, n);
  plan_.ranges[0] = 0;
  const std::uint64_t total = plan_.work_prefix[n];
  const bool measured = thread_share_.size() == nt;
  double cumulative = 0.0;
  for (std::size_t t = 1; t < nt; ++t) {
    cumulative += measured ? thread_share_[t - 1] : 1.0 / static_cast<double>(nt);
    const auto target = static_cast<std::uint64_t>(cumulative * static_cast<double>(total));
    plan_.ranges[t] = static_cast<std::size_t>(
        std::lower_bound(plan_.work_prefix.begin(), plan_.work_prefix.end(), target) - plan_.work_prefix.begin());
    plan_.ranges[t] = std::clamp(plan_.ranges[t], plan_.ranges[t - 1], n);
  }
}

}  // namespace rodpull
