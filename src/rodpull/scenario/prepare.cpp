#include "rodpull/scenario/prepare.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

#include "rodpull/core/stop.hpp"
#include "rodpull/geometry/lattice_fill.hpp"
#include "rodpull/scenario/tapping.hpp"

namespace rodpull::scenario {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

double grain_mass(const Simulation& sim) {
  const auto& p = sim.particles();
  double m = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.kinematic[i]) m += p.mass[i];
  return m;
}

Simulation initial_state(const Scenario& s, PreparationReport* report) {
  const Values& v = s.values;
  ParticleStore p;
  ParticleId next = 0;
  for (const Vec3& c : rod_sphere_centres(s.rod))
    p.add(next++, Species::rod, 0.5 * s.rod.sphere_diameter, s.density, c, true);
  report->rod_spheres = p.size();

  // Enough grains for the fill height at the estimated packing, plus the overfill that the trim
  // removes, so the surface is flat and at the fill height.
  const double w = s.polydispersity;
  const double mean_d3 = s.distribution == SizeDistribution::uniform ? (1.0 + w * w) : (1.0 + 3.0 * w * w);
  const double v_grain = std::numbers::pi / 6.0 * mean_d3 * std::pow(s.grain_diameter, 3);
  const double D = s.rod.effective_diameter();
  const double bed_volume = std::numbers::pi * (s.container_radius * s.container_radius - 0.25 * D * D) * s.fill_height;
  LatticeFill fill;
  fill.container_radius = s.container_radius;
  fill.exclusion_radius = 0.5 * D + 0.5 * max_diameter(s.grain_diameter, w, s.distribution) + 0.05 * s.grain_diameter;
  fill.mean_diameter = s.grain_diameter;
  fill.polydispersity = w;
  fill.distribution = s.distribution;
  fill.speed = 0.3 * std::sqrt(s.gravity * s.grain_diameter);
  fill.count = static_cast<std::size_t>(
      std::ceil(v.real("preparation.overfill") * v.real("preparation.phi_estimate") * bed_volume / v_grain));
  fill.seed = static_cast<std::uint64_t>(v.integer("simulation.seed"));
  for (const PlacedGrain& g : lattice_fill(fill)) {
    const std::size_t i = p.add(next++, Species::grain, 0.5 * g.diameter, s.density, g.x);
    p.v[i] = g.v;
  }
  report->grains_created = fill.count;

  SimulationConfig cfg = withdrawal_config(s);
  cfg.gas = {};  // the gas flows only during the withdrawal
  return Simulation(cfg, std::move(p));
}

Simulation deposit_bed(const Scenario& s, PreparationReport* report, const PreparationProgress& progress) {
  const Values& v = s.values;
  Simulation sim = initial_state(s, report);
  const double g = s.gravity;
  const double energy_unit = grain_mass(sim) * g * s.grain_diameter;  // M g Dg
  const std::uint64_t check = 1000;

  // 1. Sedimentation: viscous drag F = -m v g / v_t limits the speed to v_t, so grains rain
  // gently onto the pile (a free-fall collapse locks stresses in around the rod).
  SimulationConfig& cfg = sim.config();
  cfg.dt = s.dt * v.real("preparation.time_step_factor");
  cfg.skin = v.real("preparation.skin_m");
  cfg.contact.mu = v.real("preparation.mu_prep");
  const double vt = v.real("preparation.terminal_velocity_m_s");
  cfg.drag = vt > 0.0 ? g / vt : 0.0;
  // An upward gas below U_mf lightens the grains while the pile builds up; contacts then lock in
  // at a lower confining stress, so the bed stays looser than friction alone leaves it.
  if (const double over_umf = v.real("preparation.gas_velocity_over_umf"); over_umf > 0.0) {
    cfg.gas = s.gas;
    cfg.gas.superficial_velocity = over_umf * s.gas_umf;
  }
  sim.setup();
  const auto max_sed = static_cast<std::uint64_t>(v.integer("preparation.max_sediment_steps"));
  const double ke_sed = v.real("preparation.ke_sediment");
  const auto t0 = std::chrono::steady_clock::now();
  while (report->sediment_steps < max_sed) {
    sim.run(check);
    throw_if_stopped("preparation (sedimentation)");
    report->sediment_steps += check;
    if (progress) progress("sediment", report->sediment_steps, sim);
    const double ke = sim.kinetic_energy_translational() + sim.kinetic_energy_rotational();
    if (ke / energy_unit < ke_sed) break;
  }
  report->sediment_s += seconds_since(t0);
  cfg.gas = {};  // off once the bed is deposited: taps and relaxation act on its full weight
  return sim;
}

void tap_deposited_bed(const Scenario& s, Simulation& sim, std::uint64_t taps, PreparationReport* report,
                       const PreparationProgress& progress) {
  if (taps == 0) return;
  const Values& v = s.values;
  TapProtocol tp;
  tp.taps = taps;
  tp.v0 = v.real("preparation.tap_amplitude") * std::sqrt(s.gravity * s.grain_diameter);
  tp.period_steps = static_cast<std::uint64_t>(std::llround(v.real("preparation.tap_period_s") / sim.config().dt));
  sim.config().contact.mu = v.real("preparation.tap_mu");
  const auto t0 = std::chrono::steady_clock::now();
  tap_bed(sim, tp, [&](std::uint64_t) {
    throw_if_stopped("preparation (taps)");
    report->taps += 1;
    report->tap_steps += tp.period_steps;
    if (progress) progress("tap", report->tap_steps, sim);
  });
  report->tap_s += seconds_since(t0);
}

void trim_bed(const Scenario& s, Simulation& sim) {
  const double h = s.fill_height;
  sim.remove_particles([&](std::size_t i) { return !sim.particles().kinematic[i] && sim.particles().x[i].z > h; });
}

Simulation prepare_bed(const Scenario& s, PreparationReport* report, const PreparationProgress& progress) {
  Simulation sim = deposit_bed(s, report, progress);
  // 1b. Tapping (physics.md §4.1) compacts the poured bed beyond what the deposition friction gives;
  // before the trim, so the loose layer at a tapped surface goes with the overfill.
  tap_deposited_bed(s, sim, static_cast<std::uint64_t>(s.values.integer("preparation.taps")), report, progress);
  // 2. Trim to a flat free surface at the fill height.
  trim_bed(s, sim);
  relax_bed(s, sim, report, progress);
  return sim;
}

void relax_bed(const Scenario& s, Simulation& sim, PreparationReport* report, const PreparationProgress& progress) {
  const Values& v = s.values;
  const double g = s.gravity;
  const std::uint64_t check = 1000;
  SimulationConfig& cfg = sim.config();
  cfg.dt = s.dt * v.real("preparation.time_step_factor");
  cfg.skin = v.real("preparation.skin_m");
  // 3. Restore mu, relax in blocks; quench between blocks until the translational KE is tiny.
  cfg.contact.mu = s.contact.mu;
  cfg.drag = 0.0;
  const auto block = static_cast<std::uint64_t>(v.integer("preparation.relax_block_steps"));
  const auto max_blocks = static_cast<std::uint64_t>(v.integer("preparation.max_relax_blocks"));
  const double ke_ok = v.real("preparation.ke_settled");
  const double relax_unit = grain_mass(sim) * g * s.grain_diameter;
  auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t b = 0; b < max_blocks; ++b) {
    for (std::uint64_t done = 0; done < block;) {
      const std::uint64_t n = std::min<std::uint64_t>(check, block - done);
      sim.run(n);
      throw_if_stopped("preparation (relaxation)");
      done += n;
    }
    report->relax_blocks += 1;
    report->relax_steps += block;
    if (progress) progress("relax", report->relax_steps, sim);
    if (sim.kinetic_energy_translational() / relax_unit < ke_ok) {
      report->settled = true;
      break;
    }
    sim.quench();
  }

  report->relax_s += seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  // 4. Final relaxation at the withdrawal time step, without quenching.
  cfg.dt = s.dt;
  cfg.skin = s.skin;
  const auto final_steps = static_cast<std::uint64_t>(v.integer("preparation.final_steps"));
  for (std::uint64_t done = 0; done < final_steps;) {
    const std::uint64_t n = std::min<std::uint64_t>(check * 10, final_steps - done);
    sim.run(n);
    throw_if_stopped("preparation (final steps)");
    done += n;
    if (progress) progress("final", done, sim);
  }
  report->final_steps = final_steps;
  report->final_s += seconds_since(t0);
  report->grains_kept = sim.particles().size() - report->rod_spheres;
  report->ke_translational_final = sim.kinetic_energy_translational() / relax_unit;
}

}  // namespace rodpull::scenario
