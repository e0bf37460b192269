#pragma once
// Head-on collisions measured the way the reference table was computed (physics.md §8): restitution
// from the normal velocities before and after, contact time from first touch until the overlap
// returns to zero, and the largest overlap. Touch and release instants are interpolated on the
// free flight before and after, which is exact for uniform motion.
#include <algorithm>
#include <functional>

#include "rodpull/engine/simulation.hpp"

namespace rodpull::test {

struct CollisionResult {
  double restitution = 0.0;
  double contact_time = 0.0;
  double max_overlap = 0.0;
};

/// `overlap(sim)` and `normal_speed(sim)` (approach positive) define the collision; the
/// simulation must start just before contact with the approach speed `v_in`.
inline CollisionResult measure_collision(Simulation& sim, double v_in,
                                         const std::function<double(const Simulation&)>& overlap,
                                         const std::function<double(const Simulation&)>& normal_speed,
                                         std::uint64_t max_steps = 10'000'000) {
  CollisionResult out;
  const double dt = sim.config().dt;
  sim.setup();
  double prev = overlap(sim);
  double t_start = -1.0;
  for (std::uint64_t s = 0; s < max_steps; ++s) {
    sim.step();
    const double ov = overlap(sim);
    out.max_overlap = std::max(out.max_overlap, ov);
    if (t_start < 0.0 && ov > 0.0) t_start = sim.time() - dt + (-prev) / v_in;
    if (t_start >= 0.0 && ov <= 0.0) {
      const double v_out = -normal_speed(sim);
      out.restitution = v_out / v_in;
      const double t_end = sim.time() - (-ov) / v_out;
      out.contact_time = t_end - t_start;
      return out;
    }
    prev = ov;
  }
  return out;
}

}  // namespace rodpull::test
