#pragma once
/// \file FusedForces: the execution of a force evaluation, fused into one OpenMP region per step.
///
/// Simulation owns the state (particles, pair list, configuration, the rod's motion) and says
/// what a step does; FusedForces owns how it is done fast: the packed rows the pair pass reads,
/// the pair sums it forms, the threads' particle ranges and their balance, the barriers, and the
/// wall candidates with the one wall history kept in their order. Its oracle is the whole step
/// written plainly, ReferenceStepper (tests/unit/test_reference_stepper.cpp).
///
/// One region, in this order for each thread's contiguous range of particles:
///   1. (with a drift) the first half-kick and drift of its grains, the rod placed, rows packed;
///   2. the pairs in chunks of particles, each chunk followed by its wall contacts;
///   3. the chunk's particles above the thread's halo finished at once (sums, walls, gravity,
///      drag, gas, second half-kick; with carry also the next step's first half);
///   4. after a barrier, the halos (particles that are second partner of the previous range's
///      pairs), shared out over all threads.
/// Each pair and each particle is computed by one thread from the same inputs in a fixed order,
/// so the bits do not depend on the number of threads.
#include <cstdint>
#include <utility>
#include <vector>

#include "rodpull/core/parallel.hpp"
#include "rodpull/core/particles.hpp"
#include "rodpull/engine/pair_forces.hpp"
#include "rodpull/engine/particle_passes.hpp"
#include "rodpull/engine/simulation_config.hpp"
#include "rodpull/neighbor/pair_list.hpp"

namespace rodpull {

/// Simulation's state, lent to a force evaluation for the call.
struct EngineState {
  const SimulationConfig& cfg;
  ParticleStore& p;
  NeighborList& nl;
  const std::vector<Vec3>& x_ref;  ///< each rod sphere's position at zero offset
  /// The walls' force on each particle, kept for the stress measurement.
  std::vector<Vec3>& wall_force_side;
  std::vector<Vec3>& wall_force_floor;
  std::uint64_t particle_edits;  ///< Simulation's count of write accesses (the kick factors follow it)
};

/// Where the rod is at a step, and its velocity.
struct RodPlacement {
  Vec3 rod_offset, rod_velocity;
};

class FusedForces {
 public:
  enum class Phase {
    outside_step,  ///< setup or a refresh: history neither accumulated nor projected, no kick
    step,          ///< a step: history updated, the second half-kick in the finishing pass
  };
  struct Request {
    Phase phase = Phase::outside_step;
    /// With it, first the half-kick and drift in the same region; evaluate returns false,
    /// without evaluating, if some particle then moved beyond half the skin (the caller rebuilds
    /// and evaluates again).
    const RodPlacement* drift = nullptr;
    PairResults results = PairResults::store;
    /// (No drift) the rows already hold this step's drifted grains and placed rod, left by the
    /// last step (carried).
    bool rows_ready = false;
    /// The finishing pass also half-kicks and drifts the grains into the next step and places
    /// the rod at `next` (honoured only in a step of a bed whose pair pass forms the sums).
    bool carry = false;
    RodPlacement next;
    ContainerPose pose;  ///< the container at this step's positions
  };
  struct Outcome {
    bool evaluated = false;  ///< false: a drift went beyond half the skin, nothing evaluated
    bool carried = false;    ///< the grains were left in the next step, in the rows only
  };

  /// The forces of the state: pairs, walls, gravity, drag and gas, into s.p.force and torque,
  /// with Request's kick, drift and carry around them.
  Outcome evaluate(const EngineState& s, const Request& r);

  /// Shift the threads' shares of the work towards their measured speeds (only who computes
  /// what changes).
  void rebalance(std::size_t particles);
  /// With carried grains, at the new step: the rod's rows placed anew if its motion changed
  /// since the carry placed it; returns the largest squared displacement since the list's build
  /// over the grains and the rod spheres.
  double place_rod_after_carry(const EngineState& s, const RodPlacement& now);
  /// x, v and omega of every particle from the rows into the store (after a carry).
  void settle_rows(ParticleStore& p) const;

  /// The wall history of each particle (a restored state, a reordering): the candidates take it
  /// up at the next evaluation.
  void set_wall_shear(std::vector<Vec3> side, std::vector<Vec3> floor);
  /// Each particle's history with the side wall and with the floor, from the one wall history.
  [[nodiscard]] std::vector<Vec3> wall_shear_side(std::size_t particles) const {
    return by_particle(plan_.side_candidates, shear_side_, pending_side_, particles);
  }
  [[nodiscard]] std::vector<Vec3> wall_shear_floor(std::size_t particles) const {
    return by_particle(plan_.floor_candidates, shear_floor_, pending_floor_, particles);
  }
  /// The particles are reordered (new index k = old perm[k]): the wall history follows them and
  /// the plan is derived anew.
  void permute(const std::vector<std::uint32_t>& perm, std::size_t particles);
  /// The indices of the kinematic particles of the list's plan, ascending.
  [[nodiscard]] const std::vector<std::uint32_t>& kinematic() const { return plan_.kinematic; }
  /// The time step of the kick factors in use.
  [[nodiscard]] double kick_dt() const { return kick_.dt; }

 private:
  /// Per-pair constants and wall candidates for the current pair list (see plan_).
  void derive_from_list(const EngineState& s);
  /// The half-kick factors of every particle for the current time step (see kick_).
  void derive_kick_factors(const EngineState& s);
  /// Particle ranges of equal estimated work, one per thread of the next parallel region.
  void plan_thread_ranges(std::size_t particles);
  /// Thread t's range in a team of nt: the planned one, or an even split if the team differs.
  [[nodiscard]] std::pair<std::size_t, std::size_t> thread_particles(std::size_t t, std::size_t nt,
                                                                     std::size_t particles) const;
  [[nodiscard]] ParticleArrays particle_arrays(const EngineState& s);
  /// The kick-drift pass's inputs for the current state.
  [[nodiscard]] DriftPass drift_pass(const EngineState& s, const RodPlacement& drift);
  /// The first half of a step for particles [lo, hi) (drift_particles), with the rows for the
  /// pair pass. Not inlined, so that a profile tells it from the per-particle pass of the region.
  [[gnu::noinline]] double drift_range(const EngineState& s, const RodPlacement& drift, std::size_t lo, std::size_t hi);
  /// Thread `thread`'s maxima of what its passes drifted ahead (thread_moved_ahead_).
  void add_moved_ahead(std::size_t thread, const Moved& moved);
  /// x, v and omega of particles [begin, end) from the rows into the store.
  void rows_to_store(ParticleStore& p, std::size_t begin, std::size_t end) const;
  [[nodiscard]] static std::vector<Vec3> by_particle(const std::vector<std::uint32_t>& candidates,
                                                     const std::vector<Vec3>& by_candidate,
                                                     const std::vector<Vec3>& pending, std::size_t particles);

  /// Derived from the pair list at its build, valid until the next one: m_eff of each
  /// pair (constant while the list lasts), and which grains can reach a wall before the next
  /// rebuild (no particle moves more than skin/2 until then). A grain far from both walls skips
  /// the wall contacts, most of the per-particle work.
  struct Plan {
    std::uint64_t generation = ~std::uint64_t{0};
    KinematicMass rule = KinematicMass::infinite;
    /// The container's excursion the wall candidates allow for (Vibration::reach, its axis).
    double vibration_reach = 0.0;
    VibrationAxis vibration_axis = VibrationAxis::vertical;
    std::vector<double> m_eff;
    /// The wall candidates of each wall, ascending (the wall pass, evaluate_walls).
    std::vector<std::uint32_t> side_candidates, floor_candidates;
    std::vector<std::uint32_t> kinematic;  ///< indices of the kinematic particles, ascending
    /// Largest second - first over the pairs: a particle p is second partner only in pairs whose
    /// first partner is at least p - reach.
    std::uint32_t reach = 0;
    std::vector<std::uint64_t> work_prefix;  ///< estimated work of particles [0, i)
    std::vector<std::size_t> ranges;         ///< thread t owns particles [ranges[t], ranges[t+1])
  } plan_;
  /// The wall history: each wall candidate's, in the candidates' order (Plan::side_candidates,
  /// floor_candidates), which the wall pass reads in sequence (kept per particle, each was a miss
  /// from memory in a large bed: half of the wall pass at 394,100 particles).
  std::vector<Vec3> shear_side_, shear_floor_;
  /// Per particle, only between a restored state or a reordering and the next derive_from_list,
  /// whose new candidates take the histories up; empty otherwise.
  std::vector<Vec3> pending_side_, pending_floor_;
  /// Force and n x F_t of each wall candidate in the step being evaluated, in candidate order:
  /// the per-particle pass reads them in its order, where the per-particle arrays cost a cache
  /// miss each.
  std::vector<Vec3> cf_side_, ncf_side_, cf_floor_, ncf_floor_;
  /// dt/2m and dt/2I of each particle, the factors of both half-kicks, derived once per time step
  /// and particle set: the four divisions of a particle's two half-kicks were a few per cent of a
  /// step. The same quotients as dividing in place, so the same bits.
  struct KickFactors {
    double dt = 0.0;
    std::uint64_t edits = ~std::uint64_t{0};
    std::vector<double> v, omega;
  } kick_;
  /// Positions, radii, velocities and spins in the layout of the pair pass.
  PackedParticles packed_;
  /// The pair sums the pair pass forms for the particles above the threads' halos
  /// (PairPass::sums): one ring per thread (sums_ring_rows in fused_forces.cpp), thread t's
  /// particle i at row (i - its first particle) mod the ring's size; zero outside a force
  /// evaluation.
  std::vector<PairSums> pair_sums_;
  /// As thread_moved_, for what was drifted ahead: per thread the grains' and the rod's maxima.
  std::vector<double> thread_moved_ahead_;
  RodPlacement carried_rod_;          ///< where the carry placed the rod
  std::vector<double> thread_moved_;  ///< per thread (a cache line apart): largest squared drift since the build
  std::vector<double> thread_busy_;   ///< seconds each thread worked in force passes since the last rebalance
  std::vector<double> thread_share_;  ///< each thread's share of the estimated work (sums to 1)
  SpinBarrier barrier_;               ///< the barriers inside the region
};

}  // namespace rodpull
