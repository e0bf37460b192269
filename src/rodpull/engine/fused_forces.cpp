#include "rodpull/engine/fused_forces.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <type_traits>
#include <utility>

#include "rodpull/core/parallel.hpp"
#include "rodpull/engine/pair_forces.hpp"
#include "rodpull/integrate/verlet.hpp"

namespace rodpull {

namespace {
/// Particles per chunk of the pair pass whose wall contacts follow it (evaluate): the chunk's
/// rows, 96 bytes a particle, stay in the L2.
constexpr std::size_t kWallChunk = 1024;
/// Rows of each thread's ring of pair sums (SumsRing). A particle's sums live from the
/// first pair that adds to them, whose first partner lies at most `reach` below it, to the end
/// of that partner's chunk, where the per-particle pass reads and zeroes them: at most a chunk
/// plus `reach` particles at a time. An array over the bed streamed its 64-byte rows in and out
/// of memory every step in a bed larger than the caches; the ring stays in the L2. A power of
/// two (the mask), and so a multiple of kWallChunk: a chunk starts at a multiple of it from the
/// thread's first particle, and none wraps around the ring (the per-particle pass reads eight
/// consecutive particles' sums as eight consecutive rows).
std::size_t sums_ring_rows(std::size_t reach) { return std::bit_ceil(kWallChunk + reach + 1); }
/// Beds from which the pair pass, the kick-drift pass and the finishing pass (its x_build) ask
/// for their inputs ahead: where the rows (96 bytes a particle) exceed the L2 of the cores we
/// measured on (1 MiB) by half again: gains at 51,546 and 394,100 particles, a loss at 4,348
/// (bench/ENGINE.md, "Measured choices", kPrefetchFrom).
constexpr std::size_t kPrefetchFrom = 16384;
/// Doubles between two threads' maxima of the displacement (thread_moved_): a cache line each.
constexpr std::size_t kMovedStride = 8;
}  // namespace

ParticleArrays FusedForces::particle_arrays(const EngineState& s) {
  ParticleStore& p = s.p;
  return {p.kinematic.data(), kick_.v.data(),  kick_.omega.data(), p.radius.data(), p.mass.data(),
          p.force.data(),     p.torque.data(), p.x.data(),         p.v.data(),      p.omega.data()};
}

DriftPass FusedForces::drift_pass(const EngineState& s, const RodPlacement& drift) {
  const std::vector<Vec3>& x_build = s.nl.positions_at_build();
  DriftPass pass;
  static_cast<ParticleArrays&>(pass) = particle_arrays(s);
  pass.x_ref = s.x_ref.data();
  pass.x_build = x_build.size() == s.p.size() ? x_build.data() : nullptr;
  pass.position_radius = packed_.position_radius.data();
  pass.velocity = packed_.velocity.data();
  pass.spin = packed_.spin.data();
  pass.rod_offset = drift.rod_offset;
  pass.rod_velocity = drift.rod_velocity;
  pass.dt = s.cfg.dt;
  pass.prefetch = s.p.size() >= kPrefetchFrom;
  return pass;
}

double FusedForces::drift_range(const EngineState& s, const RodPlacement& drift, std::size_t lo, std::size_t hi) {
  // The rows of the pair pass are packed from the new values while they are in registers: a
  // packing loop of its own read them back from memory, where a large bed's had gone.
  return drift_particles(drift_pass(s, drift), lo, hi);
}

void FusedForces::add_moved_ahead(std::size_t thread, const Moved& moved) {
  double* mine = &thread_moved_ahead_[kMovedStride * thread];
  mine[0] = std::max(mine[0], moved.grains);
  mine[1] = std::max(mine[1], moved.rod);
}

double FusedForces::place_rod_after_carry(const EngineState& s, const RodPlacement& now) {
  Moved moved;
  for (std::size_t t = 0; t < thread_moved_ahead_.size(); t += kMovedStride) {
    moved.grains = std::max(moved.grains, thread_moved_ahead_[t]);
    moved.rod = std::max(moved.rod, thread_moved_ahead_[t + 1]);
  }
  // Compared bit for bit, so that the placement made then is the one made now.
  if (std::memcmp(&now, &carried_rod_, sizeof now) == 0) return std::max(moved.grains, moved.rod);
  // The rod's motion changed since (a force-controlled pull): placed anew, as drift_one does.
  const std::vector<Vec3>& x_build = s.nl.positions_at_build();
  const bool check = x_build.size() == s.p.size();
  moved.rod = 0.0;
  for (const std::uint32_t i : plan_.kinematic) {
    const Vec3 xi = integrate::placed(s.x_ref[i], now.rod_offset);
    packed_.set(i, xi, s.p.radius[i], now.rod_velocity, s.p.omega[i], s.p.mass[i]);
    if (check) moved.rod = std::max(moved.rod, norm2(xi - x_build[i]));
  }
  return std::max(moved.grains, moved.rod);
}

void FusedForces::rows_to_store(ParticleStore& p, std::size_t begin, std::size_t end) const {
  for (std::size_t i = begin; i < end; ++i) {
    const PackedRow &x = packed_.position_radius[i], &v = packed_.velocity[i], &w = packed_.spin[i];
    p.x[i] = {x.a, x.b, x.c};
    p.v[i] = {v.a, v.b, v.c};
    p.omega[i] = {w.a, w.b, w.c};
  }
}

void FusedForces::settle_rows(ParticleStore& p) const {
  const std::size_t n = p.size();
#pragma omp parallel if (n >= kParallelMin)
  {
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    rows_to_store(p, n * me / nt, n * (me + 1) / nt);
  }
}

std::vector<Vec3> FusedForces::by_particle(const std::vector<std::uint32_t>& candidates,
                                           const std::vector<Vec3>& by_candidate, const std::vector<Vec3>& pending,
                                           std::size_t particles) {
  if (!pending.empty()) return pending;
  std::vector<Vec3> out(particles, Vec3{});
  for (std::size_t c = 0; c < candidates.size() && c < by_candidate.size(); ++c)
    if (candidates[c] < out.size()) out[candidates[c]] = by_candidate[c];
  return out;
}

void FusedForces::set_wall_shear(std::vector<Vec3> side, std::vector<Vec3> floor) {
  pending_side_ = std::move(side);
  pending_floor_ = std::move(floor);
  plan_.generation = ~std::uint64_t{0};  // the candidates take them up at the next evaluation
}

void FusedForces::permute(const std::vector<std::uint32_t>& perm, std::size_t particles) {
  // The histories by particle (by the old candidates' indices), reordered with the particles.
  std::vector<Vec3> side = wall_shear_side(particles), floor = wall_shear_floor(particles);
  std::vector<Vec3> side_out(perm.size()), floor_out(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) {
    side_out[k] = side[perm[k]];
    floor_out[k] = floor[perm[k]];
  }
  set_wall_shear(std::move(side_out), std::move(floor_out));
}

FusedForces::Outcome FusedForces::evaluate(const EngineState& s, const Request& e) {
  const bool update_history = e.phase == Phase::step, second_kick = e.phase == Phase::step;
  const RodPlacement* drift = e.drift;
  const PairResults results = e.results;
  const bool rows_ready = e.rows_ready;
  bool carry = e.carry;
  ParticleStore& p = s.p;
  derive_from_list(s);
  derive_kick_factors(s);
  plan_thread_ranges(p.size());
  thread_busy_.resize(plan_.ranges.size() > 1 ? plan_.ranges.size() - 1 : 1, 0.0);
  const SimulationConfig& cfg = s.cfg;
  PairList& pl = s.nl.pairs();
  const double dt = cfg.dt;
  const auto& x = p.x;
  const auto& v = p.v;
  const auto& om = p.omega;
  const auto& rad = p.radius;
  const auto& mass = p.mass;

  const std::size_t n = p.size();
  packed_.resize(n);
  const bool sums_in_pass = n >= cfg.pair_sums_from;
  // Each thread's ring of sums (sums_ring_rows, SumsRing), zero between passes: the per-particle pass
  // zeroes the sums it reads.
  const std::size_t ring = sums_ring_rows(plan_.reach);
  const std::size_t rings = static_cast<std::size_t>(std::max(1, thread_count()));
  if (sums_in_pass && pair_sums_.size() != rings * ring) pair_sums_.assign(rings * ring, PairSums{});
  const PairPass pass{pl.first.data(),
                      pl.second.data(),
                      plan_.m_eff.data(),
                      packed_.position_radius.data(),
                      packed_.velocity.data(),
                      packed_.spin.data(),
                      pl.shear.data(),
                      pl.force.data(),
                      pl.n_cross_ft.data(),
                      cfg.contact,
                      dt,
                      n >= kPrefetchFrom};
  const Container& box = cfg.container;
  // The container where it is at this step's positions (a vibrated container moves).
  const ContainerPose pose = e.pose;
  const Vec3 g = cfg.gravity;
  const double drag = cfg.drag;
  // The wall contacts of a step, for the grains that can touch a wall (derive_from_list).
  const auto wall_pass = [&](std::vector<Vec3>& shear, std::vector<Vec3>& force,
                             const std::vector<std::uint32_t>& candidates, std::vector<Vec3>& ncf) {
    return WallPass{candidates.data(),
                    packed_.position_radius.data(),
                    packed_.velocity.data(),
                    packed_.spin.data(),
                    shear.data(),
                    force.data(),
                    ncf.data(),
                    box.wall,
                    dt,
                    pose.axis_x,
                    pose.axis_y,
                    pose.velocity};
  };
  const WallPass side_pass = wall_pass(shear_side_, cf_side_, plan_.side_candidates, ncf_side_);
  const WallPass floor_pass = wall_pass(shear_floor_, cf_floor_, plan_.floor_candidates, ncf_floor_);
  const auto first_candidate = [](const std::vector<std::uint32_t>& candidates, std::size_t i) {
    return static_cast<std::size_t>(std::lower_bound(candidates.begin(), candidates.end(), i) - candidates.begin());
  };
  // What the finishing pass reads and writes (particle_passes.hpp).
  FinishPass finishing;
  static_cast<ParticleArrays&>(finishing) = particle_arrays(s);
  // The walls' forces are kept per particle only for a step that is observed (wall_force_side).
  const bool keep_walls = results == PairResults::store;
  finishing.side = {plan_.side_candidates.data(), plan_.side_candidates.size(), cf_side_.data(), ncf_side_.data(),
                    keep_walls ? s.wall_force_side.data() : nullptr};
  finishing.floor = {plan_.floor_candidates.data(), plan_.floor_candidates.size(), cf_floor_.data(), ncf_floor_.data(),
                     keep_walls ? s.wall_force_floor.data() : nullptr};
  finishing.gravity = g;
  finishing.drag = drag;
  finishing.gas = cfg.gas.enabled() ? &cfg.gas : nullptr;
  finishing.second_kick = second_kick;
  // The next step's first half in the finishing pass (FinishPass::ahead): the halos, whose pairs'
  // results are gathered, are kicked and drifted by the kick-drift pass's body after it.
  carry = carry && sums_in_pass && update_history && second_kick;
  DriftPass halo_drift{};
  if (carry) {
    // The rod where the next step puts it if its motion stays as it is (place_rod_after_carry).
    const RodPlacement next = e.next;
    const std::vector<Vec3>& x_build = s.nl.positions_at_build();
    finishing.ahead = {packed_.position_radius.data(),
                       packed_.velocity.data(),
                       packed_.spin.data(),
                       x_build.size() == n ? x_build.data() : nullptr,
                       s.x_ref.data(),
                       next.rod_offset,
                       next.rod_velocity,
                       dt,
                       n >= kPrefetchFrom ? kWallChunk : 0};  // x_build for the next chunk
    halo_drift = drift_pass(s, next);
    carried_rod_ = next;
  }
  // Particle i's sums, its wall contacts and gravity, and its second half-kick. side_slot and
  // floor_slot: the first wall candidates at or after i, advanced past i (i is a candidate when
  // the slot names it). Instantiated apart for a step (Step true) and for an evaluation outside
  // one, and inlined into finish_range's loops: called once per particle, it loaded each of its
  // captured references anew for every particle (8 % of the small bed's step).
  const auto finish_particle = [&](const FinishPass& fin, auto step, auto summed, std::size_t i, std::size_t& side_slot,
                                   std::size_t& floor_slot) __attribute__((always_inline)) {
    constexpr bool Step = decltype(step)::value;
    Vec3 f{}, t{};
    if constexpr (decltype(summed)::value) {
      PairSums& sum = fin.sums[i];
      f = sum.force;
      t = sum.n_cross_ft;
      sum = {};  // zero for the next pass
    } else {
      // The order of the pair pass's sums (PairPass::sums): second-partner pairs first.
      for (std::uint32_t r = pl.rev_offset[i]; r < pl.rev_offset[i + 1]; ++r) {
        const std::uint32_t k = pl.rev_pair[r];
        f -= pl.force[k];
        t += pl.n_cross_ft[k];
      }
      for (std::uint32_t k = pl.offset[i]; k < pl.offset[i + 1]; ++k) {
        f += pl.force[k];
        t += pl.n_cross_ft[k];
      }
    }
    if constexpr (Step) {
      finish_one_in_step(fin, i, f, t, side_slot, floor_slot);
    } else {
      finish_one_particle(fin, i, f, t, [&](Vec3& force, Vec3& torque) {
        // An evaluation outside a step (setup, a refresh after the state was edited) checks
        // every grain.
        // A grain that is no wall candidate has no history with it (zero) and keeps none (the
        // evaluation updates no history).
        Vec3 no_history{};
        const auto history = [&](const std::vector<std::uint32_t>& candidates, std::vector<Vec3>& by_candidate,
                                 std::size_t& slot) -> Vec3& {
          if (slot < candidates.size() && candidates[slot] == i) return by_candidate[slot++];
          no_history = {};
          return no_history;
        };
        // One wall's contact: its force kept for the stress measurement, added with its torque.
        const auto add_wall = [&](const WallContact& c, const std::vector<std::uint32_t>& candidates,
                                  std::vector<Vec3>& by_candidate, std::size_t& slot, std::vector<Vec3>& kept) {
          const ContactForce cf = wall_force(c, rad[i], mass[i], v[i], om[i], history(candidates, by_candidate, slot),
                                             box.wall, dt, false, pose.velocity);
          kept[i] = cf.force;
          force += cf.force;
          torque -= rad[i] * cf.n_cross_ft;
        };
        if (box.radius > 0.0)
          add_wall(side_contact(x[i], rad[i], box, pose), plan_.side_candidates, shear_side_, side_slot,
                   s.wall_force_side);
        if (box.has_floor)
          add_wall(floor_contact(x[i], rad[i], pose.floor_z), plan_.floor_candidates, shear_floor_, floor_slot,
                   s.wall_force_floor);
      });
    }
  };

  // Particles [begin, end): `summed` those whose pair sums the pair pass formed, the others gather
  // their pairs' results. Not inlined (called once or twice a step), so that a profile tells the
  // per-particle pass from the waits in the region around it.
  const auto finish_range = [&](const FinishPass& fin, auto summed, std::size_t begin, std::size_t end)
      __attribute__((noinline)) {
    std::size_t side_slot = first_candidate(plan_.side_candidates, begin);
    std::size_t floor_slot = first_candidate(plan_.floor_candidates, begin);
    if (!update_history) {
      for (std::size_t i = begin; i < end; ++i)
        finish_particle(fin, std::false_type{}, summed, i, side_slot, floor_slot);
    } else if constexpr (decltype(summed)::value) {
      // A step whose pair pass formed the sums: vectorised.
      const Moved moved = finish_particles(fin, begin, end);
      if (carry) add_moved_ahead(static_cast<std::size_t>(omp_get_thread_num()), moved);
    } else {
      for (std::size_t i = begin; i < end; ++i)
        finish_particle(fin, std::true_type{}, summed, i, side_slot, floor_slot);
    }
  };

  // The particles of [lo, hi) that can be second partner of a pair whose first partner is
  // below lo (none for the range that starts at 0).
  const auto halo_size = [&](std::size_t lo, std::size_t hi) -> std::size_t {
    return lo == 0 ? 0 : std::min(hi, lo + plan_.reach) - lo;
  };
  // Visits thread me's share of the halos (an even split of all of them, in particle order) as
  // particle ranges [begin, end).
  const auto for_halo_share = [&](std::size_t nt, std::size_t me, auto&& visit) {
    std::size_t halo_total = 0;
    for (std::size_t u = 1; u < nt; ++u) {
      const auto [ulo, uhi] = thread_particles(u, nt, n);
      halo_total += halo_size(ulo, uhi);
    }
    const std::size_t share_lo = halo_total * me / nt, share_hi = halo_total * (me + 1) / nt;
    std::size_t before = 0;  // halo particles of the threads below u
    for (std::size_t u = 1; u < nt && before < share_hi; ++u) {
      const auto [ulo, uhi] = thread_particles(u, nt, n);
      const std::size_t size = halo_size(ulo, uhi);
      const std::size_t a = std::max(before, share_lo), b = std::min(before + size, share_hi);
      if (a < b) visit(ulo + (a - before), ulo + (b - before));
      before += size;
    }
  };
  const bool can_check = s.nl.positions_at_build().size() == n;
  thread_moved_.assign(kMovedStride * static_cast<std::size_t>(std::max(1, thread_count())), 0.0);
  thread_moved_ahead_.assign(thread_moved_.size(), 0.0);
  bool moved_too_far = false;
  const std::uint64_t first_round = barrier_.open(static_cast<std::size_t>(std::max(1, thread_count())));
  // The barrier after the pairs: the second of the region, or its only one where the rows are
  // ready (below).
  const std::uint64_t pairs_round = rows_ready ? first_round : first_round + 1;
  // One parallel region for the whole step: on this VM an empty region costs ~3.3 us, twice an
  // OpenMP barrier and ten times a SpinBarrier, and a step of the small bed takes ~100 us.
#pragma omp parallel if (n >= kParallelMin)
  {
    // Each thread owns one contiguous range of particles, the same in every pass, and the pairs
    // whose first partner is in it: most of what a pass reads was then written by the same
    // core, and on this VM a cache line that moves between cores costs more than its work.
    // Each pair and each particle is independent, so the split changes nothing but who
    // computes what.
    // A particle of the range can be second partner in the previous range's pairs only if it
    // lies within `reach` of the range's start: those wait for the barrier, the others are
    // finished as soon as the thread's own pairs are done.
    const auto nt = static_cast<std::size_t>(omp_get_num_threads());
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    const auto [lo, hi] = thread_particles(me, nt, n);
    const std::size_t halo_end = lo + halo_size(lo, hi);
    const double t0 = omp_get_wtime();
    // The first half of the step for the particles this thread finishes: the range above its
    // halo, and its share of the halos. Their velocities, spins and forces were last written by
    // this thread (in the last step's sums), so their lines are in its cache; drifting the
    // halos by their owners pulled them across cores, and left the top thread, which has more
    // particles, drifting while the others waited (bench/ENGINE.md, "Measured choices").
    const auto first_half = [&](std::size_t begin, std::size_t end) {
      if (drift != nullptr)
        thread_moved_[kMovedStride * me] =
            std::max(thread_moved_[kMovedStride * me], drift_range(s, *drift, begin, end));
      else
        for (std::size_t i = begin; i < end; ++i) packed_.set(i, x[i], rad[i], v[i], om[i], mass[i]);
    };
    // With the rows ready, only the halos' state is read from the store (their gather's
    // finishing reads v and omega there), so theirs is brought in from the rows.
    if (rows_ready) {
      for_halo_share(nt, me, [&](std::size_t begin, std::size_t end) { rows_to_store(p, begin, end); });
    } else {
      for_halo_share(nt, me, first_half);
      first_half(halo_end, hi);
    }
    const double t1 = omp_get_wtime();
    // With the rows ready, the first half wrote only the halos' store, which nothing reads
    // before the barrier after the pairs, and the verdict below needs no maxima: no wait here.
    // Each barrier on this VM costs the two threads their difference in time since the last one.
    if (!rows_ready) barrier_.wait(me, nt, first_round);
    // Every thread reaches the same verdict from the same maxima (a maximum is exact in any
    // order), so all or none of them take the barriers below.
    bool evaluate = true;
    if (drift != nullptr) {
      double max_d2 = 0.0;
      for (std::size_t t = 0; t < thread_moved_.size(); t += kMovedStride) max_d2 = std::max(max_d2, thread_moved_[t]);
      evaluate = can_check && !s.nl.moved_beyond_half_skin(max_d2);
      if (!evaluate && omp_get_thread_num() == 0) moved_too_far = true;
    }
    if (evaluate) {
      const double t2 = omp_get_wtime();
      // The pair pass sums the pairs of the particles above the halo, all of whose pairs are
      // this thread's: the per-particle pass then reads one sum for each, where it gathered
      // each pair's results, the second partners' from a cross-section of the bed below.
      PairPass mine = pass;
      FinishPass my_finishing = finishing;
      if (sums_in_pass) {
        mine.sums = {pair_sums_.data() + me * ring, lo, ring - 1};
        mine.sum_lo = halo_end;
        mine.sum_hi = hi;
        mine.store_results = results == PairResults::store;
        my_finishing.sums = mine.sums;
      }
      // The pairs in chunks of particles, each followed by its wall contacts, which read rows the
      // pairs have just read: after the whole range a large bed's rows came from memory again
      // (394,100 particles: the wall pass 10 % of the step, 6 % chunked). A chunk ends at a
      // particle, so a pass still holds all the pairs of each first partner it names.
      const auto& side = plan_.side_candidates;
      const auto& floor = plan_.floor_candidates;
      std::size_t side_at = first_candidate(side, lo), floor_at = first_candidate(floor, lo);
      for (std::size_t a = lo; a < hi;) {
        // Chunks start at lo + a multiple of kWallChunk, so that none wraps around the ring of
        // sums (sums_ring_rows); a setup evaluation runs in chunks too, for the same reason.
        const std::size_t b = std::min(hi, a + kWallChunk);
        evaluate_pairs(mine, pl.offset[a], pl.offset[b], update_history);
        if (update_history) {
          const std::size_t side_end = first_candidate(side, b), floor_end = first_candidate(floor, b);
          evaluate_walls(side_pass, WallKind::cylinder, box.radius, side_at, side_end, true);
          evaluate_walls(floor_pass, WallKind::floor, pose.floor_z, floor_at, floor_end, true);
          side_at = side_end;
          floor_at = floor_end;
        }
        // The chunk's particles above the halo have all their pairs and wall contacts now (a
        // particle is second partner only of pairs whose first partner lies below it): finished
        // while their sums and rows are in the cache.
        if (b > halo_end) {
          if (sums_in_pass)
            finish_range(my_finishing, std::true_type{}, std::max(a, halo_end), b);
          else
            finish_range(my_finishing, std::false_type{}, std::max(a, halo_end), b);
        }
        a = b;
      }
      const double t3 = omp_get_wtime();
      barrier_.wait(me, nt, pairs_round);
      const double t4 = omp_get_wtime();
      // The halos wait for the barrier; all threads share them, or each thread's halo would
      // keep the others waiting at the region's end (on the small bed, a seventh of a
      // thread's particles). Each particle's sums are its own, whoever forms them.
      for_halo_share(nt, me, [&](std::size_t begin, std::size_t end) {
        finish_range(my_finishing, std::false_type{}, begin, end);
        if (carry) add_moved_ahead(me, drift_particles_apart(halo_drift, begin, end));
      });
      if (me < thread_busy_.size()) thread_busy_[me] += (t1 - t0) + (t3 - t2) + (omp_get_wtime() - t4);
    }
  }
  barrier_.close(moved_too_far ? first_round : pairs_round);
  if (moved_too_far) return {};
  return {true, carry};
}

}  // namespace rodpull
