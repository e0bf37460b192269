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

/// hertz_normal_ccel from its root polyhertz = sqrt(delta R_eff), which hertz_lane forms once.
inline double hertz_normal_ccel_from(double rinv, double rsqinv, double overlap, double polyhertz, double vnnr,
                                     double m_eff, const ContactParams& p) {
  const double damp = m_eff * p.gamma_n * vnnr * rsqinv;
  return (p.k_n * overlap * rinv - damp) * polyhertz;
}
/// The normal part of the law as LAMMPS forms it: F_n = ccel del, with
///   ccel = (k_n delta / r - m_eff gamma_n v_n.del / r^2) sqrt(delta R_eff),
/// damping included (physics.md §1.2). rinv = 1/r, rsqinv = 1/r^2; vnnr = v_rel . del.
inline double hertz_normal_ccel(double rinv, double rsqinv, double overlap, double r_eff, double vnnr, double m_eff,
                                const ContactParams& p) {
  return hertz_normal_ccel_from(rinv, rsqinv, overlap, std::sqrt(overlap * r_eff), vnnr, m_eff, p);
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

/// The law up to the Coulomb cap (hertz_lane's first half): the normal force's ccel, the
/// relative tangential velocity v_tr, the history accumulated and projected, and the trial
/// tangential force F_t = -(k_t s + m_eff gamma_t v_tr) sqrt(delta R_eff).
struct LaneTrial {
  double rinv, ccel, vtrx, vtry, vtrz, sx, sy, sz, shrmag2, damp_t, fsx, fsy, fsz;
};
/// The trial's two roots of the contact's geometry: 1/r and sqrt(delta R_eff).
struct LaneRoots {
  double rinv, polyhertz;
};
[[gnu::always_inline]] inline LaneRoots hertz_roots(const LaneContact& c) {
  return {1.0 / c.r, std::sqrt(c.overlap * c.r_eff)};
}
/// The law's first half from its roots (hertz_roots), which the pair pass forms in a loop of
/// their own.
template <bool Update>
[[gnu::always_inline]] inline void hertz_trial_from(const LaneContact& c, const LaneRoots& roots,
                                                    const ContactParams& p, double dt, double s_x, double s_y,
                                                    double s_z, LaneTrial& t) {
  const double dx = c.dx, dy = c.dy, dz = c.dz;
  const double rinv = roots.rinv, polyhertz = roots.polyhertz;
  const double rsqinv = rinv * rinv;
  const double vnnr = c.vrx * dx + c.vry * dy + c.vrz * dz;
  const double vn_scale = vnnr * rsqinv;
  const double vtx = c.vrx - dx * vn_scale, vty = c.vry - dy * vn_scale, vtz = c.vrz - dz * vn_scale;
  const double wrx = c.wsx * rinv, wry = c.wsy * rinv, wrz = c.wsz * rinv;

  t.rinv = rinv;
  t.ccel = hertz_normal_ccel_from(rinv, rsqinv, c.overlap, polyhertz, vnnr, c.m_eff, p);

  t.vtrx = vtx - (wry * dz - wrz * dy);
  t.vtry = vty - (wrz * dx - wrx * dz);
  t.vtrz = vtz - (wrx * dy - wry * dx);

  double sx = s_x, sy = s_y, sz = s_z;
  if constexpr (Update) {
    sx += t.vtrx * dt;
    sy += t.vtry * dt;
    sz += t.vtrz * dt;
  }
  // hertz_history tests |s| != 0; the squared length is zero exactly when its square root is, so
  // the test needs no square root.
  t.shrmag2 = sx * sx + sy * sy + sz * sz;
  if constexpr (Update) {
    const double rsht = (sx * dx + sy * dy + sz * dz) * rsqinv;
    sx -= dx * rsht;
    sy -= dy * rsht;
    sz -= dz * rsht;
  }
  t.sx = sx;
  t.sy = sy;
  t.sz = sz;

  t.damp_t = c.m_eff * p.gamma_t;
  const double minus_ph = -polyhertz;
  t.fsx = (sx * p.k_t + t.vtrx * t.damp_t) * minus_ph;
  t.fsy = (sy * p.k_t + t.vtry * t.damp_t) * minus_ph;
  t.fsz = (sz * p.k_t + t.vtrz * t.damp_t) * minus_ph;
}

/// hertz_lane's second half: the Coulomb cap on the trial force, then the results. Its inputs
/// are the trial and, of the contact, del = (dx, dy, dz) and r.
[[gnu::always_inline]] inline void hertz_cap(double dx, double dy, double dz, double r, const LaneTrial& t,
                                             const ContactParams& p, LaneResult& o) {
  const double fs_mag = std::sqrt(t.fsx * t.fsx + t.fsy * t.fsy + t.fsz * t.fsz);
  const double fn_cap = p.mu * std::fabs(t.ccel * r);
  const bool slide = fs_mag > fn_cap;
  const bool rescale = slide && t.shrmag2 != 0.0;
  const double ratio = fn_cap / fs_mag;
  const double dash_scale = t.damp_t / p.k_t;
  const double dashx = t.vtrx * dash_scale, dashy = t.vtry * dash_scale, dashz = t.vtrz * dash_scale;
  o.sx = rescale ? (t.sx + dashx) * ratio - dashx : t.sx;
  o.sy = rescale ? (t.sy + dashy) * ratio - dashy : t.sy;
  o.sz = rescale ? (t.sz + dashz) * ratio - dashz : t.sz;
  const double fsx = slide ? (rescale ? t.fsx * ratio : 0.0) : t.fsx;
  const double fsy = slide ? (rescale ? t.fsy * ratio : 0.0) : t.fsy;
  const double fsz = slide ? (rescale ? t.fsz * ratio : 0.0) : t.fsz;

  o.fx = dx * t.ccel + fsx;
  o.fy = dy * t.ccel + fsy;
  o.fz = dz * t.ccel + fsz;
  o.tx = (dy * fsz - dz * fsy) * t.rinv;
  o.ty = (dz * fsx - dx * fsz) * t.rinv;
  o.tz = (dx * fsy - dy * fsx) * t.rinv;
}

/// The law, written once: branch-free, one contact per call, so that the same statements serve a
/// scalar call (hertz_history, the walls) and the vector lanes of engine/pair_forces.cpp, which
/// call it inside `omp simd` loops where the compiler turns its selects into blends (the pair
/// pass runs its parts, hertz_roots, hertz_trial_from and hertz_cap, as three loops). Update false: a setup evaluation
/// (history neither accumulated nor projected, as LAMMPS). History in and out through o.sx..sz.
template <bool Update>
[[gnu::always_inline]] inline void hertz_lane(const LaneContact& c, const ContactParams& p, double dt, LaneResult& o) {
  LaneTrial t;
  hertz_trial_from<Update>(c, hertz_roots(c), p, dt, o.sx, o.sy, o.sz, t);
  hertz_cap(c.dx, c.dy, c.dz, c.r, t, p, o);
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
