#pragma once
/// \file The paper's contact law, Eqs. (1)-(2): LAMMPS `gran/hertz/history` (physics.md §1.2-1.5),
/// for sphere-sphere pairs and for the container walls (physics.md §1.8).
///
/// Kept as pure inline functions of the contact's kinematics: the walls, the tests and the
/// vectorised pair pass (engine/pair_forces.cpp, which repeats this body branch-free and is
/// tested against it bit for bit) rest on this one. The arithmetic follows the
/// order of docs/physics.md §1's formulas (ccel = h (Kn delta/r - m_eff gamma_n v_nn/r^2), force = del*ccel)
/// so that comparisons with LAMMPS hold to rounding.
#include <cmath>

#include "rodpull/core/vec3.hpp"

namespace rodpull {

/// Coefficients of the Hertz-with-history law, SI.
struct ContactParams {
  double k_n = 0.0;      ///< normal stiffness [Pa] (plays (4/3)E*)
  double k_t = 0.0;      ///< tangential stiffness [Pa]
  double gamma_n = 0.0;  ///< normal damping [1/(m s)]
  double gamma_t = 0.0;  ///< tangential damping [1/(m s)]; 0 when dampflag = 0
  double mu = 0.0;       ///< Coulomb coefficient
};

/// Result of one contact evaluation: the force on particle i, and n x F_t from which each
/// partner's torque follows as -R n x F_t (physics.md §1.5: both partners get the same sign).
struct ContactForce {
  Vec3 force;
  Vec3 n_cross_ft;
};

/// The normal part of the law as LAMMPS forms it: F_n = ccel del, with
///   ccel = (k_n delta / r - m_eff gamma_n v_n.del / r^2) sqrt(delta R_eff),
/// damping included (physics.md §1.2). rinv = 1/r, rsqinv = 1/r^2; vnnr = v_rel . del.
inline double hertz_normal_ccel(double rinv, double rsqinv, double overlap, double r_eff, double vnnr, double m_eff,
                                const ContactParams& p) {
  const double damp = m_eff * p.gamma_n * vnnr * rsqinv;
  const double polyhertz = std::sqrt(overlap * r_eff);
  return (p.k_n * overlap * rinv - damp) * polyhertz;
}

/// Core of the law, shared by pairs and walls.
///   del      x_i - x_partner(contact point for a wall), |del| = r > 0
///   overlap  delta > 0
///   r_eff    effective radius in the sqrt(delta R_eff) prefactor
///   v_rel    v_i - v_partner
///   w_sum    R_i omega_i + R_j omega_j (the wall contributes nothing)
///   shear    tangential history, updated in place
///   update   false at a setup evaluation: history neither accumulated nor projected (LAMMPS)
inline ContactForce hertz_history(const Vec3& del, double r, double overlap, double r_eff, const Vec3& v_rel,
                                  const Vec3& w_sum, double m_eff, Vec3& shear, const ContactParams& p, double dt,
                                  bool update) {
  const double rinv = 1.0 / r;
  const double rsqinv = rinv * rinv;

  const double vnnr = dot(v_rel, del);
  const Vec3 vt = v_rel - (vnnr * rsqinv) * del;
  const Vec3 wr = rinv * w_sum;

  const double polyhertz = std::sqrt(overlap * r_eff);
  const double ccel = hertz_normal_ccel(rinv, rsqinv, overlap, r_eff, vnnr, m_eff, p);

  // Contact-point tangential velocity; lever arms are the full radii (physics.md §1.3).
  const Vec3 vtr = vt - cross(wr, del);

  if (update) shear += dt * vtr;
  const double shrmag = norm(shear);
  if (update) {
    // A projection, not a rotation: |s| shrinks when the normal turns (physics.md §1.4 step 3).
    const double rsht = dot(shear, del) * rsqinv;
    shear -= rsht * del;
  }

  const double damp_t = m_eff * p.gamma_t;
  Vec3 fs = -polyhertz * (p.k_t * shear + damp_t * vtr);

  const double fs_mag = norm(fs);
  const double fn_cap = p.mu * std::fabs(ccel * r);  // |F_n| with damping included
  if (fs_mag > fn_cap) {
    if (shrmag != 0.0) {
      const double ratio = fn_cap / fs_mag;
      const Vec3 dash = (damp_t / p.k_t) * vtr;
      shear = ratio * (shear + dash) - dash;
      fs *= ratio;
    } else {
      fs = {};
    }
  }

  return {ccel * del + fs, rinv * cross(del, fs)};
}

/// Effective mass of a pair (physics.md §1.6). A kinematic partner counted as infinitely heavy
/// (LAMMPS `fix freeze`) leaves the other particle's mass.
inline double effective_mass(double m_i, double m_j, bool infinite_i, bool infinite_j) {
  if (infinite_j) return m_i;
  if (infinite_i) return m_j;
  return m_i * m_j / (m_i + m_j);
}

}  // namespace rodpull
