#include "rodpull/engine/settling_bed.hpp"

#include "rodpull/core/constants.hpp"
#include "rodpull/geometry/lattice_fill.hpp"

namespace rodpull {

Simulation make_settling_bed(const SettlingBedSpec& s) {
  SimulationConfig cfg;
  cfg.contact = {paper::k_n(), paper::k_t(), paper::gamma(), paper::gamma(), paper::mu_contact};
  cfg.container.radius = 0.5 * s.container_diameter;
  cfg.container.wall = cfg.contact;
  cfg.container.wall.mu = paper::mu_wall;
  cfg.gravity = {0.0, 0.0, -paper::gravity_m_s2};
  cfg.dt = paper::time_step();
  cfg.skin = s.skin;

  RodSpec rod;
  rod.bottom_z = s.rod_bottom;
  rod.length = s.rod_length;
  ParticleStore p;
  ParticleId next = 0;
  for (const Vec3& c : rod_sphere_centres(rod))
    p.add(next++, Species::rod, 0.5 * rod.sphere_diameter, paper::density_kg_m3, c, true);

  LatticeFill fill;
  fill.container_radius = cfg.container.radius;
  fill.exclusion_radius = 0.5 * rod.effective_diameter() + 0.55 * s.grain_diameter;
  fill.mean_diameter = s.grain_diameter;
  fill.count = s.grains;
  fill.speed = s.initial_speed;
  fill.spacing_factor = s.lattice_spacing;
  fill.seed = s.seed;
  for (const PlacedGrain& g : lattice_fill(fill)) {
    const std::size_t i = p.add(next++, Species::grain, 0.5 * g.diameter, paper::density_kg_m3, g.x);
    p.v[i] = g.v;
  }
  return Simulation(cfg, std::move(p));
}

}  // namespace rodpull
