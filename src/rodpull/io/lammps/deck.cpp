#include "rodpull/io/lammps/deck.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"

namespace rodpull {

namespace {

/// Shortest text that reads back to the same double.
std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void check_law(const ContactParams& c, const char* what) {
  // The ranges pair gran/hertz/history and fix wall/gran accept.
  if (!(c.k_n >= 0.0) || !(c.k_t >= 0.0) || !(c.gamma_n >= 0.0) || !(c.gamma_t >= 0.0))
    throw InputError(std::string("LAMMPS export: ") + what + " coefficients must be >= 0");
  if (!(c.mu >= 0.0 && c.mu <= 1.0e4))
    throw InputError(std::string("LAMMPS export: ") + what + " mu must lie in [0, 1e4]");
}

/// "Kn Kt gamma_n gamma_t mu 1": dampflag 1 keeps gamma_t, which may be 0 (then it is off).
std::string law(const ContactParams& c) {
  return num(c.k_n) + " " + num(c.k_t) + " " + num(c.gamma_n) + " " + num(c.gamma_t) + " " + num(c.mu) + " 1";
}

/// Equal-style expression whose value is the first dump step after the current one (the
/// schedule a `dump_modify every v_name` dump asks for). Written as a sum of step windows times
/// their boolean (this LAMMPS has no ternary()): s1*(step<s1) + s2*(step>=s1)*(step<s2) + ...
std::string next_dump_expr(std::vector<std::uint64_t> steps) {
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  std::ostringstream expr;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (k > 0) expr << '+';
    expr << steps[k] << '*';
    if (k > 0) expr << "(step>=" << steps[k - 1] << ")*";
    expr << "(step<" << steps[k] << ')';
  }
  // After the last dump: a step never reached.
  expr << '+' << steps.back() + 1000000000ULL << "*(step>=" << steps.back() << ')';
  return expr.str();
}

}  // namespace

std::string lammps_wiggle(const Vibration& v, std::uint64_t deck_first_step, std::uint64_t steps,
                          const std::string& what) {
  if (!v.enabled()) return {};
  if (v.axis != VibrationAxis::vertical)
    throw InputError(what +
                     ": a horizontal vibration cannot be exported to LAMMPS: fix wall/gran moves a zcylinder "
                     "wall only along its axis (wiggle z); allowed: vibration.direction = \"vertical\"");
  if (v.first_step != deck_first_step || v.end_step < deck_first_step + steps)
    throw InputError(fmt::format(
        "{}: a vibration from step {} to {} cannot be exported to LAMMPS, whose deck runs steps {} to {}: fix "
        "wall/gran wiggle starts when its fix is defined and goes on to the end, and defining the walls anew would "
        "lose their contacts' history; allowed: a vibration over the whole withdrawal phase (vibration.start_s = "
        "-(withdrawal.rest_steps x simulation.time_step_s), vibration.duration_s = 0)",
        what, v.first_step, v.end_step, deck_first_step, deck_first_step + steps));
  return " wiggle z " + num(v.amplitude) + " " + num(v.period);
}

std::string lammps_deck(const SimulationConfig& cfg, const LammpsDeckOptions& opt) {
  if (cfg.drag > 0.0)
    throw InputError(
        "LAMMPS export: viscous drag cannot be exported: rodpull applies F = -drag m v (a rate, "
        "mass-proportional), fix viscous applies F = -gamma v with one gamma [kg/s] per atom type, "
        "which differs for polydisperse grains");
  if (!(cfg.dt > 0.0)) throw InputError("LAMMPS export: time step must be > 0");
  if (!(cfg.skin >= 0.0)) throw InputError("LAMMPS export: skin must be >= 0");
  check_law(cfg.contact, "contact");
  check_law(cfg.container.wall, "wall");

  const bool frozen = cfg.kinematic_mass == KinematicMass::infinite;
  std::string d;
  d += "# LAMMPS deck written by rodpull: the physics of rodpull's Simulation (docs/physics.md §1).\n";
  d += "# Run: lmp -in THIS -var steps N   or   mpirun -np P lmp -in THIS -var steps N\n";
  d += "variable steps index " + std::to_string(opt.default_steps) + "\n";
  d += "units si\natom_style sphere\natom_modify map array\nboundary f f f\n";
  d += "newton off\ncomm_modify vel yes\nprocessors * * 1\n";
  d += "read_data " + opt.data_file + "\n";
  d += "group grains type 1\ngroup rod type 2\n";
  d += "pair_style gran/hertz/history " + law(cfg.contact) + "\npair_coeff * *\n";
  d += "neighbor " + num(cfg.skin) + " bin\n";
  // Rod spheres are one rigid body: no rod-rod pairs, as in rodpull's pair list.
  d += "neigh_modify delay 0 every 1 check yes exclude type 2 2\n";
  d += "timestep " + num(cfg.dt) + "\n";
  const Container& box = cfg.container;
  // A vibrated container: both walls wiggle together from step 0 (time origin: their definition).
  const std::string wiggle = lammps_wiggle(box.vibration, 0, opt.default_steps, "LAMMPS export");
  if (box.radius > 0.0)
    d += "fix walls grains wall/gran hertz/history " + law(box.wall) + " zcylinder " + num(box.radius) + wiggle + "\n";
  if (box.has_floor)
    d += "fix floor grains wall/gran hertz/history " + law(box.wall) + " zplane " + num(box.floor_z) + " NULL" +
         wiggle + "\n";
  const double gmag = norm(cfg.gravity);
  if (gmag > 0.0)
    d += "fix grav grains gravity " + num(gmag) + " vector " + num(cfg.gravity.x) + " " + num(cfg.gravity.y) + " " +
         num(cfg.gravity.z) + "\n";
  d += "fix integ grains nve/sphere\n";
  // fix freeze makes pair gran use m_eff = m_grain for grain-rod contacts (KinematicMass::infinite);
  // it zeroes the rod's force and torque but keeps their sum in f_frz.
  if (frozen) d += "fix frz rod freeze\n";
  // Positions x0 + v (step - step0) dt, not an accumulated sum: as rodpull's KinematicMotion.
  d += "fix pull rod move linear " + num(opt.kinematic_velocity.x) + " " + num(opt.kinematic_velocity.y) + " " +
       num(opt.kinematic_velocity.z) + " units box\n";

  if (opt.rod_force_every > 0) {
    std::string fx = "f_frz[1]", fy = "f_frz[2]", fz = "f_frz[3]";
    if (!frozen) {
      d += "compute rodf rod reduce sum fx fy fz\n";
      fx = "c_rodf[1]", fy = "c_rodf[2]", fz = "c_rodf[3]";
    }
    d += "variable rfx equal " + fx + "\nvariable rfy equal " + fy + "\nvariable rfz equal " + fz + "\n";
    const std::string e = std::to_string(opt.rod_force_every);
    d += "fix rodrec all ave/time " + e + " 1 " + e + " v_rfx v_rfy v_rfz file " + opt.rod_force_file +
         " format \" %.17g\" title1 \"# total contact force on the rod [N]\" " + "title2 \"# step fx fy fz\"\n";
  }
  if (!opt.dump_steps.empty()) {
    d += "variable dumpnext equal " + next_dump_expr(opt.dump_steps) + "\n";
    d += "dump pd all custom 1 dump.*.txt id type x y z vx vy vz fx fy fz omegax omegay omegaz tqx "
         "tqy tqz\n";
    d += "dump_modify pd every v_dumpnext sort id format float %.17g\n";
  }
  d += "thermo " + std::to_string(std::max<std::uint64_t>(opt.thermo_every, 1)) + "\n";
  d += "thermo_style custom step atoms ke cpu\n";
  d += "run ${steps}\n";
  return d;
}

void write_lammps_deck(const std::filesystem::path& file, const SimulationConfig& config,
                       const LammpsDeckOptions& options) {
  const std::string text = lammps_deck(config, options);
  std::ofstream out(file);
  out << text;
  if (!out) throw RunError("cannot write LAMMPS deck " + file.string());
}

}  // namespace rodpull
