#pragma once
/// \file The paper's contact law, Eqs. (1)-(2): LAMMPS `gran/hertz/history` (physics.md §1.2-1.5),
/// for sphere-sphere pairs and for the container walls (physics.md §1.8).
///
/// Kept as pure inline functions of the contact's kinematics, written once (hertz_lane): the
/// walls, the tests, the LAMMPS import (its normal part) and the vectorised pair and wall
/// passes (engine/pair_forces.cpp) all call it. The arithmetic follows the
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

/// One contact's kinematics for hertz_lane: del = (dx, dy, dz) with |del| = r, the overlap, R_eff,
/// v_rel = (vrx, vry, vrz), w_sum = (wsx, wsy, wsz) and m_eff, as hertz_history takes them.
struct LaneContact {
  double dx, dy, dz, r, overlap, r_eff, vrx, vry, vrz, wsx, wsy, wsz, m_eff;
};
/// Its results: the history s (in and out), the force on i and n x F_t.
struct LaneResult {
  double sx, sy, sz, fx, fy, fz, tx, ty, tz;
};

/// The law, written once: branch-free, one contact per call, so that the same statements serve a
/// scalar call (hertz_history, the walls) and the vector lanes of engine/pair_forces.cpp, which
/// call it inside `omp simd` loops where the compiler turns its selects into blends. Update
/// false: a setup evaluation (history neither accumulated nor projected, as LAMMPS). History in
/// and out through o.sx..sz.
template <bool Update>
[[gnu::always_inline]] inline void hertz_lane(const LaneContact& c, const ContactParams& p, double dt, LaneResult& o) {
  const double dx = c.dx, dy = c.dy, dz = c.dz, r = c.r;
  const double rinv = 1.0 / r;
  const double rsqinv = rinv * rinv;
  const double vnnr = c.vrx * dx + c.vry * dy + c.vrz * dz;
  const double vn_scale = vnnr * rsqinv;
  const double vtx = c.vrx - dx * vn_scale, vty = c.vry - dy * vn_scale, vtz = c.vrz - dz * vn_scale;
  const double wrx = c.wsx * rinv, wry = c.wsy * rinv, wrz = c.wsz * rinv;

  const double polyhertz = std::sqrt(c.overlap * c.r_eff);
  const double ccel = hertz_normal_ccel(rinv, rsqinv, c.overlap, c.r_eff, vnnr, c.m_eff, p);

  const double vtrx = vtx - (wry * dz - wrz * dy);
  const double vtry = vty - (wrz * dx - wrx * dz);
  const double vtrz = vtz - (wrx * dy - wry * dx);

  double sx = o.sx, sy = o.sy, sz = o.sz;
  if constexpr (Update) {
    sx += vtrx * dt;
    sy += vtry * dt;
    sz += vtrz * dt;
  }
  // hertz_history tests |s| != 0; the squared length is zero exactly when its square root is, so
  // the test needs no square root.
  const double shrmag2 = sx * sx + sy * sy + sz * sz;
  if constexpr (Update) {
    const double rsht = (sx * dx + sy * dy + sz * dz) * rsqinv;
    sx -= dx * rsht;
    sy -= dy * rsht;
    sz -= dz * rsht;
  }

  const double damp_t = c.m_eff * p.gamma_t;
  const double minus_ph = -polyhertz;
  double fsx = (sx * p.k_t + vtrx * damp_t) * minus_ph;
  double fsy = (sy * p.k_t + vtry * damp_t) * minus_ph;
  double fsz = (sz * p.k_t + vtrz * damp_t) * minus_ph;

  const double fs_mag = std::sqrt(fsx * fsx + fsy * fsy + fsz * fsz);
  const double fn_cap = p.mu * std::fabs(ccel * r);
  const bool slide = fs_mag > fn_cap;
  const bool rescale = slide && shrmag2 != 0.0;
  const double ratio = fn_cap / fs_mag;
  const double dash_scale = damp_t / p.k_t;
  const double dashx = vtrx * dash_scale, dashy = vtry * dash_scale, dashz = vtrz * dash_scale;
  o.sx = rescale ? (sx + dashx) * ratio - dashx : sx;
  o.sy = rescale ? (sy + dashy) * ratio - dashy : sy;
  o.sz = rescale ? (sz + dashz) * ratio - dashz : sz;
  fsx = slide ? (rescale ? fsx * ratio : 0.0) : fsx;
  fsy = slide ? (rescale ? fsy * ratio : 0.0) : fsy;
  fsz = slide ? (rescale ? fsz * ratio : 0.0) : fsz;

  o.fx = dx * ccel + fsx;
  o.fy = dy * ccel + fsy;
  o.fz = dz * ccel + fsz;
  o.tx = (dy * fsz - dz * fsy) * rinv;
  o.ty = (dz * fsx - dx * fsz) * rinv;
  o.tz = (dx * fsy - dy * fsx) * rinv;
}

/// The law for one contact in vectors, shared by pairs and walls (hertz_lane's statements).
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
  const LaneContact c{del.x,   del.y,   del.z,   r,       overlap, r_eff, v_rel.x,
                      v_rel.y, v_rel.z, w_sum.x, w_sum.y, w_sum.z, m_eff};
  LaneResult o{shear.x, shear.y, shear.z, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  if (update)
    hertz_lane<true>(c, p, dt, o);
  else
    hertz_lane<false>(c, p, dt, o);
  shear = {o.sx, o.sy, o.sz};
  return {{o.fx, o.fy, o.fz}, {o.tx, o.ty, o.tz}};
}

/// Effective mass of a pair (physics.md §1.6). A kinematic partner counted as infinitely heavy
/// (LAMMPS `fix freeze`) leaves the other particle's mass.
inline double effective_mass(double m_i, double m_j, bool infinite_i, bool infinite_j) {
  if (infinite_j) return m_i;
  if (infinite_i) return m_j;
  return m_i * m_j / (m_i + m_j);
}

}  // namespace rodpull
