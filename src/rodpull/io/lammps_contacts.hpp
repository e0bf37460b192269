#pragma once
/// \file The contact forces of a LAMMPS withdrawal (the per-contact dumps of an exported deck,
/// lammps_experiment.hpp) as rodpull's stress code takes them (measure::ContactForces).
///
/// A frame is a `dump custom` of atoms (id type radius x y z, each atom's total force f_fall[1..3]
/// from fix store/force, optionally the wall forces f_walls[2..4] and f_floor[2..4] of
/// `fix wall/gran ... contacts` and v_strace, the trace of compute stress/atom) and a `dump local`
/// of the touching pairs at the same step (patom1 patom2 and the signed normal force
/// `compute pair/local force`). Pressure needs only the normal part of each contact force: the
/// tangential force lies in the tangent plane and drops out of tr(f (x) r) (Eq. 3).
///
/// Timing of the velocities (the one convention to undo). LAMMPS evaluates the pair forces in
/// the force pass with the half-step velocities v(t - dt/2) + f(t) dt / (2m), but `compute
/// pair/local` calls pair single() at the end of the step, after fix nve/sphere's second half
/// kick: its damping term sees v(t) = that velocity + f(t) dt / (2m). The normal force of the
/// step is therefore
///     F_n = F_n(single) + sqrt(delta R_i R_j / (R_i + R_j)) m_eff gamma_n (dv_i - dv_j) . n,
///     dv = f dt / (2 m) for an integrated grain, 0 for the rod (fix move sets its velocity),
/// with n = (x_i - x_j)/r and m_eff as pair gran (m_grain against a frozen rod). At step 0 (the
/// setup, no kick) dv = 0. The wall forces of fix wall/gran are stored in its force pass: exact.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "rodpull/core/particles.hpp"
#include "rodpull/measure/stress.hpp"

namespace rodpull::io {

/// What the half-step correction needs: the law's normal damping, the time step and the rod's m_eff rule.
struct LammpsContactLaw {
  double gamma_n = 0.0;     ///< pair gran gamma_n [1/(m s)]
  double dt = 0.0;          ///< [s]
  bool rod_frozen = true;   ///< fix freeze on the rod: m_eff = m_grain in grain-rod contacts
};

/// One state of the withdrawal with its contact forces.
struct ContactFrame {
  std::uint64_t step = 0;                 ///< LAMMPS step (from the withdrawal's start)
  const ParticleStore* particles = nullptr;  ///< the bed's particles at this step (bed order)
  measure::ContactForces contacts;        ///< indices into *particles; walls empty when not dumped
  std::vector<std::uint8_t> present;      ///< per particle: 1 when the atom dump holds it
  /// LAMMPS's own pressure of each dumped atom from stress/atom (equal split, no walls, no
  /// kinetic term) [Pa]; empty when the dump has no v_strace.
  std::vector<double> lammps_pressure;
  double max_correction = 0.0;            ///< largest |dF_n| / max |F_n| of the half-step correction
};

/// Calls `on_frame` for each step of `atoms` and `pairs` (the two dumps must hold the same steps,
/// in order). `bed` is the state before the withdrawal in rodpull ids (LAMMPS id - `id_shift`),
/// with masses; a frame's atoms take their positions and forces from the dump, the others keep
/// their last dumped (or the bed's) and are marked absent in `present`. `field_dumps`: the atom
/// dump carries the wall forces and v_strace (lammps_files::field_atoms); otherwise it has
/// neither (lammps_files::rod_atoms). `rod_dz(step)`, when given, places the rod spheres at their
/// bed position + (0, 0, dz) (a dump of grains only); otherwise the dump must hold the rod.
/// Throws InputError naming the file for a missing column, an unknown atom, a pair whose atom is
/// not in the frame, or dumps whose steps differ.
std::size_t for_each_contact_frame(const std::filesystem::path& atoms, const std::filesystem::path& pairs,
                                   const ParticleStore& bed, ParticleId id_shift, const LammpsContactLaw& law,
                                   bool field_dumps, const std::function<double(std::uint64_t)>& rod_dz,
                                   const std::function<void(const ContactFrame&)>& on_frame);

}  // namespace rodpull::io
