#pragma once
/// \file The contact forces of a LAMMPS withdrawal (the per-contact dumps of an exported deck,
/// experiment.hpp) as rodpull's stress code takes them (measure::ContactForces).
///
/// A frame is a `dump custom` of atoms (id type radius x y z vx vy vz, each atom's total force
/// f_fall[1..3] from fix store/force, optionally the wall forces f_walls[2..4] and f_floor[2..4]
/// of `fix wall/gran ... contacts` and v_strace, the trace of compute stress/atom) and a `dump
/// local` of the touching pairs at the same step (`compute property/local patom1 patom2 cutoff
/// radius`). Pressure needs only the normal part of each contact force: the tangential force lies
/// in the tangent plane and drops out of tr(f (x) r) (Eq. 3).
///
/// Normal forces are those of the step's force pass, evaluated from the dumped state by pair
/// gran/hertz/history's normal law (physics.md §1.2):
///     F_n = sqrt(delta R_i R_j / (R_i + R_j)) (Kn delta - m_eff gamma_n (v_i - v_j) . n),
/// n = (x_i - x_j)/r, m_eff as pair gran (m_grain against a frozen rod sphere), with the
/// velocities the force pass saw: v - f dt / (2m) for an integrated grain (the dump is written
/// after fix nve/sphere's second half kick), the rod's as dumped or as prescribed (fix move sets
/// it), and the dumped ones at step 0 (the setup has no kick). LAMMPS offers no per-contact
/// force of the force pass: `compute pair/local` calls pair single() at the end of the step, with
/// full-step velocities for owned atoms but half-step ones for ghosts (forward communication
/// happens before the force pass), so its damping term depends on the domain decomposition.
/// The import checks the result against LAMMPS's own stress/atom of the same step, which sums
/// the force pass's forces. Wall forces are those fix wall/gran stored in its force pass.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "rodpull/core/particles.hpp"
#include "rodpull/measure/stress.hpp"

namespace rodpull::io {

/// The normal law of pair gran/hertz/history and what the force pass's velocities need.
struct LammpsContactLaw {
  double k_n = 0.0;        ///< pair gran Kn [Pa]
  double gamma_n = 0.0;    ///< pair gran gamma_n [1/(m s)]
  double dt = 0.0;         ///< [s]
  bool rod_frozen = true;  ///< fix freeze on the rod: m_eff = m_grain in grain-rod contacts
};

/// Where the rod is in a frame whose dump holds no rod spheres: displacement from the bed [m]
/// and velocity [m/s], both along z.
struct RodPlacement {
  double dz = 0.0, vz = 0.0;
};

/// One state of the withdrawal with its contact forces.
struct ContactFrame {
  std::uint64_t step = 0;                    ///< LAMMPS step (from the withdrawal's start)
  const ParticleStore* particles = nullptr;  ///< the bed's particles at this step (bed order)
  measure::ContactForces contacts;           ///< indices into *particles; walls empty when not dumped
  std::vector<std::uint8_t> present;         ///< per particle: 1 when the atom dump holds it
  /// LAMMPS's own pressure of each dumped atom from stress/atom (equal split, no walls, no
  /// kinetic term) [Pa]; empty when the dump has no v_strace.
  std::vector<double> lammps_pressure;
  /// Largest |F_n(end-of-step velocities) - F_n| / max |F_n|: what taking the dumped velocities
  /// as they are would have cost (0 at step 0).
  double max_half_step_effect = 0.0;
};

/// Calls `on_frame` for each step of `atoms` and `pairs` (the two dumps must hold the same steps,
/// in order). `bed` is the state before the withdrawal in rodpull ids (LAMMPS id - `id_shift`),
/// with masses; a frame's atoms take their positions and forces from the dump, the others keep
/// their last dumped (or the bed's) and are marked absent in `present`. `field_dumps`: the atom
/// dump carries the wall forces and v_strace (lammps_files::field_atoms); otherwise it has
/// neither (lammps_files::rod_atoms). `rod(step)`, when given, places the rod spheres at their
/// bed position + (0, 0, dz) with velocity (0, 0, vz) (a dump of grains only); otherwise the dump
/// must hold the rod.
/// Throws InputError naming the file for a missing column, an unknown atom, a pair whose atom is
/// not in the frame, or dumps whose steps differ.
std::size_t for_each_contact_frame(const std::filesystem::path& atoms, const std::filesystem::path& pairs,
                                   const ParticleStore& bed, ParticleId id_shift, const LammpsContactLaw& law,
                                   bool field_dumps, const std::function<RodPlacement(std::uint64_t)>& rod,
                                   const std::function<void(const ContactFrame&)>& on_frame);

}  // namespace rodpull::io
