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

#include "rodpull/core/particles.hpp"
#include "rodpull/engine/fused_forces.hpp"
#include "rodpull/engine/simulation_config.hpp"
#include "rodpull/geometry/container.hpp"
#include "rodpull/neighbor/pair_list.hpp"

namespace rodpull {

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
  /// from the one wall history, which the wall candidates keep in their order (FusedForces):
  /// every other grain's is zero (it cannot touch the wall before the next rebuild).
  [[nodiscard]] std::vector<Vec3> wall_shear_side() const { return forces_.wall_shear_side(p_.size()); }
  [[nodiscard]] std::vector<Vec3> wall_shear_floor() const { return forces_.wall_shear_floor(p_.size()); }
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
  void rebuild_neighbors();
  void apply_permutation(const std::vector<std::uint32_t>& perm);
  /// The state as the force evaluation takes it.
  [[nodiscard]] EngineState state() {
    return {cfg_, p_, nl_, x_ref_, wall_force_side_, wall_force_floor_, particle_edits_};
  }
  /// Where the rod is at step `step` with the present motion.
  [[nodiscard]] RodPlacement rod_at(std::uint64_t step) const { return {kinematic_offset_at(step), motion_.velocity}; }
  /// Where a step's evaluation finds the grains' state of this step.
  enum class StepStart {
    kick_and_drift,  ///< in the store at the last step: the first half-kick and drift come first, in the region
    rows_ready,      ///< in the rows, left there by the last step (ahead_)
    store_ready,     ///< in the store, already kicked and drifted (after a rebuild)
  };
  /// The forces of the current state in a step: the history accumulated and projected, and the
  /// second half-kick done in the finishing pass. A step whose results nobody reads
  /// (PairResults::skip) leaves its grains in the next step (ahead_). With
  /// StepStart::kick_and_drift, false, without evaluating, if some particle moved beyond half
  /// the skin (the caller rebuilds and evaluates again).
  bool evaluate_in_step(StepStart start, PairResults results);
  /// The forces of the current state outside a step (setup, a refresh after an edit): the
  /// history neither accumulated nor projected (LAMMPS setup), no kick, every grain checked
  /// against the walls.
  void evaluate_outside_step();
  /// What an evaluation leaves besides the forces: which results are current, whether the
  /// grains are ahead, the rod's total force.
  void after_evaluation(const FusedForces::Outcome& outcome, PairResults results);
  /// With ahead_: x, v and omega from the rows into the store, which the next evaluation then
  /// reads as after a kick-drift pass (a rebuild, a step that stores).
  void settle_rows();
  /// The rod's total force from its spheres' forces, in fixed blocks (kinematic_force_).
  void sum_kinematic_force();
  void require_settled(const char* reader) const;

  SimulationConfig cfg_;
  ParticleStore p_;
  NeighborList nl_;
  std::vector<Vec3> x_ref_;
  std::vector<Vec3> wall_force_side_, wall_force_floor_;
  std::uint64_t particle_edits_ = 0;  ///< write accesses to the particles and reorderings
  /// The execution of the force evaluations: rows, sums, threads, wall candidates and history.
  FusedForces forces_;
  bool pair_results_stale_ = false;  ///< the last evaluation skipped the pairs' results
  /// The last step left its grains half-kicked and drifted into the next step, in the rows of
  /// forces_ only (FinishPass::ahead): the store's grains are stale (their x, v, omega, F and T),
  /// the rod's F and T current, its placement to come. Only in beds whose pair pass forms the sums.
  bool ahead_ = false;
  KinematicMotion motion_;
  Vec3 kinematic_force_{};
  std::uint64_t step_ = 0;
};

}  // namespace rodpull
