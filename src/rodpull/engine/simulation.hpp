#pragma once
/// \file Simulation: owns the state and runs the fixed phases of one time step.
///
/// One step, in this order (the order of LAMMPS `run` with fix nve/sphere, so forces and the
/// history increment see full-step positions and half-step velocities, physics.md §1.9):
///   1. half kick of grains (v, omega) and drift of their positions
///   2. move the kinematic particles (the rod) to their prescribed positions
///   3. rebuild the pair list if some particle moved more than skin/2 (optionally re-sorting)
///   4. pair contacts, each pair on its own (history updated, per-pair force stored)
///   5. per-particle reduction of pair forces, plus wall contacts and gravity for grains
///   6. half kick of grains
/// Every parallel loop writes only its own slots and every reduction has a fixed order, so a
/// run gives the same bits with any number of threads.
///
/// A step that nobody observes (PairResults::skip), in a bed whose pair pass forms the sums, does
/// the next step's phases 1-2 in its phases 5-6, particle by particle (the rod placed by its
/// present motion, and placed anew should that change before the next step), and leaves the
/// result in the pair pass's rows only (ahead_); the next step then starts at phase 3. The same
/// operations in the same order, so the same bits: what changes is that a large bed's
/// particles are streamed from memory once a step instead of twice.
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "rodpull/contact/hertz_history.hpp"
#include "rodpull/core/parallel.hpp"
#include "rodpull/core/particles.hpp"
#include "rodpull/engine/pair_forces.hpp"
#include "rodpull/engine/particle_passes.hpp"
#include "rodpull/geometry/container.hpp"
#include "rodpull/neighbor/pair_list.hpp"

namespace rodpull {

/// How a kinematic partner enters the contact's effective mass (physics.md §1.6).
enum class KinematicMass {
  infinite,  ///< m_eff = m_grain (LAMMPS fix freeze on the rod): the default
  own,       ///< m_eff from the rod sphere's own mass (a plain LAMMPS fix move)
};

struct SimulationConfig {
  ContactParams contact;         ///< grain-grain and grain-rod law
  Container container;           ///< walls (grains only)
  Vec3 gravity{0.0, 0.0, -9.8};  ///< acceleration on grains [m/s^2]
  double dt = 0.0;               ///< time step [s]
  double skin = 0.0;             ///< neighbour skin [m]
  bool sort_on_rebuild = true;   ///< reorder particles spatially at each rebuild
  KinematicMass kinematic_mass = KinematicMass::infinite;
  double drag = 0.0;  ///< viscous drag rate on grains, F = -drag m v [1/s] (preparation)
  GasFlow gas;        ///< gas flowing up through the bed, its drag on each grain (off by default)
  /// Beds of at least this many particles have the pair pass form the per-particle pair sums
  /// (PairPass::sums), can skip storing the pairs' results and leave their grains in the next
  /// step (PairResults::skip); smaller ones gather the sums from the stored results, in the same
  /// order, so with the same bits. Every bed by default: with the next step's kick and drift in
  /// the finishing pass, the sums in the pass are faster even where the results are in cache
  /// (measured: bench/ENGINE.md, "Measured choices", pair_sums_from).
  std::size_t pair_sums_from = 0;
};

/// Whether a step stores each pair's force and n x F_t (PairList::force, n_cross_ft). The step
/// itself needs only their sums; the pairs' results are for observers of the state after it
/// (stresses, the rod's normal load, contact counts, checkpoints). Storing them was a seventh of
/// the full bed's step (51,546 particles, 1 thread), so the steps that nobody observes skip it.
///
/// A step that skips them may also leave its grains half-kicked and drifted into the next step
/// (in a bed whose pair pass forms the sums, Simulation::ahead_): until the next step, only the
/// rod's force and motion, the step count and the configuration may be read, the rod's motion
/// and the configuration set (a changed time step then makes step() throw), and particles()
/// throws.
enum class PairResults {
  store,  ///< every pair's results, as observers read them
  skip,   ///< no observer before the next step: the pairs' slots keep stale values
};

/// Prescribed motion of all kinematic particles: x = x_ref + offset, with offset advancing as
/// base + velocity (t - t_origin) (LAMMPS fix move linear, not an accumulated sum).
struct KinematicMotion {
  Vec3 base{};
  Vec3 velocity{};
  std::uint64_t origin_step = 0;
};

class Simulation {
 public:
  Simulation(SimulationConfig config, ParticleStore particles);

  /// First force evaluation of a run: builds the list; history is neither accumulated nor
  /// projected (LAMMPS `setup`).
  void setup();
  /// Advance one step. With PairResults::skip the pairs' results are stale until a step that
  /// stores them (or a force evaluation outside a step); the state itself is the same.
  void step(PairResults results = PairResults::store);
  /// Advance n steps; only the last stores the pairs' results.
  void run(std::uint64_t n);
  /// Whether PairList::force and n_cross_ft are those of the current state (false after a step
  /// that skipped them). Every observer that reads them checks this (require_pair_results).
  [[nodiscard]] bool pair_results_current() const { return !pair_results_stale_; }
  /// Throws std::logic_error naming `reader` if the pairs' results are stale.
  void require_pair_results(const char* reader) const;

  // --- state -----------------------------------------------------------------------------
  /// Throws std::logic_error after a step that left the grains in the next step (PairResults).
  [[nodiscard]] const ParticleStore& particles() const {
    require_settled("particles");
    return p_;
  }
  /// Write access: masses or radii may change, so the kick factors are derived anew.
  [[nodiscard]] ParticleStore& particles() {
    require_settled("particles");
    ++particle_edits_;
    return p_;
  }
  /// Whether the particles are those of the current step (false after a step that left the
  /// grains in the next one, PairResults::skip).
  [[nodiscard]] bool settled() const { return !ahead_; }
  [[nodiscard]] const SimulationConfig& config() const { return cfg_; }
  [[nodiscard]] SimulationConfig& config() { return cfg_; }
  [[nodiscard]] std::uint64_t step_count() const { return step_; }
  [[nodiscard]] double time() const { return static_cast<double>(step_) * cfg_.dt; }
  /// Where the container is at the present step (it moves only while it is vibrated).
  [[nodiscard]] ContainerPose container_pose() const { return cfg_.container.pose_at(step_, cfg_.dt); }
  void set_step_count(std::uint64_t s) { step_ = s; }
  [[nodiscard]] const NeighborList& neighbors() const { return nl_; }
  [[nodiscard]] NeighborList& neighbors() { return nl_; }

  /// History of each particle with the side wall and with the floor (same index as particles),
  /// from the one wall history, which the wall candidates keep in their order (wall_shear_cand_):
  /// every other grain's is zero (it cannot touch the wall before the next rebuild).
  [[nodiscard]] std::vector<Vec3> wall_shear_side() const {
    return wall_shear_by_particle(derived_.side_candidates, wall_shear_cand_side_, pending_side_);
  }
  [[nodiscard]] std::vector<Vec3> wall_shear_floor() const {
    return wall_shear_by_particle(derived_.floor_candidates, wall_shear_cand_floor_, pending_floor_);
  }
  /// Each particle's wall histories (a restored state); the candidates take them up at the next
  /// force evaluation.
  void set_wall_shear(std::vector<Vec3> side, std::vector<Vec3> floor);
  /// Force of the side wall and of the floor on each particle at the last evaluation [N]
  /// (same index as particles), kept for the stress measurement (paper Eq. 3 with walls). Like
  /// the pairs' results, not kept by a step that skips them: then they throw std::logic_error.
  [[nodiscard]] const std::vector<Vec3>& wall_force_side() const {
    require_pair_results("wall_force_side");
    return wall_force_side_;
  }
  [[nodiscard]] const std::vector<Vec3>& wall_force_floor() const {
    require_pair_results("wall_force_floor");
    return wall_force_floor_;
  }
  /// Reference position of each kinematic particle (offset 0).
  [[nodiscard]] const std::vector<Vec3>& kinematic_reference() const { return x_ref_; }
  std::vector<Vec3>& kinematic_reference() {
    require_settled("kinematic_reference");
    return x_ref_;
  }

  // --- kinematic particles (the rod) --------------------------------------------------------
  /// Move all kinematic particles at constant velocity from now on.
  void set_kinematic_velocity(const Vec3& v);
  [[nodiscard]] const KinematicMotion& kinematic_motion() const { return motion_; }
  void set_kinematic_motion(const KinematicMotion& m) { motion_ = m; }
  /// Current displacement of the kinematic particles from their reference positions [m].
  [[nodiscard]] Vec3 kinematic_offset() const { return kinematic_offset_at(step_); }
  /// The displacement at step `step` with the present motion.
  [[nodiscard]] Vec3 kinematic_offset_at(std::uint64_t step) const;
  /// Total contact force on the kinematic particles at the last evaluation [N].
  [[nodiscard]] const Vec3& kinematic_force() const { return kinematic_force_; }

  // --- observables --------------------------------------------------------------------------
  /// Translational and rotational kinetic energy of the grains [J].
  [[nodiscard]] double kinetic_energy_translational() const;
  [[nodiscard]] double kinetic_energy_rotational() const;
  /// Number of touching pairs (grain-grain and grain-rod) at the last evaluation.
  [[nodiscard]] std::size_t contact_count() const;

  /// Zero the velocities and spins of all grains (quench during preparation).
  void quench();
  /// Recompute forces without advancing (history untouched), e.g. after editing the state.
  void refresh_forces() {
    require_settled("refresh_forces");
    evaluate_outside_step();
  }
  /// Continue from a saved state: build the pair list (no re-sorting) with the saved history,
  /// keep the saved forces, and restore the rod force and the rebuild counter.
  void restore_contacts(std::span<const SavedHistory> history, const Vec3& kinematic_force, std::uint64_t rebuilds);
  /// Continue exactly from a saved state: the pair list as it was (pairs, order, history, last
  /// forces, positions at its build, the skin it was built with), so the run goes on with the
  /// same bits, rebuilding on the same steps, as if it had never been interrupted.
  void restore_contacts_exact(PairList pairs, std::vector<Vec3> x_at_build, double list_skin,
                              const Vec3& kinematic_force, std::uint64_t rebuilds);
  /// The walls' forces of the last evaluation, as a state file saved them with the pairs'
  /// results (after restore_contacts_exact): the stresses of the restored state then include
  /// the wall contacts, as those of the run that saved it did.
  void restore_wall_forces(std::vector<Vec3> side, std::vector<Vec3> floor);
  /// Rebuild the pair list now (history carried by ids).
  void force_rebuild() {
    require_settled("force_rebuild");
    rebuild_neighbors();
  }
  /// Reorder the particles (new index k = old perm[k]) and rebuild; history carried by ids.
  void reorder(const std::vector<std::uint32_t>& perm);
  /// Delete the particles whose index satisfies `drop` (e.g. trimming the bed surface); the
  /// remaining contacts keep their history. Forces are recomputed without a history update.
  template <class Pred>
  void remove_particles(Pred drop) {
    std::vector<std::uint32_t> keep;
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (!drop(i)) keep.push_back(static_cast<std::uint32_t>(i));
    reorder(keep);
    evaluate_outside_step();
  }

 private:
  void place_kinematic();
  /// One wall's history by particle: `pending` where it is set, else the candidates' scattered.
  [[nodiscard]] std::vector<Vec3> wall_shear_by_particle(const std::vector<std::uint32_t>& candidates,
                                                         const std::vector<Vec3>& by_candidate,
                                                         const std::vector<Vec3>& pending) const;
  void rebuild_neighbors();
  void apply_permutation(const std::vector<std::uint32_t>& perm);
  /// The first half of a step, done by compute_forces in the same parallel region as the force
  /// evaluation: each thread's half-kick and drift of its own particles (and the rod's
  /// placement) need no barrier before the packing of the same particles, so a step without a
  /// rebuild pays one region start and its barriers once.
  struct Drift {
    Vec3 rod_offset, rod_velocity;  ///< where the rod is at the new step, and its velocity
  };
  /// A step's force evaluation, besides the forces (compute_forces).
  struct StepEvaluation {
    /// With it, first the half-kick and drift in the same region; compute_forces returns false,
    /// without evaluating, if some particle then moved beyond half the skin (the caller rebuilds
    /// and evaluates again).
    const Drift* drift = nullptr;
    PairResults results = PairResults::store;
    /// (No drift) the rows already hold this step's drifted grains and placed rod, left by the
    /// last step (ahead_).
    bool rows_ready = false;
    /// The finishing pass also half-kicks and drifts the grains into the next step and places
    /// the rod there (ahead_ after it).
    bool carry = false;
  };
  /// The forces of the current state in a step: the history accumulated and projected, and the
  /// second half-kick done in the finishing pass.
  bool compute_forces(const StepEvaluation& e) { return compute_forces(Phase::step, e); }
  /// The forces of the current state outside a step (setup, a refresh after an edit): the
  /// history neither accumulated nor projected (LAMMPS setup), no kick, every grain checked
  /// against the walls.
  void evaluate_outside_step() { compute_forces(Phase::outside_step, StepEvaluation{}); }
  enum class Phase { outside_step, step };
  /// The fused kernel of the step (one parallel region: kick-drift, pairs and walls in chunks,
  /// the finishing pass; bench/ENGINE.md). Its scalar oracle is the whole step written plainly,
  /// ReferenceStepper (tests/unit/test_reference_stepper.cpp).
  bool compute_forces(Phase phase, const StepEvaluation& e);
  /// The rod's total force from its spheres' forces, in fixed blocks (kinematic_force_).
  void sum_kinematic_force();
  /// The kick-drift pass's inputs for the current state.
  [[nodiscard]] DriftPass drift_pass(const Drift& drift);
  /// With ahead_, at the new step: the rod's rows placed anew if its motion changed since the
  /// last step placed it (carried_rod_); returns the largest squared displacement since the
  /// list's build over the grains and the rod spheres.
  double place_rod_after_carry();
  /// Thread `thread`'s maxima of what its passes drifted ahead (thread_moved_ahead_).
  void add_moved_ahead(std::size_t thread, const Moved& moved);
  /// With ahead_: x, v and omega from the rows into the store, which the next evaluation then
  /// reads as after a kick-drift pass (a rebuild, a step that stores).
  void settle_rows();
  /// x, v and omega of particles [begin, end) from the rows into the store.
  void rows_to_store(std::size_t begin, std::size_t end);
  void require_settled(const char* reader) const;
  /// The first half of a step for particles [lo, hi): half-kick and drift of the grains, the
  /// rod at its new position, and their rows for the pair pass. Returns the largest squared
  /// displacement since the list's build (0 if the list has no positions). Not inlined, so that
  /// a profile tells it from the per-particle pass of the same region.
  [[gnu::noinline]] double drift_range(const Drift& drift, std::size_t lo, std::size_t hi);
  /// The particles' arrays as the per-particle passes (particle_passes.hpp) take them.
  ParticleArrays particle_arrays();
  /// Per-pair constants and wall candidates for the current pair list (see derived_).
  void derive_from_list();
  /// The half-kick factors of every particle for the current time step (see kick_).
  void derive_kick_factors();
  /// Particle ranges of equal estimated work, one per thread of the next parallel region.
  void plan_thread_ranges();
  /// Shift the threads' shares of the work towards their measured speeds.
  void rebalance_threads();
  /// Thread t's range in a team of nt: the planned one, or an even split if the team differs.
  [[nodiscard]] std::pair<std::size_t, std::size_t> thread_particles(std::size_t t, std::size_t nt) const;

  SimulationConfig cfg_;
  ParticleStore p_;
  NeighborList nl_;
  std::vector<Vec3> x_ref_;
  /// The wall history: each wall candidate's, in the candidates' order (Derived::side_candidates,
  /// floor_candidates), which the wall pass reads in sequence (kept per particle, each was a miss
  /// from memory in a large bed: half of the wall pass at 394,100 particles).
  std::vector<Vec3> wall_shear_cand_side_, wall_shear_cand_floor_;
  /// Per particle, only between a restored state or a reordering and the next derive_from_list,
  /// whose new candidates take the histories up; empty otherwise.
  std::vector<Vec3> pending_side_, pending_floor_;
  std::vector<Vec3> wall_force_side_, wall_force_floor_;
  /// Force and n x F_t of each wall candidate (Derived::side_candidates, floor_candidates) in the
  /// step being evaluated, in candidate order: the per-particle pass reads them in its order,
  /// where the per-particle arrays cost a cache miss each.
  std::vector<Vec3> wall_cf_side_, wall_ncf_side_, wall_cf_floor_, wall_ncf_floor_;
  /// Derived from the pair list at its build, valid until the next one: m_eff of each
  /// pair (constant while the list lasts), and which grains can reach a wall before the next
  /// rebuild (no particle moves more than skin/2 until then). A grain far from both walls skips
  /// the wall contacts, most of the per-particle work.
  struct Derived {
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
  } derived_;
  /// dt/2m and dt/2I of each particle, the factors of both half-kicks, derived once per time step
  /// and particle set: the four divisions of a particle's two half-kicks were a few per cent of a
  /// step. The same quotients as dividing in place, so the same bits.
  struct KickFactors {
    double dt = 0.0;
    std::uint64_t edits = ~std::uint64_t{0};
    std::vector<double> v, omega;
  } kick_;
  std::uint64_t particle_edits_ = 0;  ///< write accesses to the particles and reorderings
  /// Positions, radii, velocities and spins in the layout of the pair pass.
  PackedParticles packed_;
  /// Each particle's pair sums, formed by the pair pass for the particles above the threads'
  /// halos (PairPass::sums), zero outside a force evaluation.
  std::vector<PairSums> pair_sums_;
  bool pair_results_stale_ = false;  ///< the last evaluation skipped the pairs' results
  /// The last step left its grains half-kicked and drifted into the next step, in packed_ only
  /// (FinishPass::ahead): the store's grains are stale (their x, v, omega, F and T), the rod's
  /// F and T current, its placement to come. Only in beds whose pair pass forms the sums.
  bool ahead_ = false;
  /// As thread_moved_, for what was drifted ahead: per thread the grains' and the rod's maxima.
  std::vector<double> thread_moved_ahead_;
  Drift carried_rod_;                 ///< where the step that left the grains ahead placed the rod
  std::vector<double> thread_moved_;  ///< per thread (a cache line apart): largest squared drift since the build
  std::vector<double> thread_busy_;   ///< seconds each thread worked in force passes since the last rebalance
  std::vector<double> thread_share_;  ///< each thread's share of the estimated work (sums to 1)
  SpinBarrier barrier_;               ///< the barriers inside the force evaluation's region
  KinematicMotion motion_;
  Vec3 kinematic_force_{};
  std::uint64_t step_ = 0;
};

}  // namespace rodpull
