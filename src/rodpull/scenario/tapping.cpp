#include "rodpull/scenario/tapping.hpp"

namespace rodpull::scenario {

void tap(Simulation& sim, double v0) {
  ParticleStore& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.kinematic[i]) p.v[i].z += v0;
}

void tap_bed(Simulation& sim, const TapProtocol& p, const std::function<void(std::uint64_t)>& progress) {
  sim.config().drag = 0.0;
  for (std::uint64_t k = 0; k < p.taps; ++k) {
    tap(sim, p.v0);
    sim.run(p.period_steps);
    // The next tap starts from rest: without the quench a frictionless bed still rattles after
    // landing and the pulse would meet it at a random phase.
    sim.quench();
    if (progress) progress(k + 1);
  }
}

}  // namespace rodpull::scenario
