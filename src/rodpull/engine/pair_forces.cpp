#include "rodpull/engine/pair_forces.hpp"

#include <cmath>

// Compiled with -ffp-contract=off -fno-math-errno (src/rodpull/CMakeLists.txt): no fused
// multiply-adds, so every clone rounds as hertz_history does, and sqrt without errno so that
// it vectorises.

namespace rodpull {

namespace {

/// One pair, branch-free. Each statement mirrors hertz_history term by term (same operands, same
/// order of operations); its branches become selects.
/// Pairs are processed in blocks whose history and results live in local arrays of one
/// component each: the vector loop then loads and stores them contiguously, where strided
/// (x, y, z) storage would need scatter instructions, which are slow.
constexpr std::size_t kBlock = 64;
struct Block {
  alignas(64) double sx[kBlock], sy[kBlock], sz[kBlock];
  alignas(64) double fx[kBlock], fy[kBlock], fz[kBlock];
  alignas(64) double tx[kBlock], ty[kBlock], tz[kBlock];
};

template <bool Update>
[[gnu::always_inline]] inline void pair_body(const PairPass& pp, std::size_t k, Block& blk, std::size_t b) {
  const ContactParams& p = pp.law;
  const std::uint32_t i = pp.first[k], j = pp.second[k];
  const Vec3 xi = pp.x[i], xj = pp.x[j];
  const double dx = xi.x - xj.x, dy = xi.y - xj.y, dz = xi.z - xj.z;
  const double rsq = dx * dx + dy * dy + dz * dz;
  const double ri = pp.radius[i], rj = pp.radius[j];
  const double radsum = ri + rj;
  const bool touching = rsq < radsum * radsum;

  const double r = std::sqrt(rsq);
  // Lanes out of contact compute on a zero overlap (no NaN from the square root); their results
  // are discarded at the end.
  const double overlap = touching ? radsum - r : 0.0;
  const double m_eff = pp.m_eff[k];

  const Vec3 vi = pp.v[i], vj = pp.v[j];
  const double vrx = vi.x - vj.x, vry = vi.y - vj.y, vrz = vi.z - vj.z;
  const Vec3 oi = pp.omega[i], oj = pp.omega[j];
  const double wsx = oi.x * ri + oj.x * rj;
  const double wsy = oi.y * ri + oj.y * rj;
  const double wsz = oi.z * ri + oj.z * rj;

  const double rinv = 1.0 / r;
  const double rsqinv = rinv * rinv;
  const double vnnr = vrx * dx + vry * dy + vrz * dz;
  const double vn_scale = vnnr * rsqinv;
  const double vtx = vrx - dx * vn_scale, vty = vry - dy * vn_scale, vtz = vrz - dz * vn_scale;
  const double wrx = wsx * rinv, wry = wsy * rinv, wrz = wsz * rinv;

  const double damp = m_eff * p.gamma_n * vnnr * rsqinv;
  const double polyhertz = std::sqrt(overlap * pp.r_eff[k]);
  const double ccel = (p.k_n * overlap * rinv - damp) * polyhertz;

  const double vtrx = vtx - (wry * dz - wrz * dy);
  const double vtry = vty - (wrz * dx - wrx * dz);
  const double vtrz = vtz - (wrx * dy - wry * dx);

  double sx = blk.sx[b], sy = blk.sy[b], sz = blk.sz[b];
  if constexpr (Update) {
    sx += vtrx * pp.dt;
    sy += vtry * pp.dt;
    sz += vtrz * pp.dt;
  }
  const double shrmag = std::sqrt(sx * sx + sy * sy + sz * sz);
  if constexpr (Update) {
    const double rsht = (sx * dx + sy * dy + sz * dz) * rsqinv;
    sx -= dx * rsht;
    sy -= dy * rsht;
    sz -= dz * rsht;
  }

  const double damp_t = m_eff * p.gamma_t;
  const double minus_ph = -polyhertz;
  double fsx = (sx * p.k_t + vtrx * damp_t) * minus_ph;
  double fsy = (sy * p.k_t + vtry * damp_t) * minus_ph;
  double fsz = (sz * p.k_t + vtrz * damp_t) * minus_ph;

  const double fs_mag = std::sqrt(fsx * fsx + fsy * fsy + fsz * fsz);
  const double fn_cap = p.mu * std::fabs(ccel * r);
  const bool slide = fs_mag > fn_cap;
  const bool rescale = slide && shrmag != 0.0;
  const double ratio = fn_cap / fs_mag;
  const double dash_scale = damp_t / p.k_t;
  const double dashx = vtrx * dash_scale, dashy = vtry * dash_scale, dashz = vtrz * dash_scale;
  sx = rescale ? (sx + dashx) * ratio - dashx : sx;
  sy = rescale ? (sy + dashy) * ratio - dashy : sy;
  sz = rescale ? (sz + dashz) * ratio - dashz : sz;
  fsx = slide ? (rescale ? fsx * ratio : 0.0) : fsx;
  fsy = slide ? (rescale ? fsy * ratio : 0.0) : fsy;
  fsz = slide ? (rescale ? fsz * ratio : 0.0) : fsz;

  const double fx = dx * ccel + fsx, fy = dy * ccel + fsy, fz = dz * ccel + fsz;
  const double tx = (dy * fsz - dz * fsy) * rinv;
  const double ty = (dz * fsx - dx * fsz) * rinv;
  const double tz = (dx * fsy - dy * fsx) * rinv;

  blk.sx[b] = touching ? sx : 0.0;
  blk.sy[b] = touching ? sy : 0.0;
  blk.sz[b] = touching ? sz : 0.0;
  blk.fx[b] = touching ? fx : 0.0;
  blk.fy[b] = touching ? fy : 0.0;
  blk.fz[b] = touching ? fz : 0.0;
  blk.tx[b] = touching ? tx : 0.0;
  blk.ty[b] = touching ? ty : 0.0;
  blk.tz[b] = touching ? tz : 0.0;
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
