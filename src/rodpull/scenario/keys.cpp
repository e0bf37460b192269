#include "rodpull/scenario/keys.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <fmt/core.h>
#include <toml++/toml.h>

#include "rodpull/scenario/toml_text.hpp"

#include "rodpull/core/error.hpp"
#include "rodpull/core/log.hpp"

namespace rodpull::scenario {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

KeySpec real(std::string path, double def, double lo, double hi, std::string unit, std::string help,
             bool lo_open = false, std::string settles = {}) {
  KeySpec k{std::move(path), KeyType::real,     def, {}, lo, hi, lo_open, {}, std::move(unit),
            std::move(help), std::move(settles)};
  return k;
}
KeySpec integer(std::string path, long long def, double lo, double hi, std::string help) {
  return KeySpec{
      std::move(path), KeyType::integer, static_cast<double>(def), {}, lo, hi, false, {}, "", std::move(help), {}};
}
KeySpec boolean(std::string path, bool def, std::string help, std::string settles = {}) {
  return KeySpec{std::move(path), KeyType::boolean,  def ? 1.0 : 0.0, {}, 0, 1, false, {}, "",
                 std::move(help), std::move(settles)};
}
KeySpec text(std::string path, std::string def, std::vector<std::string> choices, std::string help,
             std::string settles = {}) {
  return KeySpec{std::move(path), KeyType::text,     0.0, std::move(def), 0, 0, false, std::move(choices), "",
                 std::move(help), std::move(settles)};
}

// The table in its sections, in the order the TOML renders them; d, g and rho are the paper's
// length unit, gravity and density, in which Table 1 gives its values.
constexpr double kD = 1e-3, kG = 9.8, kRho = 2500.0;

std::vector<KeySpec> simulation_and_material_keys() {
  const double d = kD, g = kG, rho = kRho;
  const double tau = std::sqrt(d / g);
  return {
      integer("simulation.seed", 4928459, 0, 9.0e18, "random seed of grain sizes, positions and velocities"),
      real("simulation.time_step_s", 1e-4 * tau, 0, 1e-3, "s",
           "time step of the withdrawal (paper: 1e-4 sqrt(d/g)); checked against the contact-time stability limit",
           true),
      integer("simulation.threads", 0, 0, 1024, "OpenMP threads; 0 = all cores (results do not depend on it)"),
      boolean("simulation.allow_exceeding_memory", false,
              "run even when the grains' estimated memory exceeds 3/4 of this machine's RAM (refused otherwise, "
              "before anything is written)"),
      // 0.02 d, not the LAMMPS deck's 0.1 d: the vectorised pair pass pays the whole law for every
      // listed pair, touching or not, and in a settled bed 0.02 d lists 16 % fewer pairs (72 % ->
      // 87 % in contact); at the paper's pull speed a grain needs ~1e5 steps to move skin/2, so
      // rebuilds stay rare. No result depends on the skin (bench/README.md).
      real("simulation.skin_m", 0.02 * d, 0, 0.1, "m",
           "neighbour-list skin during withdrawal (the LAMMPS deck's: 0.1 d; results do not depend on it)"),
      real("material.density_kg_m3", rho, 0, 1e5, "kg/m^3", "grain (and rod sphere) density", true),
      real("material.gravity_m_s2", g, 0, 100, "m/s^2", "gravitational acceleration (on grains only)"),
      real("material.kn_pa", 2.0e6 * rho * d * g, 0, 1e13, "Pa", "Hertz normal stiffness Kn (Table 1: 2e6 rho d g)",
           true),
      real("material.kt_pa", 2.45e6 * rho * d * g, 0, 1e13, "Pa", "tangential stiffness Kt (Table 1: 2.45e6 rho d g)"),
      real("material.gamma_n", 3200.0 * std::sqrt(g / d) / d, 0, 1e13, "1/(m s)",
           "normal damping (Table 1 read as 3200 sqrt(g)/d^{3/2})", false, "physics.md D2"),
      real("material.gamma_t", 3200.0 * std::sqrt(g / d) / d, 0, 1e13, "1/(m s)", "tangential damping"),
      boolean("material.dampflag", true, "tangential dashpot on (LAMMPS dampflag 1)", "physics.md D4"),
      real("material.mu", 0.2, 0, 1e4, "", "grain-grain and grain-rod Coulomb coefficient mu_c"),
      real("material.mu_wall", 0.2, 0, 1e4, "", "container wall friction (the paper does not give it)", false,
           "physics.md §6.1"),
  };
}

std::vector<KeySpec> geometry_keys() {
  return {
      real("grains.diameter_m", 1.6e-3, 0, 1, "m", "mean grain diameter Dg", true),
      real("grains.polydispersity", 0.1, 0, 0.3, "", "half-width w of the size distribution (10 % polydispersity)"),
      text("grains.distribution", "uniform", {"uniform", "gaussian"},
           "uniform in [1-w, 1+w] Dg (LAMMPS diam range), or Gaussian with sigma/mean = w", "physics.md §4.1"),
      real("container.diameter_m", 20e-3, 0, 10, "m", "inner diameter of the cylinder (paper: 51 d)", true),
      real("container.fill_height_m", 40e-3, 0, 100, "m", "bed height after trimming (paper: ~90 d)", true),
      real("rod.depth_m", 15e-3, 0, 100, "m", "initial buried depth h0 of the rod (paper: 35 d)", true),
      real("rod.above_m", 10e-3, 0, 100, "m", "rod length above the free surface at the start"),
      real("rod.sphere_diameter_m", 0.25e-3, 0, 1, "m", "diameter of the rod spheres", true),
      real("rod.ring_diameter_m", 0.875e-3, 0, 1, "m", "diameter of the circle through the sphere centres", true),
      integer("rod.spheres_per_ring", 11, 3, 10000, "spheres per ring"),
      real("rod.ring_spacing_m", 0.25e-3, 0, 1, "m", "vertical distance between rings", true),
      text("rod.mass_rule", "infinite", {"infinite", "own_mass"},
           "rod spheres in m_eff: infinitely heavy (LAMMPS fix freeze) or their own mass (plain fix move)",
           "physics.md §1.6, §6.2"),
  };
}

std::vector<KeySpec> preparation_keys() {
  const double d = kD, g = kG;
  return {
      real("preparation.mu_prep", 0.2, 0, 1e4, "",
           "friction during deposition; mu is restored before relaxation (lower gives denser beds)", false,
           "physics.md D8"),
      real("preparation.target_phi_core", 0.0, 0, 0.64, "",
           "target packing fraction phi_core; 0: none (mu_prep and taps as given). Otherwise found on small "
           "calibration beds (cached, see docs/scenario.md): up to 0.615 mu_prep by bisection, above it the number "
           "of taps after a deposition at mu_prep = 0.05 (on beds up to 15 Dg wide); then corrected on the bed "
           "itself until its phi_core is within 0.003; accepted: [0.575, 0.64]",
           false, "physics.md §4.1 D8, §6.4"),
      integer("preparation.taps", 0, 0, 100000,
              "taps after deposition, before the trim (0: none); each gives every grain the upward velocity "
              "tap_amplitude sqrt(g Dg) in the container frame, then the bed flies, lands and is quenched"),
      real("preparation.tap_amplitude", 1.0, 0, 10, "",
           "tap strength Gamma: upward velocity of a tap in units of sqrt(g Dg); the bed rises Gamma^2 Dg / 2", true,
           "physics.md §4.1 D8"),
      real("preparation.tap_period_s", 0.05, 0, 100, "s",
           "time from one tap to the next: at least the free flight 2 Gamma sqrt(Dg/g), plus landing and settling",
           true),
      real("preparation.tap_mu", 0.0, 0, 1e4, "", "grain-grain and grain-rod friction while tapping"),
      real("preparation.time_step_factor", 5, 1, 10, "",
           "deposition and relaxation use this multiple of the time step"),
      real("preparation.terminal_velocity_m_s", 2.0 * std::sqrt(g * d), 0, 100, "m/s",
           "drag-limited sedimentation: terminal velocity of the viscous drag (0 = free fall)"),
      real("preparation.gas_velocity_over_umf", 0.0, 0, 0.95, "",
           "gas flowing up through the bed while it is deposited, superficial velocity in units of U_mf (the "
           "gas.* drag law, porosity, viscosity and density; see gas.velocity_over_umf); 0: none. The gas carries "
           "part of each grain's weight while the bed builds up, so it locks in a looser packing (the apparatus' "
           "fluidized preparation); it is switched off before the trim, and the bed relaxes under its full weight",
           false, "docs/scenario.md, Loose beds"),
      real("preparation.overfill", 1.15, 1, 3, "", "grains created / grains needed; the excess is trimmed"),
      real("preparation.phi_estimate", 0.60, 0.3, 0.74, "", "packing fraction assumed to size the initial lattice"),
      real("preparation.ke_sediment", 1e-5, 0, 1, "", "sedimentation ends when KE/(M g d) falls below this", true),
      real("preparation.ke_settled", 1e-8, 0, 1, "", "relaxed when translational KE/(M g d) falls below this", true),
      integer("preparation.relax_block_steps", 10000, 100, 1e9,
              "relaxation block length; grains are quenched between blocks"),
      integer("preparation.max_relax_blocks", 12, 1, 100000, "at most this many relaxation blocks"),
      integer("preparation.final_steps", 20000, 0, 1e12, "steps at the withdrawal time step after relaxation"),
      integer("preparation.max_sediment_steps", 600000, 1000, 1e12, "step cap of the sedimentation"),
      real("preparation.skin_m", 0.2 * d, 0, 0.1, "m", "neighbour skin during preparation"),
  };
}

std::vector<KeySpec> withdrawal_measure_output_keys() {
  const double d = kD, g = kG;
  return {
      text("withdrawal.mode", "speed", {"speed", "force"},
           "constant speed, or force control like the experiment's creep meter (command R t)"),
      real("withdrawal.speed_m_s", 1e-2 * std::sqrt(g * d), 0, 100, "m/s",
           "pull speed (paper: 1e-3 sqrt(g d); the default is 10x faster, inertial number ~1e-4); "
           "in force mode the largest speed",
           true),
      // 0.3 d: the force of the default bed peaks after ~0.03 d, falls until ~0.25 d and then
      // fluctuates; over 0.1 d the steady window lay on the falling flank (drift test: drifting).
      real("withdrawal.travel_m", 0.3 * d, 0, 100, "m", "speed mode: rod travel to pull", true),
      real("withdrawal.force_rate_N_s", 0.05, 0, 1e9, "N/s", "force mode: ramp rate R of the commanded force R t",
           true),
      real("withdrawal.duration_s", 0.05, 0, 1e6, "s", "force mode: simulated duration of the withdrawal", true),
      integer("withdrawal.rest_steps", 0, 0, 1e12, "steps with the rod at rest before pulling"),
      text("measure.stress_split", "contact_point", {"contact_point", "radical_plane", "lammps"},
           "per-particle stress, paper Eq. (3): lever to the contact point R_i - delta/2, the radical plane, or "
           "half the centre distance (LAMMPS compute stress/atom)",
           "physics.md §2.2, §6.5"),
      boolean("measure.stress_walls", true, "container contacts enter the particle stress (LAMMPS leaves them out)",
              "physics.md §2.2"),
      real("measure.rod_bin_m", 1e-3, 0, 1, "m", "depth bin dh of the pressure on the rod, N_jam = sum P_rod pi D dh",
           true, "physics.md §2.3"),
      real("measure.depth_window_m", 2e-3, 0, 1, "m",
           "half-width of the depth windows of the pressure fields (paper: 2d)", true, "physics.md §6.6"),
      real("measure.depth_step_m", 1e-3, 0, 1, "m", "spacing of the depth windows' centres", true),
      real("measure.radial_window_m", 2.55e-3, 0, 1, "m",
           "half-width of the radial windows of the pressure map (paper: 2.55d)", true, "physics.md §6.6"),
      real("measure.radial_step_m", 1e-3, 0, 1, "m", "spacing of the radial windows' centres", true),
      text("measure.radial_origin", "axis", {"axis", "rod_surface"},
           "r' measured from the rod axis or from its surface", "physics.md §2.3, §6.6"),
      integer("measure.field_every", 1000, 1, 1e12, "steps between frames of the pressure map during the withdrawal"),
      real("measure.drift_threshold", 3.0, 0, 100, "",
           "the steady window is stationary when its F(t) slope is below this many standard errors", true),
      real("measure.drift_tolerance", 0.05, 0, 10, "",
           "when F(t) fluctuates too slowly for that test (< 5 effective samples): stationary when the change "
           "across the window is below this fraction of <F>",
           true),
      real("measure.drift_relative_limit", 0.10, 0, 10, "",
           "beside either test, the steady window is drifting when the mean F of its last third differs from that "
           "of its first third (or the fitted line changes across it) by more than this fraction of <F>",
           true),
      integer("output.sample_every", 100, 1, 1e12, "steps between timeseries rows"),
      integer("output.dump_every", 0, 0, 1e12, "steps between particle dumps (0: output.dump_frames decides)"),
      integer("output.dump_frames", 20, 0, 1e6,
              "where output.dump_every is 0: particle frames over the withdrawal, evenly spaced, besides the first "
              "(0: the first and the last frame only)"),
      integer("output.checkpoint_every", 20000, 0, 1e12, "steps between checkpoints (0: only on signals)"),
      real("output.steady_window_fraction", 0.2, 0, 1, "",
           "the F_end window of the steady-force rule, as a fraction of the withdrawal duration", true),
  };
}

// Perturbations during the withdrawal (issue 29): the paper's "air flow and/or vibration applied
// during the withdrawing", which the experiment used only to prepare its beds.
std::vector<KeySpec> perturbation_keys() {
  return {
      real("vibration.frequency_hz", 0.0, 0, 1e5, "Hz",
           "frequency f of the container's vibration during the withdrawal (0: none). The side wall and the floor "
           "move together as a rigid body, displaced A (1 - cos 2 pi f t) along vibration.direction (LAMMPS "
           "fix wall/gran wiggle)"),
      real("vibration.gamma", 0.0, 0, 100, "",
           "peak acceleration Gamma = A (2 pi f)^2 / g; give it or vibration.amplitude_m (0 with f > 0: the "
           "unshaken reference of a sweep)"),
      real("vibration.amplitude_m", 0.0, 0, 0.1, "m", "amplitude A; give it or vibration.gamma"),
      text("vibration.direction", "vertical", {"vertical", "horizontal"},
           "vertical (the floor moves, the side wall slides along itself) or horizontal along x (the side wall "
           "moves, the floor slides under the grains)"),
      real("vibration.start_s", 0.0, -1e6, 1e6, "s",
           "start relative to the start of the pull: 0 with it, < 0 before it (during withdrawal.rest_steps, "
           "at least as long), > 0 during it"),
      real("vibration.duration_s", 0.0, 0, 1e6, "s",
           "how long it lasts, rounded up to whole periods so that the container stops at home at rest (0: to the "
           "end of the withdrawal)"),
      real("gas.superficial_velocity_m_s", 0.0, 0, 100, "m/s",
           "gas flowing up through the bed during the withdrawal, superficial velocity U (0: none); one-way "
           "coupled, a drag on each grain (docs/perturbations.md)"),
      real("gas.velocity_over_umf", 0.0, 0, 100, "",
           "U in units of the bed's minimum fluidization velocity U_mf in this model (where gas.drag_law carries a "
           "grain of grains.diameter_m at rest at gas.porosity; `rodpull check` prints it, and Ergun's); give it or "
           "gas.superficial_velocity_m_s"),
      text("gas.drag_law", "di_felice", {"di_felice", "stokes"},
           "drag on a grain: Di Felice (1994) at gas.porosity, or Stokes 3 pi mu d (u - v)"),
      real("gas.porosity", 0.4, 0, 1, "", "porosity eps of the bed the gas flows through (the gas moves at U/eps)",
           true),
      real("gas.viscosity_pa_s", 1.81e-5, 0, 1, "Pa s", "dynamic viscosity of the gas (air at 20 C)", true),
      real("gas.density_kg_m3", 1.204, 0, 1e4, "kg/m^3", "density of the gas (air at 20 C)"),
  };
}

std::vector<KeySpec> build_table() {
  std::vector<KeySpec> t;
  for (auto&& section : {simulation_and_material_keys(), geometry_keys(), preparation_keys(),
                         withdrawal_measure_output_keys(), perturbation_keys()})
    t.insert(t.end(), section.begin(), section.end());
  return t;
}

std::string format_number(double x) { return fmt::format("{:.10g}", x); }

std::string value_text(const Value& v) {
  struct {
    // Shortest text that reads back to the same double: a scenario.toml written by a run
    // re-runs (and resumes) with the very same values, bit for bit.
    std::string operator()(double x) const { return fmt::format("{}", x); }
    std::string operator()(long long x) const { return std::to_string(x); }
    std::string operator()(bool x) const { return x ? "true" : "false"; }
    std::string operator()(const std::string& s) const { return "\"" + s + "\""; }
  } vis;
  return std::visit(vis, v);
}

Value default_value(const KeySpec& k) {
  switch (k.type) {
    case KeyType::real:
      return k.def_number;
    case KeyType::integer:
      return static_cast<long long>(k.def_number);
    case KeyType::boolean:
      return k.def_number != 0.0;
    case KeyType::text:
      return k.def_text;
  }
  return 0.0;
}

void check_value(const KeySpec& k, const Value& v, const std::string& origin) {
  auto fail = [&](const std::string& why) {
    throw InputError(
        fmt::format("{}: key '{}' = {}: {}; allowed: {}", origin, k.path, value_text(v), why, allowed_range(k)));
  };
  switch (k.type) {
    case KeyType::real:
    case KeyType::integer: {
      const double x =
          std::holds_alternative<double>(v) ? std::get<double>(v) : static_cast<double>(std::get<long long>(v));
      if (!std::isfinite(x)) fail("not a finite number");
      if (x < k.min || (k.min_open && x == k.min) || x > k.max)
        fail("out of range" + (k.unit == "m" ? millimetre_hint(x, k.def_number) : std::string()));
      break;
    }
    case KeyType::text: {
      const auto& s = std::get<std::string>(v);
      if (std::find(k.choices.begin(), k.choices.end(), s) == k.choices.end()) fail("not a valid choice");
      break;
    }
    case KeyType::boolean:
      break;
  }
}

const char* type_name(KeyType t) {
  switch (t) {
    case KeyType::real:
      return "a number";
    case KeyType::integer:
      return "an integer";
    case KeyType::boolean:
      return "true or false";
    case KeyType::text:
      return "a string";
  }
  return "";
}

}  // namespace

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string millimetre_hint(double value_m, double typical_m) {
  if (!(value_m > 0.0) || !(typical_m > 0.0)) return "";
  const double as_mm = value_m * 1e-3;
  if (value_m < 100.0 * typical_m || as_mm < typical_m / 30.0 || as_mm > 30.0 * typical_m) return "";
  return fmt::format(" (lengths are in metres: {:.6g} mm is {:.6g} m)", value_m, as_mm);
}

std::string render_value(const Value& v) { return value_text(v); }

const std::vector<KeySpec>& key_table() {
  static const std::vector<KeySpec> table = build_table();
  return table;
}

const KeySpec* find_key(const std::string& path) {
  for (const KeySpec& k : key_table())
    if (k.path == path) return &k;
  return nullptr;
}

std::string nearest_key(const std::string& path) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  const std::size_t dot = path.find('.');
  const std::string given_section = dot == std::string::npos ? "" : path.substr(0, dot);
  const std::string given_bare = path.substr(dot == std::string::npos ? 0 : dot + 1);
  for (const KeySpec& k : key_table()) {
    // A key of the same table first: `withdrawal.speed` is `withdrawal.speed_m_s` (its unit
    // left off: a prefix), not `simulation.seed`; a key in the wrong section is still found by
    // its bare name, at a cost.
    const std::string section = k.path.substr(0, k.path.find('.'));
    const std::string bare = k.path.substr(k.path.find('.') + 1);
    std::size_t dist = section == given_section ? edit_distance(given_bare, bare) : edit_distance(given_bare, bare) + 3;
    if (!given_bare.empty() && bare.rfind(given_bare, 0) == 0) dist = section == given_section ? 0 : 2;
    if (dist < best_d) {
      best_d = dist;
      best = k.path;
    }
  }
  return best;
}

std::string allowed_range(const KeySpec& k) {
  switch (k.type) {
    case KeyType::real:
    case KeyType::integer: {
      // One format call: GCC 12 warns (-Wrestrict, a false positive) on "(" + std::string.
      return fmt::format("{}{}{}, {}]{}{}", k.type == KeyType::integer ? "integer " : "", k.min_open ? "(" : "[",
                         format_number(k.min), format_number(k.max), k.unit.empty() ? "" : " ", k.unit);
    }
    case KeyType::boolean:
      return "true or false";
    case KeyType::text: {
      std::string s = "one of:";
      for (const auto& c : k.choices) s += " \"" + c + "\"";
      return s;
    }
  }
  return "";
}

Values::Values() {
  for (const KeySpec& k : key_table()) values_[k.path] = default_value(k);
}

double Values::real(const std::string& path) const { return std::get<double>(values_.at(path)); }
long long Values::integer(const std::string& path) const { return std::get<long long>(values_.at(path)); }
bool Values::flag(const std::string& path) const { return std::get<bool>(values_.at(path)); }
const std::string& Values::text(const std::string& path) const { return std::get<std::string>(values_.at(path)); }

void Values::set(const std::string& path, const Value& v, const std::string& origin) {
  const KeySpec* k = find_key(path);
  if (k == nullptr)
    throw InputError(fmt::format("{}: unknown key '{}' (did you mean '{}'?)", origin, path, nearest_key(path)));
  Value typed = v;
  const bool is_num = std::holds_alternative<double>(v) || std::holds_alternative<long long>(v);
  auto wrong_type = [&] {
    throw InputError(fmt::format("{}: key '{}' = {}: wrong type, expected {}; allowed: {}", origin, path, value_text(v),
                                 type_name(k->type), allowed_range(*k)));
  };
  switch (k->type) {
    case KeyType::real:
      if (!is_num) wrong_type();
      if (std::holds_alternative<long long>(v)) typed = static_cast<double>(std::get<long long>(v));
      break;
    case KeyType::integer:
      if (std::holds_alternative<double>(v)) {
        const double x = std::get<double>(v);
        if (x != std::floor(x) || std::fabs(x) > 9.0e18) wrong_type();
        typed = static_cast<long long>(x);
      } else if (!std::holds_alternative<long long>(v)) {
        wrong_type();
      }
      break;
    case KeyType::boolean:
      if (!std::holds_alternative<bool>(v)) wrong_type();
      break;
    case KeyType::text:
      if (!std::holds_alternative<std::string>(v)) wrong_type();
      break;
  }
  check_value(*k, typed, origin);
  if (k->type == KeyType::real && k->unit == "m") {
    // In range but a thousand times the typical size: most likely millimetres. Once per key
    // and value (a scenario is read more than once, e.g. again from a bed's scenario.toml).
    const double x = std::get<double>(typed);
    static std::set<std::pair<std::string, double>> warned;
    if (const std::string hint = millimetre_hint(x, k->def_number); !hint.empty() && warned.emplace(path, x).second)
      log::warning(fmt::format("{}: key '{}' = {} m, {} times the default {} m{}", origin, path, value_text(typed),
                               format_number(x / k->def_number), format_number(k->def_number), hint));
  }
  values_[path] = typed;
  set_[path] = true;
}

void Values::set_from_string(const std::string& path, const std::string& value, const std::string& origin) {
  const KeySpec* k = find_key(path);
  if (k == nullptr)
    throw InputError(fmt::format("{}: unknown key '{}' (did you mean '{}'?)", origin, path, nearest_key(path)));
  switch (k->type) {
    case KeyType::real:
    case KeyType::integer: {
      std::size_t used = 0;
      double x = 0.0;
      // Decimal only: std::stod also reads hexadecimal ("0x10" = 16) and "nan".
      const bool decimal = value.find_first_of("xXpP") == std::string::npos &&
                           value.find_first_not_of("0123456789+-.eE") == std::string::npos;
      try {
        if (decimal) x = std::stod(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != value.size() || value.empty())
        throw InputError(
            fmt::format("{}: key '{}' = '{}': not a number; allowed: {}", origin, path, value, allowed_range(*k)));
      set(path, x, origin);
      break;
    }
    case KeyType::boolean:
      if (value != "true" && value != "false")
        throw InputError(fmt::format("{}: key '{}' = '{}': expected true or false", origin, path, value));
      set(path, value == "true", origin);
      break;
    case KeyType::text: {
      std::string s = value;
      if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
      set(path, s, origin);
      break;
    }
  }
}

Values parse(const std::string& toml_text, const std::string& source, const std::vector<std::string>& overrides) {
  Values v;
  const toml::table tbl = parse_toml(toml_text, source);
  for (const auto& [section, node] : tbl) {
    const std::string sec(section.str());
    const toml::table* inner = node.as_table();
    if (inner == nullptr)
      throw InputError(
          fmt::format("{}: key '{}' is not inside a [section] (did you mean '{}'?)", source, sec, nearest_key(sec)));
    for (const auto& [key, val] : *inner) {
      const std::string path = sec + "." + std::string(key.str());
      const std::string origin = fmt::format("{}:{}", source, val.source().begin.line);
      if (auto d = val.value_exact<double>())
        v.set(path, *d, origin);
      else if (auto i = val.value_exact<int64_t>())
        v.set(path, static_cast<long long>(*i), origin);
      else if (auto b = val.value_exact<bool>())
        v.set(path, *b, origin);
      else if (auto s = val.value_exact<std::string>())
        v.set(path, *s, origin);
      else {
        if (find_key(path) == nullptr)
          throw InputError(fmt::format("{}: unknown key '{}' (did you mean '{}'?)", origin, path, nearest_key(path)));
        throw InputError(fmt::format("{}: key '{}': wrong type (a table or array); allowed: {}", origin, path,
                                     allowed_range(*find_key(path))));
      }
    }
  }
  for (const std::string& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos) throw InputError(fmt::format("--set '{}': expected KEY=VALUE", o));
    v.set_from_string(o.substr(0, eq), o.substr(eq + 1), "--set");
  }
  return v;
}

Values parse_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(fmt::format("{}: a directory, not a scenario file (SCENARIO.toml)", path));
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot read the scenario file: {}", path, std::strerror(errno)));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path, overrides);
}

std::string render(const Values& v, bool comments) {
  std::string out;
  if (comments) out += "# rodpull scenario. Units are SI. Every key is optional; omitted keys take the value shown.\n";
  std::string section;
  for (const KeySpec& k : key_table()) {
    const std::string sec = k.path.substr(0, k.path.find('.'));
    if (sec != section) {
      out += fmt::format("\n[{}]\n", sec);
      section = sec;
    }
    if (comments) {
      out += fmt::format("# {} — {}{}\n", k.help, allowed_range(k), k.settles.empty() ? "" : " (" + k.settles + ")");
    }
    out += fmt::format("{} = {}\n", k.path.substr(k.path.find('.') + 1), value_text(v.all().at(k.path)));
  }
  return out;
}

std::string markdown_reference() {
  std::string out = "| key | unit | default | allowed | meaning | settles |\n|---|---|---|---|---|---|\n";
  const Values defaults;
  for (const KeySpec& k : key_table())
    out += fmt::format("| `{}` | {} | `{}` | {} | {} | {} |\n", k.path, k.unit.empty() ? "–" : k.unit,
                       value_text(defaults.all().at(k.path)), allowed_range(k), k.help,
                       k.settles.empty() ? "" : k.settles);
  return out;
}

}  // namespace rodpull::scenario
