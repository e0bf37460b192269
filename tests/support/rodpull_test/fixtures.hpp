#pragma once
// Shared set-ups for the physics tests: the paper's law in SI and small hand-built systems.
#include <cmath>
#include <numbers>

#include "rodpull/core/constants.hpp"
#include "rodpull/core/rng.hpp"
#include "rodpull/engine/simulation.hpp"
#include "rodpull_test/measured.hpp"

namespace rodpull::test {

inline ContactParams paper_law() {
  return {paper::k_n(), paper::k_t(), paper::gamma(), paper::gamma(), paper::mu_contact};
}

inline double sphere_mass(double radius, double rho = paper::density_kg_m3) {
  return rho * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

/// No walls, no gravity: only what a test adds.
inline SimulationConfig bare_config(double dt = paper::time_step()) {
  SimulationConfig c;
  c.contact = paper_law();
  c.container.radius = 0.0;
  c.container.has_floor = false;
  c.container.wall = paper_law();
  c.container.wall.mu = paper::mu_wall;
  c.gravity = {};
  c.dt = dt;
  c.skin = 0.1e-3;
  return c;
}

/// A cube of n_side^3 polydisperse grains thrown at their common centre with random spins:
/// within a few thousand steps it holds many oblique, sliding contacts.
inline Simulation colliding_cluster(int n_side, double skin = 0.1e-3, bool sort = true) {
  SimulationConfig cfg = bare_config();
  cfg.skin = skin;
  cfg.sort_on_rebuild = sort;
  ParticleStore p;
  Rng rng(7);
  const double a = 1.7e-3;
  ParticleId id = 0;
  for (int i = 0; i < n_side; ++i)
    for (int j = 0; j < n_side; ++j)
      for (int k = 0; k < n_side; ++k) {
        const Vec3 x{i * a, j * a, k * a};
        const std::size_t q = p.add(id++, Species::grain, 0.8e-3 * rng.uniform(0.9, 1.1), paper::density_kg_m3, x);
        // Converging velocities plus noise, so that many oblique, sliding contacts form.
        const Vec3 c{0.5 * (n_side - 1) * a, 0.5 * (n_side - 1) * a, 0.5 * (n_side - 1) * a};
        p.v[q] =
            -0.3 / a * (x - c) + Vec3{rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)};
        p.omega[q] = {rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)};
      }
  Simulation sim(cfg, std::move(p));
  sim.setup();
  return sim;
}

}  // namespace rodpull::test
