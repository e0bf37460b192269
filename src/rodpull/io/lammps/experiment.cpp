#include "rodpull/io/lammps/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>

#include <fmt/core.h>

#include "rodpull/core/error.hpp"
#include "rodpull/io/lammps/deck.hpp"

namespace rodpull::io {

namespace {

/// Shortest text that reads back to the same double.
std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// "Kn Kt gamma_n gamma_t mu dampflag" of pair gran/hertz/history and fix wall/gran.
std::string law(const scenario::Scenario& s, double mu) {
  const scenario::Values& v = s.values;
  return fmt::format("{} {} {} {} {} {}", num(v.real("material.kn_pa")), num(v.real("material.kt_pa")),
                     num(v.real("material.gamma_n")), num(v.real("material.gamma_t")), num(mu),
                     v.flag("material.dampflag") ? 1 : 0);
}

/// Physics shared by both variants, up to the integrator (the fixes before store/force and freeze).
/// wiggle: the walls' `wiggle` keyword (lammps_wiggle), empty for walls at rest.
std::string interactions(const scenario::Scenario& s, double mu, double dt, double skin,
                         const std::string& wiggle = {}) {
  std::string d;
  d += "pair_style gran/hertz/history " + law(s, mu) + "\npair_coeff * *\n";
  d += "neighbor " + num(skin) + " bin\n";
  // The rod's spheres are one rigid body: no rod-rod pairs, as in rodpull's pair list.
  d += "neigh_modify delay 0 every 1 check yes exclude type 2 2\n";
  d += "timestep " + num(dt) + "\n";
  const std::string wall = law(s, s.wall.mu);
  // `contacts`: each grain's force from the wall, kept per atom (f_walls[2..4], f_floor[2..4]) for
  // the stress of Eq. (3); it changes nothing in the forces.
  d += "fix walls grains wall/gran hertz/history " + wall + " zcylinder " + num(s.container_radius) + wiggle +
       " contacts\n";
  d += "fix floor grains wall/gran hertz/history " + wall + " zplane 0.0 NULL" + wiggle + " contacts\n";
  d += "fix grav grains gravity " + num(s.gravity) + " vector 0 0 -1\n";
  d += "fix integ grains nve/sphere\n";
  return d;
}

/// store/force keeps every atom's force before freeze zeroes the rod's (fixes act in the order
/// defined: walls and gravity first); freeze gives m_eff = m_grain in grain-rod contacts.
std::string rod_fixes(const scenario::Scenario& s) {
  std::string d = "fix fall all store/force\n";
  if (s.mass_rule == KinematicMass::infinite) d += "fix frz rod freeze\n";
  return d;
}

std::string preparation(const scenario::Scenario& s) {
  const scenario::Values& v = s.values;
  const double g = s.gravity, Dg = s.grain_diameter;
  const double dt_prep = s.dt * v.real("preparation.time_step_factor");
  const double vt = v.real("preparation.terminal_velocity_m_s");
  const auto check = std::uint64_t{1000};
  const auto max_sed = static_cast<std::uint64_t>(v.integer("preparation.max_sediment_steps"));
  const std::uint64_t sed_steps = (max_sed + check - 1) / check * check;  // rodpull runs whole 1000-step chunks
  std::string d;
  d += "# ---- preparation (rodpull scenario/prepare: sediment, taps, trim, relax, final) ----\n";
  d += interactions(s, v.real("preparation.mu_prep"), dt_prep, v.real("preparation.skin_m"));
  if (vt > 0.0) {
    // rodpull's drag F = -c m v (c = g / v_t): a rate times each grain's own mass, so as atom-style
    // variables (fix viscous takes one gamma per type, which differs for polydisperse grains).
    const std::string c = num(g / vt);
    d += "variable dragx atom -" + c + "*mass*vx\nvariable dragy atom -" + c + "*mass*vy\n";
    d += "variable dragz atom -" + c + "*mass*vz\n";
    d += "fix drag grains addforce v_dragx v_dragy v_dragz\n";
  }
  d += rod_fixes(s);
  d += "compute ket grains ke\ncompute ker grains erotate/sphere\n";
  // c_ket in thermo keeps it current at the end of each run, for the tests between runs.
  d += "thermo 1000\nthermo_style custom step atoms c_ket c_ker cpu\nthermo_modify norm no flush yes\n";
  d += "variable E0 equal $(mass(grains)*" + num(g * Dg) + ":%.17g)\n";
  d += "variable kesed equal (c_ket+c_ker)/${E0}\n";
  d += "fix halt all halt " + std::to_string(check) + " v_kesed < " + num(v.real("preparation.ke_sediment")) +
       " error continue\n";
  d += "run " + std::to_string(sed_steps) + "\n";
  d += "unfix halt\n";
  if (vt > 0.0) d += "unfix drag\n";
  d += "print \"RODPULL: sedimented $(step)\"\n";
  if (const auto taps = v.integer("preparation.taps"); taps > 0) {
    // rodpull scenario/tapping: every grain gets v0 upward at once, the bed flies and lands, and
    // is quenched before the next tap.
    const double v0 = v.real("preparation.tap_amplitude") * std::sqrt(g * Dg);
    const auto period = std::llround(v.real("preparation.tap_period_s") / dt_prep);
    d += "pair_style gran/hertz/history " + law(s, v.real("preparation.tap_mu")) + "\npair_coeff * *\n";
    d += "variable itap loop " + std::to_string(taps) + "\nlabel tap\n";
    d += "velocity grains set NULL NULL " + num(v0) + " sum yes units box\n";
    d += "run " + std::to_string(period) + "\n";
    d += "velocity grains set 0.0 0.0 0.0\nset group grains omega 0.0 0.0 0.0\n";
    d += "next itap\njump SELF tap\n";
    d += "print \"RODPULL: tapped $(step)\"\n";
  }
  d += "region above block INF INF INF INF " + num(s.fill_height) + " INF units box\n";
  d += "group above region above\ngroup trim intersect above grains\n";
  d += "delete_atoms group trim compress no\ngroup above delete\ngroup trim delete\n";
  // Same style again: LAMMPS only resets its settings, the contact history is kept (as rodpull).
  d += "pair_style gran/hertz/history " + law(s, s.contact.mu) + "\npair_coeff * *\n";
  d += "variable E1 equal $(mass(grains)*" + num(g * Dg) + ":%.17g)\n";
  d += "variable ketr equal c_ket/${E1}\n";
  d += "variable iq loop " + std::to_string(v.integer("preparation.max_relax_blocks")) + "\n";
  d += "label relax\n";
  d += "run " + std::to_string(v.integer("preparation.relax_block_steps")) + "\n";
  d += "if \"${ketr} < " + num(v.real("preparation.ke_settled")) + "\" then \"jump SELF relaxed\"\n";
  d += "velocity grains set 0.0 0.0 0.0\nset group grains omega 0.0 0.0 0.0\n";
  d += "next iq\njump SELF relax\nlabel relaxed\n";
  d += "timestep " + num(s.dt) + "\nneighbor " + num(s.skin) + " bin\n";
  const auto final_steps = v.integer("preparation.final_steps");
  if (final_steps > 0) d += "run " + std::to_string(final_steps) + "\n";
  d += "write_data " + std::string(lammps_files::prepared) + " nocoeff\n";
  d += "print \"RODPULL: prepared $(step) $(count(grains))\"\n";
  d += "reset_timestep 0\n";
  d += "uncompute ket\nuncompute ker\n";
  return d;
}

/// Equal-style expression of the next dump step after `step`: every `every` steps (0: only the
/// last) and always the last step ${steps}; never again afterwards. (No min() or ternary() in
/// this LAMMPS's equal-style variables: sums of booleans instead.)
std::string next_dump(std::uint64_t every) {
  const std::string S = "${steps}", never = "(${steps}+1000000000)*(step>=${steps})";
  if (every == 0) return S + "*(step<" + S + ")+" + never;
  const std::string a = "(floor(step/" + std::to_string(every) + ")+1)*" + std::to_string(every);
  return a + "*(" + a + "<" + S + ")+" + S + "*(" + a + ">=" + S + ")*(step<" + S + ")+" + never;
}

/// Equal-style expression of the next multiple of `every` after `step`, up to ${steps}; never
/// again afterwards.
std::string next_multiple(std::uint64_t every) {
  const std::string S = "${steps}";
  const std::string a = "(floor(step/" + std::to_string(every) + ")+1)*" + std::to_string(every);
  return a + "*(" + a + "<=" + S + ")+(" + S + "+1000000000)*(" + a + ">" + S + ")";
}

/// The per-contact output of the withdrawal that `import-lammps` feeds to rodpull's field
/// measurements (contacts.hpp reads it): the touching pairs, each atom's state (position,
/// velocity, total force) and wall forces, on two schedules as rodpull's own withdrawal measures:
///  - every measure.field_every steps (and at step 0): every atom and every touching pair
///    (the pressure map), with the trace of stress/atom to check the import against;
///  - at every timeseries row: the grains within reach of the rod and the pairs among the rod
///    and those grains (N_jam and the normal load of the row).
std::string contact_output(const scenario::Scenario& s, double rod_zone_radius, const DeckOutputs& outputs) {
  const scenario::Values& v = s.values;
  std::string d;
  d += "# ---- per-contact output for rodpull's field measurements (import-lammps) ----\n";
  d += "variable strace atom c_stress[1]+c_stress[2]+c_stress[3]\n";
  d += "compute fpid all property/local patom1 patom2 cutoff radius\n";
  d += "variable fieldnext equal " + (outputs.field_every > 0 ? next_multiple(outputs.field_every) : next_dump(0)) +
       "\n";
  d += "dump fatoms all custom 1 " + std::string(lammps_files::field_atoms) +
       " id type radius x y z vx vy vz f_fall[1] f_fall[2] f_fall[3] f_walls[2] f_walls[3] f_walls[4] f_floor[2] "
       "f_floor[3] f_floor[4] v_strace\n";
  d += "dump_modify fatoms every v_fieldnext first yes sort id format float %.17g\n";
  d += "dump fpairs all local 1 " + std::string(lammps_files::field_pairs) + " c_fpid[1] c_fpid[2]\n";
  d += "dump_modify fpairs every v_fieldnext first yes format float %.17g\n";  // exact ids beyond 1e6
  // Every grain that can touch the rod has its centre within the rod's reach plus its radius.
  d += "region rodzone cylinder z 0 0 " + num(rod_zone_radius) + " INF INF units box\n";
  // The zone is dumped only on the record's rows: updated on those steps (outputs.zone_every
  // divides output.sample_every) it is exact there; import-lammps checks each row's contacts.
  const std::string zone_every = std::to_string(outputs.zone_every);
  d += "group rodnear dynamic grains region rodzone every " + zone_every + "\n";
  // property/local tests the group of ghost atoms too, and a dynamic group updates only owned
  // atoms: ghosts take their masks at each reneighbouring (a grain that entered the zone since
  // cannot touch the rod yet: the zone's margin exceeds the skin) and, at the setup, from this
  // static assignment, made before the run creates them.
  d += "group rodzone region rodzone\n";
  d += "group rodzone dynamic all region rodzone every " + zone_every + "\n";
  d += "compute rpid rodzone property/local patom1 patom2 cutoff radius\n";
  d += "variable rodnext equal " + next_dump(static_cast<std::uint64_t>(v.integer("output.sample_every"))) + "\n";
  d += "dump ratoms rodnear custom 1 " + std::string(lammps_files::rod_atoms) +
       " id type radius x y z vx vy vz f_fall[1] f_fall[2] f_fall[3]\n";
  d += "dump_modify ratoms every v_rodnext first yes sort id format float %.17g\n";
  d += "dump rpairs rodzone local 1 " + std::string(lammps_files::rod_pairs) + " c_rpid[1] c_rpid[2]\n";
  d += "dump_modify rpairs every v_rodnext first yes format float %.17g\n";
  return d;
}

/// The gas's drag on each grain (fluid/gas_drag.hpp) as atom-style variables and fix addforce,
/// evaluated, like rodpull's, at the half-step velocity. LAMMPS's log() is base 10.
std::string gas_drag_fixes(const GasFlow& g) {
  const std::string u = num(g.interstitial_velocity());
  // This LAMMPS's atom-style variables know no `radius`: it comes from property/atom.
  std::string d = "compute grad all property/atom radius\n";
  d += "variable gwx atom -vx\nvariable gwy atom -vy\nvariable gwz atom " + u + "-vz\n";
  if (g.law == DragLaw::stokes) {
    // 3 pi mu d = 6 pi mu R.
    const std::string c = num(6.0 * std::numbers::pi * g.viscosity);
    d += "variable gfx atom " + c + "*c_grad*v_gwx\nvariable gfy atom " + c + "*c_grad*v_gwy\n";
    d += "variable gfz atom " + c + "*c_grad*v_gwz\n";
  } else {
    // Re = rho_g eps |w| 2R / mu; F = C_d rho_g (pi R^2 / 2) eps^2 |w| w eps^-chi.
    d += "variable gslip atom sqrt(v_gwx*v_gwx+v_gwy*v_gwy+v_gwz*v_gwz)\n";
    d += "variable gre atom " + num(2.0 * g.density * g.porosity / g.viscosity) + "*v_gslip*c_grad\n";
    d += "variable gcd atom (0.63+4.8/sqrt(v_gre))^2\n";
    d += "variable gchi atom 3.7-0.65*exp(-0.5*(1.5-log(v_gre))^2)\n";
    d += "variable gk atom v_gcd*" + num(g.density * std::numbers::pi / 2.0 * g.porosity * g.porosity) +
         "*c_grad*c_grad*v_gslip*" + num(g.porosity) + "^(-v_gchi)\n";
    d += "variable gfx atom v_gk*v_gwx\nvariable gfy atom v_gk*v_gwy\nvariable gfz atom v_gk*v_gwz\n";
  }
  return d + "fix gas grains addforce v_gfx v_gfy v_gfz\n";
}

std::string withdrawal(const scenario::Scenario& s, double rod_zone_radius, const DeckOutputs& outputs) {
  const scenario::Values& v = s.values;
  const auto rest = static_cast<std::uint64_t>(s.rest_steps);
  const std::string vp = num(s.pull_speed);
  std::string d = "# ---- withdrawal ----\n";
  d += "compute ket grains ke\ncompute ker grains erotate/sphere\n";
  d += "compute stress all stress/atom NULL pair\n";
  if (s.mass_rule == KinematicMass::infinite) {
    d += "variable rfx equal f_frz[1]\nvariable rfy equal f_frz[2]\nvariable rfz equal f_frz[3]\n";
  } else {
    d += "compute rodf rod reduce sum f_fall[1] f_fall[2] f_fall[3]\n";
    d += "variable rfx equal c_rodf[1]\nvariable rfy equal c_rodf[2]\nvariable rfz equal c_rodf[3]\n";
  }
  d += "variable z0 equal $(bound(rod,zmin):%.17g)\n";
  d += "variable dz equal bound(rod,zmin)-${z0}\n";
  d += "variable ke equal c_ket+c_ker\n";
  // Normal load on the rod and its contact count: pair/local cannot select grain-rod pairs, but
  // it takes only pairs with both atoms in its group, so all touching pairs minus grain-grain
  // ones are the grain-rod ones (rod-rod pairs are excluded). Counts as sum(dist)/ave(dist).
  d += "compute plall all pair/local force dist cutoff radius\n";
  d += "compute plgg grains pair/local force dist cutoff radius\n";
  d += "compute sall all reduce sum c_plall[1] c_plall[2]\ncompute sgg grains reduce sum c_plgg[1] c_plgg[2]\n";
  d += "compute aall all reduce ave c_plall[2]\ncompute agg grains reduce ave c_plgg[2]\n";
  d += "variable fnrod equal c_sall[1]-c_sgg[1]\n";
  d += "variable nrod equal c_sall[2]/(c_aall+(c_aall==0))-c_sgg[2]/(c_agg+(c_agg==0))\n";
  // x = x0 + v (t - t0), not an accumulated sum, as rodpull's KinematicMotion.
  if (rest == 0) {
    d += "fix pull rod move linear 0.0 0.0 " + vp + " units box\n";
  } else {
    // At rest for the first withdrawal.rest_steps steps, then at the pull speed (rodpull's
    // Withdrawal sets the velocity before step rest+1).
    const std::string r = std::to_string(rest);
    d += "variable rodz equal " + vp + "*" + num(s.dt) + "*(step-" + r + ")*(step>" + r + ")\n";
    d += "variable rodvz equal " + vp + "*(step>" + r + ")\n";
    d += "fix pull rod move variable NULL NULL v_rodz NULL NULL v_rodvz units box\n";
  }
  const std::string every = std::to_string(v.integer("output.sample_every"));
  const std::string cols = "v_rfx v_rfy v_rfz v_dz v_ke v_fnrod v_nrod";
  const std::string title2 =
      "title2 \"# step fx_N fy_N fz_N rod_displacement_m kinetic_energy_J normal_force_N rod_contacts\"";
  d += "fix rec all ave/time " + every + " 1 " + every + " " + cols + " file " + lammps_files::record +
       " format \" %.17g\" title1 \"# total contact force of the grains on the rod [N], rod displacement [m], "
       "grain kinetic energy [J], sum of grain-rod normal forces [N] and their number\" " +
       title2 + "\n";
  d += "fix reclast all ave/time 1 1 ${steps} " + cols + " file " + lammps_files::record_last +
       " format \" %.17g\" title1 \"# the last step\" " + title2 + "\n";
  d += "variable dumpnext equal " + next_dump(scenario::dump_interval(s)) + "\n";
  d += "dump traj all custom 1 " + std::string(lammps_files::dump) +
       " id type radius x y z vx vy vz f_fall[1] f_fall[2] f_fall[3] c_stress[1] c_stress[2] c_stress[3] "
       "c_stress[4] c_stress[5] c_stress[6]\n";
  d += "dump_modify traj every v_dumpnext first yes sort id format float %.17g\n";
  d += contact_output(s, rod_zone_radius, outputs);
  d += "thermo " + std::to_string(std::max<long long>(1000, v.integer("output.sample_every"))) + "\n";
  d += "thermo_style custom step atoms v_dz v_rfz v_ke cpu\nthermo_modify norm no flush yes\n";
  d += "print \"RODPULL: withdrawal_start ${steps} $(count(grains)) $(count(rod))\"\n";
  d += "run ${steps}\n";
  d += "print \"RODPULL: withdrawal_done $(step)\"\n";
  return d;
}

}  // namespace

DeckOutputs deck_outputs(const scenario::Scenario& s, DeckDiagnostics diagnostics) {
  const auto field_every = static_cast<std::uint64_t>(s.values.integer("measure.field_every"));
  const auto sample_every = static_cast<std::uint64_t>(s.values.integer("output.sample_every"));
  if (diagnostics == DeckDiagnostics::full) return {field_every, 1};
  // A field frame (every atom and pair, as text) costs about 60 time steps (measured on the
  // shared 3,248-grain bed, bench/run_export_deck.sh): at most kStandardFieldFrames of them, on
  // rodpull's own field steps.
  const std::uint64_t per_frame = (s.withdrawal_steps + kStandardFieldFrames - 1) / kStandardFieldFrames;
  const std::uint64_t multiple = std::max<std::uint64_t>(1, (per_frame + field_every - 1) / field_every);
  return {multiple * field_every, std::max<std::uint64_t>(1, sample_every)};
}

std::string lammps_experiment_deck(const scenario::Scenario& s, bool prepare, double rod_zone_radius,
                                   const DeckOutputs& outputs) {
  if (s.force_control)
    throw InputError(
        s.source +
        ": key 'withdrawal.mode' = \"force\" cannot be exported to LAMMPS: the creep meter advances the "
        "rod only while the measured withdrawal force is below R t, so the rod's path depends on the force history, "
        "and LAMMPS's fix move prescribes the motion as a function of time only. Exporting a constant-speed pull "
        "instead would be a different experiment; use withdrawal.mode = \"speed\"");
  if (prepare && s.gas.enabled())
    throw InputError(s.source +
                     ": keys 'gas.*' cannot be exported with the preparation (the gas flows only during the "
                     "withdrawal, whose fixes the deck defines with the preparation's); export the withdrawal from a "
                     "prepared bed instead (export-lammps --bed)");
  if (prepare && s.values.real("preparation.gas_velocity_over_umf") > 0.0)
    throw InputError(fmt::format(
        "{}: key 'preparation.gas_velocity_over_umf' = {:.6g} cannot be exported with the preparation: the deck's "
        "deposition has no gas; prepare the bed with rodpull and export the withdrawal from it (export-lammps --bed), "
        "or set it to 0",
        s.source, s.values.real("preparation.gas_velocity_over_umf")));
  if (prepare && s.vibration.enabled())
    throw InputError(s.source +
                     ": keys 'vibration.*' cannot be exported with the preparation: the walls of the prepared bed "
                     "would have to be defined anew to wiggle from the withdrawal on, which loses their contacts' "
                     "history; export the withdrawal from a prepared bed instead (export-lammps --bed)");
  // A vibrated container: both walls wiggle from the deck's first step, the withdrawal's.
  const std::string wiggle = lammps_wiggle(s.vibration, 0, s.withdrawal_steps, s.source + ": keys 'vibration.*'");
  std::string d;
  d += "# LAMMPS deck written by rodpull export-lammps: the scenario " + s.source + "\n";
  d += "# (physics: docs/physics.md §1, the same as rodpull's engine).\n";
  d += prepare ? "# It prepares the bed from rodpull's poured grains (" + std::string(lammps_files::initial) +
                     ") as rodpull's `prepare` does, writes " + lammps_files::prepared + ", then withdraws the rod.\n"
               : "# It withdraws the rod from the bed " + std::string(lammps_files::bed) + ".\n";
  d += "# Run in this directory:   lmp -in in.rodpull [-var steps N]\n";
  d += "#                or:       mpirun -np P lmp -in in.rodpull [-var steps N]\n";
  d += "# then:                    rodpull import-lammps THIS_DIRECTORY --out RUN_DIRECTORY\n";
  d += "# steps: withdrawal steps (default: the scenario's withdrawal, rest steps included).\n";
  d += "variable steps index " + std::to_string(s.withdrawal_steps) + "\n";
  d += "units si\natom_style sphere\natom_modify map array\nboundary f f f\n";
  d += "newton off\ncomm_modify vel yes\nprocessors * * 1\n";
  d += "read_data " + std::string(prepare ? lammps_files::initial : lammps_files::bed) + "\n";
  d += "group grains type 1\ngroup rod type 2\n";
  d += "print \"RODPULL: deck " + std::string(prepare ? "scenario" : "bed") + "\"\n";
  if (prepare) {
    d += preparation(s);
  } else {
    d += interactions(s, s.contact.mu, s.dt, s.skin, wiggle);
    // After the walls and gravity, before store/force: the rod's recorded force is unchanged.
    if (s.gas.enabled()) d += gas_drag_fixes(s.gas);
    d += rod_fixes(s);
  }
  d += withdrawal(s, rod_zone_radius, outputs);
  return d;
}

}  // namespace rodpull::io
