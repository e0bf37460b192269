#include "rodpull/scenario/scenario.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"

namespace rodpull::scenario {

double hertz_contact_time(double k_n, double r_eff, double m_eff, double v) {
  const double dmax = std::pow(5.0 * m_eff * v * v / (4.0 * k_n * std::sqrt(r_eff)), 0.4);
  return 2.94328 * dmax / v;
}

double shortest_contact_time(const Scenario& s, double v) {
  const double dmin =
      max_diameter(s.grain_diameter, s.polydispersity, s.distribution) > 0
          ? s.grain_diameter *
                (1.0 - (s.distribution == SizeDistribution::uniform ? s.polydispersity : 3.0 * s.polydispersity))
          : s.grain_diameter;
  const double r = 0.5 * std::max(dmin, 1e-12);
  const double m = s.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  double tc = hertz_contact_time(s.contact.k_n, 0.5 * r, 0.5 * m, v);
  const double rr = 0.5 * s.rod.sphere_diameter;
  const double mr = s.density * 4.0 / 3.0 * std::numbers::pi * rr * rr * rr;
  const double m_rod = s.mass_rule == KinematicMass::own ? m * mr / (m + mr) : m;
  tc = std::min(tc, hertz_contact_time(s.contact.k_n, r * rr / (r + rr), m_rod, v));
  return tc;
}

namespace {

[[noreturn]] void refuse(const std::string& source, const std::string& msg) {
  throw InputError(fmt::format("{}: {}", source, msg));
}

/// The contact laws, and the target's range.
void read_material(Scenario& s, const Values& v) {
  s.density = v.real("material.density_kg_m3");
  s.gravity = v.real("material.gravity_m_s2");
  s.contact = {v.real("material.kn_pa"), v.real("material.kt_pa"), v.real("material.gamma_n"),
               v.flag("material.dampflag") ? v.real("material.gamma_t") : 0.0, v.real("material.mu")};
  s.wall = s.contact;
  s.wall.mu = v.real("material.mu_wall");
  if (s.contact.k_t <= 0.0 && (s.contact.mu > 0.0 || v.real("preparation.mu_prep") > 0.0))
    refuse(s.source, fmt::format("key 'material.kt_pa' = {}: must be > 0 when friction is on (the Coulomb rescaling "
                                 "divides by Kt); allowed: (0, 1e13] Pa",
                                 s.contact.k_t));
  const double target = v.real("preparation.target_phi_core");
  if (target != 0.0 && (target < kTargetPhiMin || target > kTargetPhiMax))
    refuse(s.source,
           fmt::format("key 'preparation.target_phi_core' = {}: outside what the preparation protocol reaches "
                       "(on the calibration beds the deposition friction preparation.mu_prep in [0.05, 1] gives "
                       "phi_core from 0.573 to 0.618, and up to {} taps after it reach 0.64 in beds 15 Dg wide); "
                       "allowed: 0 (no target) or [{}, {}]",
                       target, kTapsMax, kTargetPhiMin, kTargetPhiMax));
}

/// The grains, the container and the rod.
void read_geometry(Scenario& s, const Values& v) {
  s.dt = v.real("simulation.time_step_s");
  s.skin = v.real("simulation.skin_m");
  s.grain_diameter = v.real("grains.diameter_m");
  s.polydispersity = v.real("grains.polydispersity");
  s.distribution = v.text("grains.distribution") == "gaussian" ? SizeDistribution::gaussian : SizeDistribution::uniform;
  if (s.distribution == SizeDistribution::gaussian && 3.0 * s.polydispersity >= 1.0)
    refuse(s.source, fmt::format("key 'grains.polydispersity' = {}: a Gaussian truncated at 3 sigma needs w < 1/3",
                                 s.polydispersity));
  s.container_radius = 0.5 * v.real("container.diameter_m");
  s.fill_height = v.real("container.fill_height_m");
  s.depth = v.real("rod.depth_m");
  s.mass_rule = v.text("rod.mass_rule") == "own_mass" ? KinematicMass::own : KinematicMass::infinite;

  s.rod.sphere_diameter = v.real("rod.sphere_diameter_m");
  s.rod.ring_diameter = v.real("rod.ring_diameter_m");
  s.rod.spheres_per_ring = static_cast<int>(v.integer("rod.spheres_per_ring"));
  s.rod.ring_spacing = v.real("rod.ring_spacing_m");
  s.rod.bottom_z = s.fill_height - s.depth;
  s.rod.length = s.depth + v.real("rod.above_m");
}

/// The rod must fit the container, leave the grains room and keep them out of its bore.
void check_rod(const Scenario& s) {
  const double D = s.rod.effective_diameter();
  const double dmax = max_diameter(s.grain_diameter, s.polydispersity, s.distribution);
  if (D >= 2.0 * s.container_radius)
    refuse(s.source,
           fmt::format("the rod (effective diameter rod.ring_diameter_m + rod.sphere_diameter_m = {:.6g} m) is "
                       "wider than the container (container.diameter_m = {:.6g} m)",
                       D, 2.0 * s.container_radius));
  if (0.5 * D + 2.0 * dmax > s.container_radius)
    refuse(s.source,
           fmt::format("no room for grains: container.diameter_m = {:.6g} m must exceed the rod diameter {:.6g} m "
                       "plus four largest grains (4 x {:.6g} m)",
                       2.0 * s.container_radius, D, dmax));
  if (s.depth >= s.fill_height)
    refuse(s.source,
           fmt::format("key 'rod.depth_m' = {:.6g}: the fill height container.fill_height_m = {:.6g} m is below "
                       "the rod depth; allowed: (0, {:.6g}) m",
                       s.depth, s.fill_height, s.fill_height));
  if (s.rod.sphere_diameter > s.rod.ring_diameter)
    refuse(s.source,
           fmt::format("key 'rod.sphere_diameter_m' = {:.6g}: larger than the ring diameter rod.ring_diameter_m = "
                       "{:.6g} m",
                       s.rod.sphere_diameter, s.rod.ring_diameter));
  // A grain must not slip through the rod wall or its open bottom (paper §2.2).
  const double gap = s.rod.ring_diameter * std::sin(std::numbers::pi / s.rod.spheres_per_ring) - s.rod.sphere_diameter;
  const double dmin =
      s.grain_diameter * (1.0 - (s.distribution == SizeDistribution::uniform ? 1.0 : 3.0) * s.polydispersity);
  if (gap >= dmin || s.rod.ring_spacing - s.rod.sphere_diameter >= dmin)
    refuse(s.source,
           fmt::format("grains (smallest {:.6g} m) fit through the gaps of the rod (rod.spheres_per_ring = {}, "
                       "rod.ring_spacing_m = {:.6g} m)",
                       dmin, s.rod.spheres_per_ring, s.rod.ring_spacing));
  if (s.rod.ring_diameter - s.rod.sphere_diameter >= dmin)
    refuse(s.source, fmt::format("grains (smallest {:.6g} m) fit into the bore of the rod (rod.ring_diameter_m - "
                                 "rod.sphere_diameter_m = {:.6g} m)",
                                 dmin, s.rod.ring_diameter - s.rod.sphere_diameter));
}

// The problem's size against the machine (issue 27, item 7): a 10 m x 100 m container asks for
// ~1e12 grains and died with std::bad_alloc after writing its directory. The estimate: the
// grains created (overfill x phi_estimate of the bed volume), ~2 KiB each at their peak (state,
// neighbour lists, the preparation's copies), against the physical memory.
void check_memory(const Scenario& s, const Values& v) {
  const double w = s.polydispersity;
  const double mean_d3 = s.distribution == SizeDistribution::uniform ? 1.0 + w * w : 1.0 + 3.0 * w * w;
  const double v_grain = std::numbers::pi / 6.0 * mean_d3 * std::pow(s.grain_diameter, 3);
  const double grains = v.real("preparation.overfill") * v.real("preparation.phi_estimate") * std::numbers::pi *
                        s.container_radius * s.container_radius * s.fill_height / v_grain;
  const double bytes = grains * 2048.0;
  const double ram = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  if (ram > 0 && bytes > 0.75 * ram && !v.flag("simulation.allow_exceeding_memory"))
    refuse(s.source,
           fmt::format("keys 'container.diameter_m' = {:.6g}, 'container.fill_height_m' = {:.6g}, "
                       "'grains.diameter_m' = {:.6g}: about {:.3g} grains, {:.3g} GiB, more than 3/4 of this machine's "
                       "{:.3g} GiB of memory; allowed: a bed of at most {:.3g} grains here (or set "
                       "simulation.allow_exceeding_memory = true)",
                       2.0 * s.container_radius, s.fill_height, s.grain_diameter, grains, bytes / (1 << 30),
                       ram / (1 << 30), 0.75 * ram / 2048.0));
}

/// The withdrawal's protocol, its length in steps, and enough samples for the steady-force rule.
void read_withdrawal(Scenario& s, const Values& v) {
  s.force_control = v.text("withdrawal.mode") == "force";
  s.pull_speed = v.real("withdrawal.speed_m_s");
  s.travel = v.real("withdrawal.travel_m");
  s.force_rate = v.real("withdrawal.force_rate_N_s");
  s.duration = v.real("withdrawal.duration_s");
  s.rest_steps = static_cast<std::uint64_t>(v.integer("withdrawal.rest_steps"));
  if (!s.force_control && s.travel > s.depth)
    refuse(s.source,
           fmt::format("key 'withdrawal.travel_m' = {:.6g}: more than the buried depth rod.depth_m = {:.6g} m",
                       s.travel, s.depth));
  const double pull_time = s.force_control ? s.duration : s.travel / s.pull_speed;
  const double steps = pull_time / s.dt;
  if (steps > 1e13)
    refuse(s.source, fmt::format("the withdrawal would take {:.3g} steps (withdrawal.* / simulation.time_step_s); "
                                 "at most 1e13",
                                 steps));
  s.withdrawal_steps = s.rest_steps + static_cast<std::uint64_t>(std::llround(std::max(steps, 1.0)));
  // The steady-force rule needs at least 2 samples in its last window (output.steady_window_fraction
  // of the record): refused here, before anything is written, not after the withdrawal.
  const auto every = static_cast<double>(v.integer("output.sample_every"));
  const double fraction = v.real("output.steady_window_fraction");
  const double samples = std::floor(static_cast<double>(s.withdrawal_steps) / every);
  const double needed = std::ceil(1.0 / std::max(fraction, 1e-12)) + 1.0;
  if (samples < needed) {
    const double min_time = needed * every * s.dt;
    refuse(
        s.source,
        s.force_control
            ? fmt::format("key 'withdrawal.duration_s' = {:.6g} gives {:.0f} timeseries samples (output.sample_every "
                          "= {:.0f} steps of {:.6g} s); allowed: at least {:.0f} samples, i.e. "
                          "withdrawal.duration_s >= {:.6g} s, or a smaller output.sample_every",
                          s.duration, samples, every, s.dt, needed, min_time)
            : fmt::format("key 'withdrawal.travel_m' = {:.6g} gives {:.0f} timeseries samples (output.sample_every = "
                          "{:.0f} steps of {:.6g} s at {:.6g} m/s); allowed: at least {:.0f} samples, i.e. "
                          "withdrawal.travel_m >= {:.6g} m, or a smaller output.sample_every",
                          s.travel, samples, every, s.dt, s.pull_speed, needed, min_time * s.pull_speed));
  }
}

/// The container's vibration: f and one of Gamma or A, its window in the withdrawal's steps.
void read_vibration(Scenario& s, const Values& v) {
  const double f = v.real("vibration.frequency_hz"), gamma = v.real("vibration.gamma");
  const double amplitude = v.real("vibration.amplitude_m");
  s.vibration_frequency = f;
  if (f == 0.0) {
    if (gamma > 0.0 || amplitude > 0.0)
      refuse(s.source, fmt::format("keys 'vibration.gamma' = {:.6g}, 'vibration.amplitude_m' = {:.6g}: a vibration "
                                   "needs 'vibration.frequency_hz' > 0 (it is 0); allowed: (0, 1e5] Hz",
                                   gamma, amplitude));
    return;
  }
  const double w = 2.0 * std::numbers::pi * f;
  const double steps_per_period = 1.0 / (f * s.dt);
  if (steps_per_period < kStepsPerPeriod)
    refuse(s.source, fmt::format("key 'vibration.frequency_hz' = {:.6g}: a period of {:.3g} time steps; allowed: "
                                 "(0, {:.6g}] Hz, at least {} steps a period",
                                 f, steps_per_period, 1.0 / (kStepsPerPeriod * s.dt), kStepsPerPeriod));
  double a = amplitude;
  if (gamma > 0.0 && amplitude > 0.0) {
    const double implied = gamma * s.gravity / (w * w);
    if (std::fabs(implied - amplitude) > 1e-6 * implied)
      refuse(s.source, fmt::format("keys 'vibration.gamma' = {:.6g} and 'vibration.amplitude_m' = {:.6g} disagree "
                                   "at f = {:.6g} Hz (Gamma {:.6g} is A = {:.6g} m); give one of them",
                                   gamma, amplitude, f, gamma, implied));
  } else if (gamma > 0.0) {
    a = gamma * s.gravity / (w * w);
  }
  s.vibration_gamma = a * w * w / s.gravity;
  if (a == 0.0) return;  // f with Gamma 0: the unshaken reference
  // The steady-force rule's last window must hold a whole period, or F_end is the mean of a
  // part of the oscillation and the window ends wherever that part lands.
  const double fraction = v.real("output.steady_window_fraction");
  const double window = fraction * static_cast<double>(s.withdrawal_steps) * s.dt;
  const double record_s = static_cast<double>(s.withdrawal_steps) * s.dt;
  if (window < 1.0 / f)
    refuse(s.source,
           fmt::format("key 'output.steady_window_fraction' = {:.6g}: its F_end window ({:.6g} s of the {:.6g} s "
                       "withdrawal) is shorter than one period of the vibration ({:.6g} s at vibration.frequency_hz "
                       "= {:.6g}); allowed: {}",
                       fraction, window, record_s, 1.0 / f, f,
                       record_s >= 1.0 / f ? fmt::format("[{:.6g}, 1]", (1.0 / f) / record_s)
                                           : fmt::format("none at this length: the withdrawal must last at least one "
                                                         "period ({:.6g} s) or vibration.frequency_hz be at least "
                                                         "{:.6g}",
                                                         1.0 / f, 1.0 / window)));
  const double start_s = v.real("vibration.start_s");
  const double rest_s = static_cast<double>(s.rest_steps) * s.dt;
  const double pull_s = static_cast<double>(s.withdrawal_steps - s.rest_steps) * s.dt;
  const long long first = static_cast<long long>(s.rest_steps) + std::llround(start_s / s.dt);
  if (first < 0 || first >= static_cast<long long>(s.withdrawal_steps))
    refuse(s.source,
           fmt::format("key 'vibration.start_s' = {:.6g}: outside the withdrawal phase (withdrawal.rest_steps "
                       "= {} give {:.6g} s at rest before the pull, which lasts {:.6g} s); allowed: [{:.6g}, "
                       "{:.6g}) s",
                       start_s, s.rest_steps, rest_s, pull_s, -rest_s, pull_s));
  s.vibration.amplitude = a;
  s.vibration.period = 1.0 / f;
  s.vibration.axis =
      v.text("vibration.direction") == "horizontal" ? VibrationAxis::horizontal : VibrationAxis::vertical;
  s.vibration.first_step = static_cast<std::uint64_t>(first);
  const double duration = v.real("vibration.duration_s");
  if (duration == 0.0) {
    s.vibration.end_step = s.withdrawal_steps + 1;
  } else {
    // Whole periods: the (1 - cos) motion is back at home, at rest, when it stops.
    const double periods = std::ceil(duration * f - 1e-9);
    s.vibration.end_step = s.vibration.first_step + static_cast<std::uint64_t>(std::llround(periods / (f * s.dt)));
  }
}

/// The gas's flow: U given, or as a multiple of the bed's U_mf.
void read_gas(Scenario& s, const Values& v) {
  GasFlow& g = s.gas;
  g.viscosity = v.real("gas.viscosity_pa_s");
  g.density = v.real("gas.density_kg_m3");
  g.porosity = v.real("gas.porosity");
  g.law = v.text("gas.drag_law") == "stokes" ? DragLaw::stokes : DragLaw::di_felice;
  s.gas_umf = fluidization_velocity(g, s.grain_diameter, s.density, s.gravity);
  s.gas_umf_ergun = minimum_fluidization_velocity(g, s.grain_diameter, s.density, s.gravity);
  const double u = v.real("gas.superficial_velocity_m_s"), ratio = v.real("gas.velocity_over_umf");
  if (u > 0.0 && ratio > 0.0)
    refuse(s.source, fmt::format("keys 'gas.superficial_velocity_m_s' = {:.6g} and 'gas.velocity_over_umf' = {:.6g}: "
                                 "give one of them (U_mf = {:.4g} m/s here)",
                                 u, ratio, s.gas_umf));
  g.superficial_velocity = ratio > 0.0 ? ratio * s.gas_umf : u;
}

// Stability: at least kStepsPerContact steps per contact at the fastest impacts expected.
void check_stability(const Scenario& s, const Values& v) {
  const double target = v.real("preparation.target_phi_core");
  const double g = s.gravity;
  // A tapped bed lands at the tap's speed v0 (tapped too: a bed calibrated for a dense target).
  const bool tapped = v.integer("preparation.taps") > 0 || target > kTargetPhiFrictionMax;
  const double v_tap = tapped ? v.real("preparation.tap_amplitude") * std::sqrt(g * s.grain_diameter) : 0.0;
  const double v_prep =
      std::max({v.real("preparation.terminal_velocity_m_s") > 0 ? v.real("preparation.terminal_velocity_m_s")
                                                                : std::sqrt(2.0 * g * s.fill_height),
                std::sqrt(g * s.grain_diameter), v_tap, 1e-3});
  if (v_tap > 0.0 && v.real("preparation.tap_period_s") <= 2.0 * v_tap / g)
    refuse(s.source,
           fmt::format("key 'preparation.tap_period_s' = {:.6g}: shorter than the free flight of a tap, 2 v0 / g = "
                       "{:.4g} s (v0 = preparation.tap_amplitude sqrt(g Dg) = {:.4g} m/s), so the next tap would "
                       "hit a bed in the air; allowed: ({:.4g}, 100] s",
                       v.real("preparation.tap_period_s"), 2.0 * v_tap / g, v_tap, 2.0 * v_tap / g));
  // A vibrated container hits the grains at up to A w.
  const double v_wall = s.vibration.enabled() ? s.vibration.amplitude * s.vibration.angular_frequency() : 0.0;
  const double v_pull = std::max({s.pull_speed, std::sqrt(g * s.grain_diameter), v_wall, 1e-3});
  const double tc_pull = shortest_contact_time(s, v_pull);
  if (s.dt > tc_pull / kStepsPerContact)
    refuse(s.source,
           fmt::format("key 'simulation.time_step_s' = {:.6g}: above the stability limit {:.4g} s "
                       "(shortest contact {:.4g} s / {} steps); allowed: (0, {:.4g}] s",
                       s.dt, tc_pull / kStepsPerContact, tc_pull, kStepsPerContact, tc_pull / kStepsPerContact));
  const double dt_prep = s.dt * v.real("preparation.time_step_factor");
  const double tc_prep = shortest_contact_time(s, v_prep);
  if (dt_prep > tc_prep / kStepsPerContact)
    refuse(s.source,
           fmt::format("key 'preparation.time_step_factor' = {:.6g}: the preparation step {:.4g} s is above the "
                       "stability limit {:.4g} s (shortest contact {:.4g} s at {:.3g} m/s); allowed: [1, {:.4g}]",
                       v.real("preparation.time_step_factor"), dt_prep, tc_prep / kStepsPerContact, tc_prep, v_prep,
                       std::max(1.0, tc_prep / kStepsPerContact / s.dt)));
}

}  // namespace

Scenario resolve(const Values& v, const std::string& source) {
  Scenario s;
  s.values = v;
  s.source = source;
  read_material(s, v);
  read_geometry(s, v);
  check_rod(s);
  check_memory(s, v);
  read_withdrawal(s, v);
  read_vibration(s, v);
  read_gas(s, v);
  check_stability(s, v);
  return s;
}

std::uint64_t dump_interval(const Scenario& s) {
  const auto every = static_cast<std::uint64_t>(s.values.integer("output.dump_every"));
  const auto frames = static_cast<std::uint64_t>(s.values.integer("output.dump_frames"));
  if (every > 0 || frames == 0) return every;
  return std::max<std::uint64_t>(1, s.withdrawal_steps / frames);
}

SimulationConfig withdrawal_config(const Scenario& s) {
  SimulationConfig c;
  c.contact = s.contact;
  c.container.radius = s.container_radius;
  c.container.floor_z = 0.0;
  c.container.has_floor = true;
  c.container.wall = s.wall;
  c.gravity = {0.0, 0.0, -s.gravity};
  c.dt = s.dt;
  c.skin = s.skin;
  c.kinematic_mass = s.mass_rule;
  c.gas = s.gas;
  return c;
}

}  // namespace rodpull::scenario
