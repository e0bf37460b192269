#include "rodpull/engine/pair_forces.hpp"

#include <cmath>

// Compiled with -ffp-contract=off -fno-math-errno -fno-trapping-math (src/rodpull/CMakeLists.txt):
// no fused multiply-adds, so every clone rounds as hertz_history does; sqrt without errno and
// selects free to compute both sides, so that the loop vectorises.

namespace rodpull {

namespace {

/// Pairs are processed in blocks whose history and results live in local arrays of one
/// component each: the vector loop then loads and stores them contiguously, where strided
/// (x, y, z) storage would need scatter instructions, which are slow.
constexpr std::size_t kBlock = 64;
struct Block {
  alignas(64) double sx[kBlock], sy[kBlock], sz[kBlock];
  alignas(64) double fx[kBlock], fy[kBlock], fz[kBlock];
  alignas(64) double tx[kBlock], ty[kBlock], tz[kBlock];
};

/// One contact's kinematics, as hertz_history takes them.
struct LaneIn {
  double dx, dy, dz, r, overlap, r_eff, vrx, vry, vrz, wsx, wsy, wsz, m_eff;
};
struct LaneOut {
  double sx, sy, sz, fx, fy, fz, tx, ty, tz;
};

/// hertz_history for one lane, branch-free: each statement mirrors it term by term (same
/// operands, same order of operations) and its branches become selects. History in and out
/// through o.sx..sz.
template <bool Update>
[[gnu::always_inline]] inline void contact_lane(const LaneIn& c, const ContactParams& p, double dt, LaneOut& o) {
  const double dx = c.dx, dy = c.dy, dz = c.dz, r = c.r;
  const double rinv = 1.0 / r;
  const double rsqinv = rinv * rinv;
  const double vnnr = c.vrx * dx + c.vry * dy + c.vrz * dz;
  const double vn_scale = vnnr * rsqinv;
  const double vtx = c.vrx - dx * vn_scale, vty = c.vry - dy * vn_scale, vtz = c.vrz - dz * vn_scale;
  const double wrx = c.wsx * rinv, wry = c.wsy * rinv, wrz = c.wsz * rinv;

  const double damp = c.m_eff * p.gamma_n * vnnr * rsqinv;
  const double polyhertz = std::sqrt(c.overlap * c.r_eff);
  const double ccel = (p.k_n * c.overlap * rinv - damp) * polyhertz;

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

/// A lane out of contact: no force, and the history a lost contact leaves.
[[gnu::always_inline]] inline void keep_if(bool touching, LaneOut& o) {
  o.sx = touching ? o.sx : 0.0;
  o.sy = touching ? o.sy : 0.0;
  o.sz = touching ? o.sz : 0.0;
  o.fx = touching ? o.fx : 0.0;
  o.fy = touching ? o.fy : 0.0;
  o.fz = touching ? o.fz : 0.0;
  o.tx = touching ? o.tx : 0.0;
  o.ty = touching ? o.ty : 0.0;
  o.tz = touching ? o.tz : 0.0;
}

template <bool Update>
[[gnu::always_inline]] inline void pair_body(const PairPass& pp, std::size_t k, Block& blk, std::size_t b) {
  const std::uint32_t i = pp.first[k], j = pp.second[k];
  const Vec3 xi = pp.x[i], xj = pp.x[j];
  LaneIn c;
  c.dx = xi.x - xj.x;
  c.dy = xi.y - xj.y;
  c.dz = xi.z - xj.z;
  const double rsq = c.dx * c.dx + c.dy * c.dy + c.dz * c.dz;
  const double ri = pp.radius[i], rj = pp.radius[j];
  const double radsum = ri + rj;
  const bool touching = rsq < radsum * radsum;
  c.r = std::sqrt(rsq);
  // Lanes out of contact compute on a zero overlap (no NaN from the square root); their results
  // are discarded at the end.
  c.overlap = touching ? radsum - c.r : 0.0;
  c.r_eff = pp.r_eff[k];
  c.m_eff = pp.m_eff[k];
  const Vec3 vi = pp.v[i], vj = pp.v[j];
  c.vrx = vi.x - vj.x;
  c.vry = vi.y - vj.y;
  c.vrz = vi.z - vj.z;
  const Vec3 oi = pp.omega[i], oj = pp.omega[j];
  c.wsx = oi.x * ri + oj.x * rj;
  c.wsy = oi.y * ri + oj.y * rj;
  c.wsz = oi.z * ri + oj.z * rj;

  LaneOut o;
  o.sx = blk.sx[b];
  o.sy = blk.sy[b];
  o.sz = blk.sz[b];
  contact_lane<Update>(c, pp.law, pp.dt, o);
  keep_if(touching, o);
  blk.sx[b] = o.sx;
  blk.sy[b] = o.sy;
  blk.sz[b] = o.sz;
  blk.fx[b] = o.fx;
  blk.fy[b] = o.fy;
  blk.fz[b] = o.fz;
  blk.tx[b] = o.tx;
  blk.ty[b] = o.ty;
  blk.tz[b] = o.tz;
}

template <bool Update>
[[gnu::always_inline]] inline void pair_loop(const PairPass& pp, std::size_t begin, std::size_t end) {
  Block blk;
  for (std::size_t k0 = begin; k0 < end; k0 += kBlock) {
    const std::size_t nb = end - k0 < kBlock ? end - k0 : kBlock;
    for (std::size_t b = 0; b < nb; ++b) {
      const Vec3& s = pp.shear[k0 + b];
      blk.sx[b] = s.x;
      blk.sy[b] = s.y;
      blk.sz[b] = s.z;
    }
#pragma omp simd
    for (std::size_t b = 0; b < nb; ++b) pair_body<Update>(pp, k0 + b, blk, b);
    for (std::size_t b = 0; b < nb; ++b) {
      pp.shear[k0 + b] = {blk.sx[b], blk.sy[b], blk.sz[b]};
      pp.force[k0 + b] = {blk.fx[b], blk.fy[b], blk.fz[b]};
      pp.n_cross_ft[k0 + b] = {blk.tx[b], blk.ty[b], blk.tz[b]};
    }
  }
}

[[gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
void pairs_stepping(const PairPass& pp, std::size_t begin, std::size_t end) {
  pair_loop<true>(pp, begin, end);
}

[[gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
void pairs_setup(const PairPass& pp, std::size_t begin, std::size_t end) {
  pair_loop<false>(pp, begin, end);
}

}  // namespace

void evaluate_pairs(const PairPass& pass, std::size_t begin, std::size_t end, bool update) {
  if (update)
    pairs_stepping(pass, begin, end);
  else
    pairs_setup(pass, begin, end);
}

}  // namespace rodpull
