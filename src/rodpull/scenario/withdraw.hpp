#pragma once
/// \file Withdrawal of the rod: constant speed, or force control like the experiment's creep
/// meter (paper §2.1): the commanded force ramps as R t and the rod advances, at most at
/// v_max, only while the measured withdrawal force is below it.
#include <cstdint>
#include <functional>

#include "rodpull/engine/simulation.hpp"
#include "rodpull/measure/rod_load.hpp"
#include "rodpull/scenario/scenario.hpp"

namespace rodpull::scenario {

/// One row of timeseries.csv.
struct Sample {
  std::uint64_t step = 0;
  double time = 0.0;                    ///< since the start of the withdrawal phase [s]
  double displacement = 0.0;            ///< rod displacement delta z [m]
  double depth = 0.0;                   ///< buried depth h = h0 - delta z [m]
  double force = 0.0;                   ///< withdrawal force: -F_z of the grains on the rod [N]
  double kinetic_energy = 0.0;          ///< grains, translational + rotational [J]
  double commanded_force = 0.0;         ///< force mode: R t [N]; speed mode: 0
  double force_x = 0.0, force_y = 0.0;  ///< lateral force of the grains on the rod [N]
  measure::RodLoad rod;                 ///< the grain-rod contacts: their number, normal load, ...
  double container_displacement = 0.0;  ///< of the vibrated container from home, along its axis [m]
  double container_phase = 0.0;         ///< 2 pi f t of its vibration, modulo 2 pi; 0 at rest [rad]
};

/// Withdrawal force on the kinematic particles: minus the z force of the grains [N].
double withdrawal_force(const Simulation& sim);

/// Progress of the withdrawal; everything needed to continue it after a checkpoint.
struct WithdrawalProgress {
  std::uint64_t start_step = 0;  ///< step count when the withdrawal phase began
  std::uint64_t done = 0;        ///< steps of the phase done
};

class Withdrawal {
 public:
  Withdrawal(const Scenario& s, Simulation& sim, WithdrawalProgress progress);

  [[nodiscard]] Sample sample() const;
  [[nodiscard]] const WithdrawalProgress& progress() const { return prog_; }
  [[nodiscard]] bool finished() const { return prog_.done >= scenario_.withdrawal_steps; }
  /// Advance one step of the protocol. PairResults::skip where nothing reads the pairs' forces
  /// before the next step (Simulation::step).
  void step(PairResults results = PairResults::store);

 private:
  const Scenario& scenario_;
  Simulation& sim_;
  WithdrawalProgress prog_;
};

}  // namespace rodpull::scenario
