#include "rodpull/scenario/withdraw.hpp"

#include <cmath>

namespace rodpull::scenario {

double withdrawal_force(const Simulation& sim) { return -sim.kinematic_force().z; }

Withdrawal::Withdrawal(const Scenario& s, Simulation& sim, WithdrawalProgress progress)
    : scenario_(s), sim_(sim), prog_(progress) {
  // The scenario counts the vibration's steps from the start of the phase, the engine from 0.
  Vibration shaking = s.vibration;
  shaking.first_step += prog_.start_step;
  shaking.end_step += prog_.start_step;
  sim_.config().container.vibration = shaking;
  // The gas flows from the first step of the phase: a bed that comes straight from its
  // preparation (without gas) gets its forces anew, as one restored for the withdrawal has them.
  const bool refresh = s.gas.enabled() && !(sim_.config().gas == s.gas);
  sim_.config().gas = s.gas;
  if (refresh) sim_.refresh_forces();
}

Sample Withdrawal::sample() const {
  Sample out;
  out.step = sim_.step_count();
  out.time = static_cast<double>(prog_.done) * sim_.config().dt;
  out.displacement = sim_.kinematic_offset().z;
  out.depth = scenario_.depth - out.displacement;
  out.force = withdrawal_force(sim_);
  out.force_x = sim_.kinematic_force().x;
  out.force_y = sim_.kinematic_force().y;
  out.rod = measure::rod_load(sim_);
  out.kinetic_energy = sim_.kinetic_energy_translational() + sim_.kinetic_energy_rotational();
  const Container& box = sim_.config().container;
  const ContainerPose pose = sim_.container_pose();
  out.container_displacement = box.displacement(pose);
  out.container_phase = Container::phase_in_period(pose);
  if (scenario_.force_control) {
    const double t_pull =
        static_cast<double>(prog_.done > scenario_.rest_steps ? prog_.done - scenario_.rest_steps : 0) *
        sim_.config().dt;
    out.commanded_force = scenario_.force_rate * t_pull;
  }
  return out;
}

void Withdrawal::step(PairResults results) {
  const double dt = sim_.config().dt;
  double target = 0.0;
  if (prog_.done >= scenario_.rest_steps) {
    if (scenario_.force_control) {
      const double t_pull = static_cast<double>(prog_.done - scenario_.rest_steps) * dt;
      // Creep meter: advance only while the grains hold the rod back less than R t.
      target = withdrawal_force(sim_) < scenario_.force_rate * t_pull ? scenario_.pull_speed : 0.0;
    } else {
      target = scenario_.pull_speed;
    }
  }
  if (sim_.kinematic_motion().velocity.z != target) sim_.set_kinematic_velocity({0.0, 0.0, target});
  sim_.step(results);
  ++prog_.done;
}

}  // namespace rodpull::scenario
