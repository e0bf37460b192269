#include "rodpull/engine/pair_forces.hpp"

#include <algorithm>
#include <cmath>

#if defined(__x86_64__)
#include "rodpull/engine/avx512_lanes.hpp"
#endif

// Compiled with -ffp-contract=off -fno-math-errno -fno-trapping-math (src/rodpull/CMakeLists.txt):
// no fused multiply-adds, so every clone rounds as hertz_history does; sqrt without errno and
// selects free to compute both sides, so that the loop vectorises.

namespace rodpull {

namespace {

/// Pairs are processed in blocks whose inputs, history and results live in local arrays of one
/// component each: the vector loop then loads and stores them contiguously, where strided
/// (x, y, z) storage would need gathers and scatters, which are slow.
constexpr std::size_t kBlock = 64;
constexpr std::size_t kLanes = 8;  // one AVX-512 vector of doubles
/// How far ahead, in pairs, PairPass::prefetch asks for the pairs' history and effective masses:
/// a block ahead did best on the full bed (bench/ENGINE.md, "Measured choices"). The second
/// partners' rows are asked for up to the next block's largest second partner (PrefetchEdge).
constexpr std::size_t kPrefetch = 64;
constexpr std::size_t kCacheLine = 64;
/// What the law reads and writes on every lane, pairs and walls alike: relative velocity, the
/// R omega sum, history, force and n x F_t.
struct StagedLaw {
  alignas(64) double vx[kBlock], vy[kBlock], vz[kBlock], wx[kBlock], wy[kBlock], wz[kBlock];
  alignas(64) double sx[kBlock], sy[kBlock], sz[kBlock];
  alignas(64) double fx[kBlock], fy[kBlock], fz[kBlock];
  alignas(64) double tx[kBlock], ty[kBlock], tz[kBlock];
};
struct Block : StagedLaw {
  // Staged geometry: separation x_i - x_j, R_i + R_j, R_eff (v_i - v_j and R_i omega_i +
  // R_j omega_j in StagedLaw).
  alignas(64) double dx[kBlock], dy[kBlock], dz[kBlock], radsum[kBlock], r_eff[kBlock];
  // What the law's three loops hand on (pair_roots, pair_trial, pair_cap): |del|, whether the
  // pair touches (1 or 0), the overlap, the roots, and the trial (its history in sx, sy, sz).
  alignas(64) double r[kBlock], touching[kBlock], overlap[kBlock], polyhertz[kBlock];
  alignas(64) double rinv[kBlock], ccel[kBlock], vtrx[kBlock], vtry[kBlock], vtrz[kBlock], shrmag2[kBlock];
  alignas(64) double damp_t[kBlock], fsx[kBlock], fsy[kBlock], fsz[kBlock];
};

/// Staged inputs of one pair, in the operations and order of the scalar path (hertz_history and
/// its callers): R_eff = R_i R_j / (R_i + R_j).
[[gnu::always_inline]] inline void stage_pair(const PairPass& pp, std::size_t k, Block& blk, std::size_t b) {
  const PackedRow& xi = pp.position_radius[pp.first[k]];
  const PackedRow& xj = pp.position_radius[pp.second[k]];
  const PackedRow& vi = pp.velocity[pp.first[k]];
  const PackedRow& vj = pp.velocity[pp.second[k]];
  const PackedRow& wi = pp.spin[pp.first[k]];
  const PackedRow& wj = pp.spin[pp.second[k]];
  blk.dx[b] = xi.a - xj.a;
  blk.dy[b] = xi.b - xj.b;
  blk.dz[b] = xi.c - xj.c;
  blk.radsum[b] = xi.d + xj.d;
  blk.r_eff[b] = xi.d * xj.d / (xi.d + xj.d);
  blk.vx[b] = vi.a - vj.a;
  blk.vy[b] = vi.b - vj.b;
  blk.vz[b] = vi.c - vj.c;
  blk.wx[b] = wi.a * xi.d + wj.a * xj.d;
  blk.wy[b] = wi.b * xi.d + wj.b * xj.d;
  blk.wz[b] = wi.c * xi.d + wj.c * xj.d;
}

#if defined(__x86_64__)
// GCC 12's AVX-512 intrinsics pass _mm512_undefined_pd() as the unused merge source, which
// -Wuninitialized reports at every use (GCC bug 105593, fixed in GCC 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
/// Eight packed rows, picked by index, transposed into four vectors (one per row member).
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline void load_transposed(const PackedRow* rows,
                                                                         const std::uint32_t* idx, __m512d& a,
                                                                         __m512d& b, __m512d& c, __m512d& d) {
  // (A lambda would not inherit this function's target.)
#define RODPULL_ROW(l) _mm256_load_pd(&rows[idx[l]].a)
  const __m512d t0 = _mm512_insertf64x4(_mm512_zextpd256_pd512(RODPULL_ROW(0)), RODPULL_ROW(4), 1);
  const __m512d t1 = _mm512_insertf64x4(_mm512_zextpd256_pd512(RODPULL_ROW(1)), RODPULL_ROW(5), 1);
  const __m512d t2 = _mm512_insertf64x4(_mm512_zextpd256_pd512(RODPULL_ROW(2)), RODPULL_ROW(6), 1);
  const __m512d t3 = _mm512_insertf64x4(_mm512_zextpd256_pd512(RODPULL_ROW(3)), RODPULL_ROW(7), 1);
#undef RODPULL_ROW
  const __m512d u0 = _mm512_unpacklo_pd(t0, t1);  // a0 a1 c0 c1 a4 a5 c4 c5
  const __m512d u1 = _mm512_unpackhi_pd(t0, t1);  // b0 b1 d0 d1 b4 b5 d4 d5
  const __m512d u2 = _mm512_unpacklo_pd(t2, t3);  // a2 a3 c2 c3 a6 a7 c6 c7
  const __m512d u3 = _mm512_unpackhi_pd(t2, t3);  // b2 b3 d2 d3 b6 b7 d6 d7
  const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  a = _mm512_permutex2var_pd(u0, lo, u2);
  b = _mm512_permutex2var_pd(u1, lo, u3);
  c = _mm512_permutex2var_pd(u0, hi, u2);
  d = _mm512_permutex2var_pd(u1, hi, u3);
}

/// stage_pair for eight pairs at once, with the same operations lane by lane. Not inlined: the
/// loop that calls it is compiled for every target, and only this function needs AVX-512.
[[RODPULL_AVX512_TARGET]] void stage_lanes(const PairPass& pp, const std::uint32_t* fi, const std::uint32_t* si,
                                           Block& blk, std::size_t b) {
  __m512d xi, yi, zi, ri, xj, yj, zj, rj, unused;
  load_transposed(pp.position_radius, fi, xi, yi, zi, ri);
  load_transposed(pp.position_radius, si, xj, yj, zj, rj);
  _mm512_store_pd(blk.dx + b, _mm512_sub_pd(xi, xj));
  _mm512_store_pd(blk.dy + b, _mm512_sub_pd(yi, yj));
  _mm512_store_pd(blk.dz + b, _mm512_sub_pd(zi, zj));
  const __m512d sum = _mm512_add_pd(ri, rj);
  _mm512_store_pd(blk.radsum + b, sum);
  _mm512_store_pd(blk.r_eff + b, _mm512_div_pd(_mm512_mul_pd(ri, rj), sum));
  load_transposed(pp.velocity, fi, xi, yi, zi, unused);
  load_transposed(pp.velocity, si, xj, yj, zj, unused);
  _mm512_store_pd(blk.vx + b, _mm512_sub_pd(xi, xj));
  _mm512_store_pd(blk.vy + b, _mm512_sub_pd(yi, yj));
  _mm512_store_pd(blk.vz + b, _mm512_sub_pd(zi, zj));
  // R_i omega_i + R_j omega_j, as stage_pair.
  load_transposed(pp.spin, fi, xi, yi, zi, unused);
  load_transposed(pp.spin, si, xj, yj, zj, unused);
  _mm512_store_pd(blk.wx + b, _mm512_add_pd(_mm512_mul_pd(xi, ri), _mm512_mul_pd(xj, rj)));
  _mm512_store_pd(blk.wy + b, _mm512_add_pd(_mm512_mul_pd(yi, ri), _mm512_mul_pd(yj, rj)));
  _mm512_store_pd(blk.wz + b, _mm512_add_pd(_mm512_mul_pd(zi, ri), _mm512_mul_pd(zj, rj)));
}
/// sum_block for the AVX-512 body: each pair's results, transposed in registers into one
/// 64-byte row (F, n x F_t, 0, 0) the size of a PairSums, are added to the sums of its partners
/// in memory, pair by pair: -F and n x F_t to the second partner's, then F and n x F_t to the
/// first partner's. The same additions in the same order as sum_block (a - b is a + (-b) to the
/// bit), so the same bits; but one load, add and store of a whole row per partner, where
/// sum_block assembled each pair's results from scalars and restarted its running sum at each
/// new first partner behind a branch that the varying number of pairs made unpredictable (the
/// full bed: ~40 % of the pair pass's samples). The running sum restarts by a blend instead.
/// Inside: every partner of the block's pairs lies in [sum_lo, sum_hi), so no pair needs the
/// two tests of its partners (on 1 thread, every block).
template <bool Inside>
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline void sum_rows(const PairPass& pp, std::size_t k0, std::size_t nb,
                                                                  const Block& blk) {
  const std::size_t lo = pp.sum_lo, hi = pp.sum_hi;
  const SumsRing sums = pp.sums;  // a local: SumsRing
  const std::uint32_t* const first = pp.first + k0;
  const std::uint32_t* const second = pp.second + k0;
  // -F in the force's three doubles, n x F_t as it is: the second partner's row.
  const __m512d flip = _mm512_castsi512_pd(
      _mm512_setr_epi64(static_cast<long long>(0x8000000000000000ULL), static_cast<long long>(0x8000000000000000ULL),
                        static_cast<long long>(0x8000000000000000ULL), 0, 0, 0, 0, 0));
  // Picks of the 128-bit lanes of the unpacked pairs (fx fy | fz tx | ty tz | 0 0) for the
  // rows of lanes 2m and 2m+1: u = (t0[m], t2[m]) then row = (u, t4[m]), its last two zero.
  const __m512i pick01[4] = {_mm512_setr_epi64(0, 1, 8, 9, 0, 1, 8, 9), _mm512_setr_epi64(2, 3, 10, 11, 2, 3, 10, 11),
                             _mm512_setr_epi64(4, 5, 12, 13, 4, 5, 12, 13),
                             _mm512_setr_epi64(6, 7, 14, 15, 6, 7, 14, 15)};
  const __m512i pick2[4] = {_mm512_setr_epi64(0, 1, 2, 3, 8, 9, 8, 9), _mm512_setr_epi64(0, 1, 2, 3, 10, 11, 10, 11),
                            _mm512_setr_epi64(0, 1, 2, 3, 12, 13, 12, 13),
                            _mm512_setr_epi64(0, 1, 2, 3, 14, 15, 14, 15)};
  alignas(64) PairSums spare{};
  std::uint32_t previous = ~std::uint32_t{0};
  __m512d run = _mm512_setzero_pd();
  for (std::size_t b = 0; b < nb; b += kLanes) {
    const __m512d fx = _mm512_load_pd(blk.fx + b), fy = _mm512_load_pd(blk.fy + b), fz = _mm512_load_pd(blk.fz + b);
    const __m512d tx = _mm512_load_pd(blk.tx + b), ty = _mm512_load_pd(blk.ty + b), tz = _mm512_load_pd(blk.tz + b);
    const __m512d even01 = _mm512_unpacklo_pd(fx, fy), odd01 = _mm512_unpackhi_pd(fx, fy);
    const __m512d even23 = _mm512_unpacklo_pd(fz, tx), odd23 = _mm512_unpackhi_pd(fz, tx);
    const __m512d even45 = _mm512_unpacklo_pd(ty, tz), odd45 = _mm512_unpackhi_pd(ty, tz);
    __m512d row[kLanes];
    for (std::size_t m = 0; m < kLanes / 2; ++m) {
      row[2 * m] =
          _mm512_maskz_permutex2var_pd(0x3F, _mm512_permutex2var_pd(even01, pick01[m], even23), pick2[m], even45);
      row[2 * m + 1] =
          _mm512_maskz_permutex2var_pd(0x3F, _mm512_permutex2var_pd(odd01, pick01[m], odd23), pick2[m], odd45);
    }
    const std::size_t lanes = nb - b < kLanes ? nb - b : kLanes;
    for (std::size_t l = 0; l < lanes; ++l) {
      const std::uint32_t i = first[b + l], j = second[b + l];
      if (Inside || (j >= lo && j < hi)) {
        double* s = &sums[j].force.x;
        _mm512_store_pd(s, _mm512_add_pd(_mm512_load_pd(s), _mm512_xor_pd(row[l], flip)));
      }
      // The first partner's sum runs on in a register while its pairs follow each other; a new
      // first partner's starts from its sums in memory. The load of a continuing one reads a
      // spare row instead, so that it does not wait for the store just made to the sums.
      const bool continues = i == previous;
      previous = i;
      // Chosen by arithmetic and the load hidden from the optimiser: GCC otherwise skips the
      // load behind a branch, the branch this is written to avoid.
      const auto keep = static_cast<std::uintptr_t>(continues) - 1;  // all ones for a new partner
      const auto spare_at = reinterpret_cast<std::uintptr_t>(&spare);
      const auto from = spare_at ^ ((spare_at ^ reinterpret_cast<std::uintptr_t>(&sums[i])) & keep);
      __m512d start = _mm512_load_pd(reinterpret_cast<const double*>(from));
      asm("" : "+v"(start));
      run = _mm512_add_pd(_mm512_mask_blend_pd(static_cast<__mmask8>(~keep), start, run), row[l]);
      if (Inside || (i >= lo && i < hi)) _mm512_store_pd(&sums[i].force.x, run);
    }
  }
}
/// sum_rows for a block, its partners tested only where some of them lie outside the sums'
/// range (block_reaches_outside).
[[RODPULL_AVX512_TARGET]] void sum_block_rows(const PairPass& pp, std::size_t k0, std::size_t nb, const Block& blk,
                                              bool outside) {
  if (outside)
    sum_rows<false>(pp, k0, nb, blk);
  else
    sum_rows<true>(pp, k0, nb, blk);
}
#pragma GCC diagnostic pop
#endif

/// One contact's kinematics, as hertz_history takes them.
/// A lane out of contact: no force, and the history a lost contact leaves.
[[gnu::always_inline]] inline void keep_if(bool touching, LaneResult& o) {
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

/// A lane's relative velocity and R omega sum from its block, as the law takes them.
[[gnu::always_inline]] inline void load_motion(const StagedLaw& blk, std::size_t b, LaneContact& c) {
  c.vrx = blk.vx[b];
  c.vry = blk.vy[b];
  c.vrz = blk.vz[b];
  c.wsx = blk.wx[b];
  c.wsy = blk.wy[b];
  c.wsz = blk.wz[b];
}

/// A lane's history and results into its block, zero off contact.
[[gnu::always_inline]] inline void store_lane(bool touching, LaneResult& o, StagedLaw& blk, std::size_t b) {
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

/// The law on lane b of a staged block of wall contacts, c's geometry and mass already
/// set: history in from the block, history and results out to it, zero off contact.
template <bool Update>
[[gnu::always_inline]] inline void law_on_lane(LaneContact& c, bool touching, const ContactParams& law, double dt,
                                               StagedLaw& blk, std::size_t b) {
  load_motion(blk, b, c);
  LaneResult o;
  o.sx = blk.sx[b];
  o.sy = blk.sy[b];
  o.sz = blk.sz[b];
  hertz_lane<Update>(c, law, dt, o);
  store_lane(touching, o, blk, b);
}

/// The law's roots on lane b (hertz_roots), into the block, with the pair's geometry: its
/// distance, whether it touches, and its overlap.
[[gnu::always_inline]] inline void pair_roots(Block& blk, std::size_t b) {
  LaneContact c{};
  c.dx = blk.dx[b];
  c.dy = blk.dy[b];
  c.dz = blk.dz[b];
  const double rsq = c.dx * c.dx + c.dy * c.dy + c.dz * c.dz;
  const double radsum = blk.radsum[b];
  const bool touching = rsq < radsum * radsum;
  c.r = std::sqrt(rsq);
  // Lanes out of contact compute on a zero overlap (no NaN from the square root); their results
  // are discarded at the end.
  c.overlap = touching ? radsum - c.r : 0.0;
  c.r_eff = blk.r_eff[b];
  const LaneRoots roots = hertz_roots(c);
  blk.r[b] = c.r;
  blk.touching[b] = touching ? 1.0 : 0.0;
  blk.overlap[b] = c.overlap;
  blk.rinv[b] = roots.rinv;
  blk.polyhertz[b] = roots.polyhertz;
}

/// The law's first half on lane b (hertz_trial_from its roots), into the block.
template <bool Update>
[[gnu::always_inline]] inline void pair_trial(const PairPass& pp, std::size_t k, Block& blk, std::size_t b) {
  // What hertz_trial_from reads: |del| and R_eff went into the roots.
  LaneContact c{};
  c.dx = blk.dx[b];
  c.dy = blk.dy[b];
  c.dz = blk.dz[b];
  c.overlap = blk.overlap[b];
  c.m_eff = pp.m_eff[k];
  load_motion(blk, b, c);
  LaneTrial t;
  hertz_trial_from<Update>(c, {blk.rinv[b], blk.polyhertz[b]}, pp.law, pp.dt, blk.sx[b], blk.sy[b], blk.sz[b], t);
  blk.ccel[b] = t.ccel;
  blk.vtrx[b] = t.vtrx;
  blk.vtry[b] = t.vtry;
  blk.vtrz[b] = t.vtrz;
  blk.sx[b] = t.sx;
  blk.sy[b] = t.sy;
  blk.sz[b] = t.sz;
  blk.shrmag2[b] = t.shrmag2;
  blk.damp_t[b] = t.damp_t;
  blk.fsx[b] = t.fsx;
  blk.fsy[b] = t.fsy;
  blk.fsz[b] = t.fsz;
}

[[gnu::always_inline]] inline LaneTrial trial_of(const Block& blk, std::size_t b) {
  return {blk.rinv[b], blk.ccel[b],    blk.vtrx[b],   blk.vtry[b], blk.vtrz[b], blk.sx[b], blk.sy[b],
          blk.sz[b],   blk.shrmag2[b], blk.damp_t[b], blk.fsx[b],  blk.fsy[b],  blk.fsz[b]};
}

/// The law's second half on lane b (hertz_cap), from the block's trial: the history and the
/// results, zero off contact.
[[gnu::always_inline]] inline void pair_cap(const PairPass& pp, Block& blk, std::size_t b) {
  LaneResult o;
  hertz_cap(blk.dx[b], blk.dy[b], blk.dz[b], blk.r[b], trial_of(blk, b), pp.law, o);
  store_lane(blk.touching[b] != 0.0, o, blk, b);
}

/// The first partner whose sums a pair pass is forming (PairPass::sums): pairs come sorted
/// by first partner, so its sums stay in registers until the next partner's pairs begin.
struct RunningSum {
  std::uint32_t i = ~std::uint32_t{0};
  Vec3 f, t;
};

[[gnu::always_inline]] inline void flush(const PairPass& pp, const RunningSum& run) {
  if (run.i == ~std::uint32_t{0}) return;
  pp.sums[run.i] = {run.f, run.t};
}

/// Whether a pass that forms sums keeps pair (i, j)'s results in its slots: every pair's where
/// observers read them, otherwise those whose sums the caller gathers (PairPass::store_results).
[[gnu::always_inline]] inline bool keeps_results(const PairPass& pp, std::uint32_t i, std::uint32_t j) {
  return pp.store_results || i < pp.sum_lo || j >= pp.sum_hi;
}

/// The largest second partner of pairs [k0, k1).
[[gnu::always_inline]] inline std::uint32_t largest_second(const PairPass& pp, std::size_t k0, std::size_t k1) {
  std::uint32_t top = 0;
  for (std::size_t k = k0; k < k1; ++k) top = std::max(top, pp.second[k]);
  return top;
}

/// Whether a partner of some pair of block [k0, k0 + nb) lies outside the sums' range [sum_lo,
/// sum_hi): pairs come sorted by first partner, so the block's first pair and its largest second
/// partner (`top`) decide. Only such a block keeps results in a pass that stores only the halos'
/// (keeps_results), and only its pairs need their partners tested in the sums: in a pass that
/// forms the sums of all but its halo, most blocks skip both (1 thread: every block; the per-pair
/// test of the results was ~3 % of the full bed's step).
[[gnu::always_inline]] inline bool block_reaches_outside(const PairPass& pp, std::size_t k0, std::uint32_t top) {
  return pp.first[k0] < pp.sum_lo || top >= pp.sum_hi;
}

/// The block's results into the per-particle sums, in pair order, and into the pairs' slots
/// where they are kept (PairPass::sums, keeps_results).
[[gnu::always_inline]] inline void sum_block(const PairPass& pp, std::size_t k0, std::size_t nb, const Block& blk,
                                             RunningSum& run) {
  for (std::size_t b = 0; b < nb; ++b) {
    const std::uint32_t i = pp.first[k0 + b], j = pp.second[k0 + b];
    const Vec3 f{blk.fx[b], blk.fy[b], blk.fz[b]};
    const Vec3 t{blk.tx[b], blk.ty[b], blk.tz[b]};
    if (keeps_results(pp, i, j)) {
      pp.force[k0 + b] = f;
      pp.n_cross_ft[k0 + b] = t;
    }
    if (j >= pp.sum_lo && j < pp.sum_hi) {
      pp.sums[j].force -= f;
      pp.sums[j].n_cross_ft += t;
    }
    if (i < pp.sum_lo || i >= pp.sum_hi) continue;
    if (i != run.i) {
      flush(pp, run);
      run.i = i;
      run.f = pp.sums[i].force;
      run.t = pp.sums[i].n_cross_ft;
    }
    run.f += f;
    run.t += t;
  }
}

/// The leading edge of the second partners' rows that a pair pass has asked for (pair_loop).
struct PrefetchEdge {
  std::size_t next = 0;  ///< the first particle not asked for
  [[gnu::always_inline]] void advance_to(const PairPass& pp, std::uint32_t top) {
    // Rows are 32 bytes, two a line; a particle's sums fill one.
    constexpr std::size_t kRowsPerLine = kCacheLine / sizeof(PackedRow);
    for (std::size_t j = next; j <= top; ++j) {
      if (j % kRowsPerLine == 0 || j == next) {
        __builtin_prefetch(&pp.position_radius[j], 0, 3);
        __builtin_prefetch(&pp.velocity[j], 0, 3);
        __builtin_prefetch(&pp.spin[j], 0, 3);
      }
      if (pp.sums.rows != nullptr) __builtin_prefetch(&pp.sums[j], 1, 3);
    }
    next = std::max(next, std::size_t{top} + 1);
  }
};

template <bool Update, bool Avx512, bool Prefetch>
[[gnu::always_inline]] inline void pair_loop(const PairPass& pp, std::size_t begin, std::size_t end) {
  Block blk;
  RunningSum run;
  // The largest second partner of the present block; found once per block, for the prefetches
  // of the block before and for block_reaches_outside.
  std::uint32_t top = largest_second(pp, begin, std::min(end, begin + kBlock));
  // The first block's rows below its largest second partner were asked for by the pass over the
  // chunk before, whose edge reached past it.
  PrefetchEdge edge{std::size_t{top} + 1};
  for (std::size_t k0 = begin; k0 < end; k0 += kBlock) {
    const std::size_t nb = end - k0 < kBlock ? end - k0 : kBlock;
    const std::size_t next0 = k0 + nb, next1 = std::min(end, next0 + kBlock);
    const std::uint32_t top_next = largest_second(pp, next0, next1);
    if constexpr (Prefetch) {
      // The rows of the second partners a block ahead (PairPass::prefetch), asked for along
      // their leading edge: every particle up to the largest second partner of the next block,
      // each line once. Pairs come sorted by first partner, so the edge only moves up, and a
      // second partner below it was asked for when the edge passed it (the window between the
      // first partners and the edge, ~reach rows and sums, stays in L2). Where each pair asked
      // for its partner's lines, four requests a pair, the requests were a seventh of the full
      // bed's pair pass.
      if (next0 < next1) edge.advance_to(pp, top_next);
      // The block's history and effective masses, also a block ahead. They are read in
      // sequence, but the profile put a fifth of the law's samples on the first loads of the
      // history's lines: with the rows' requests and the results' stores the hardware does not
      // bring them in time (bench/ENGINE.md, "Measured choices", prefetch).
      if (k0 + kPrefetch + kBlock <= end) {
        const char* shear = reinterpret_cast<const char*>(pp.shear + k0 + kPrefetch);
        for (std::size_t byte = 0; byte < kBlock * sizeof(Vec3); byte += kCacheLine)
          __builtin_prefetch(shear + byte, 1, 3);
        const char* m_eff = reinterpret_cast<const char*>(pp.m_eff + k0 + kPrefetch);
        for (std::size_t byte = 0; byte < kBlock * sizeof(double); byte += kCacheLine)
          __builtin_prefetch(m_eff + byte, 0, 3);
      }
    }
    if constexpr (Avx512) {
#if defined(__x86_64__)
      std::size_t b = 0;
      for (; b + kLanes <= nb; b += kLanes) stage_lanes(pp, pp.first + k0 + b, pp.second + k0 + b, blk, b);
      if (b < nb) {
        // The last, partial vector repeats its last pair in the spare lanes, which are not used.
        std::uint32_t fi[kLanes], si[kLanes];
        for (std::size_t l = 0; l < kLanes; ++l) {
          const std::size_t k = k0 + (b + l < nb ? b + l : nb - 1);
          fi[l] = pp.first[k];
          si[l] = pp.second[k];
        }
        stage_lanes(pp, fi, si, blk, b);
      }
#endif
    } else {
      for (std::size_t b = 0; b < nb; ++b) stage_pair(pp, k0 + b, blk, b);
    }
    for (std::size_t b = 0; b < nb; ++b) {
      const Vec3& s = pp.shear[k0 + b];
      blk.sx[b] = s.x;
      blk.sy[b] = s.y;
      blk.sz[b] = s.z;
    }
    // The law in three loops (its roots, the trial, the cap). In one loop the law was a chain of
    // three square roots and two divisions in a row, ~155 instructions a vector, and the core
    // overlapped about one vector's chain; in three, each loop's chain is a third as long and
    // its vectors overlap (same operations, same bits; bench/ENGINE.md).
#pragma omp simd
    for (std::size_t b = 0; b < nb; ++b) pair_roots(blk, b);
#pragma omp simd
    for (std::size_t b = 0; b < nb; ++b) pair_trial<Update>(pp, k0 + b, blk, b);
#pragma omp simd
    for (std::size_t b = 0; b < nb; ++b) pair_cap(pp, blk, b);
    for (std::size_t b = 0; b < nb; ++b) {
      pp.shear[k0 + b] = {blk.sx[b], blk.sy[b], blk.sz[b]};
    }
    if (pp.sums.rows != nullptr) {
      if constexpr (Avx512) {
#if defined(__x86_64__)
        const bool outside = block_reaches_outside(pp, k0, top);
        if (outside || pp.store_results) {
          for (std::size_t b = 0; b < nb; ++b) {
            if (!keeps_results(pp, pp.first[k0 + b], pp.second[k0 + b])) continue;
            pp.force[k0 + b] = {blk.fx[b], blk.fy[b], blk.fz[b]};
            pp.n_cross_ft[k0 + b] = {blk.tx[b], blk.ty[b], blk.tz[b]};
          }
        }
        sum_block_rows(pp, k0, nb, blk, outside);
#endif
      } else {
        sum_block(pp, k0, nb, blk, run);
      }
    } else {
      for (std::size_t b = 0; b < nb; ++b) {
        pp.force[k0 + b] = {blk.fx[b], blk.fy[b], blk.fz[b]};
        pp.n_cross_ft[k0 + b] = {blk.tx[b], blk.ty[b], blk.tz[b]};
      }
    }
    top = top_next;
  }
  if (pp.sums.rows != nullptr) flush(pp, run);
}

/// The instance of pair_loop for a pass: a setup pass never prefetches (it runs once).
template <bool Avx512>
[[gnu::always_inline]] inline void pair_loop_for(const PairPass& pp, std::size_t begin, std::size_t end, bool update) {
  if (update && pp.prefetch)
    pair_loop<true, Avx512, true>(pp, begin, end);
  else if (update)
    pair_loop<true, Avx512, false>(pp, begin, end);
  else
    pair_loop<false, Avx512, false>(pp, begin, end);
}

#if defined(__x86_64__)
[[RODPULL_AVX512_TARGET]] void pairs_avx512(const PairPass& pp, std::size_t begin, std::size_t end, bool update) {
  pair_loop_for<true>(pp, begin, end, update);
}
#endif

[[gnu::target_clones("arch=x86-64-v3", "default")]] void pairs_portable(const PairPass& pp, std::size_t begin,
                                                                        std::size_t end, bool update) {
  pair_loop_for<false>(pp, begin, end, update);
}

/// A block of wall candidates, staged one component per array as the pairs' Block.
struct WallBlock : StagedLaw {
  alignas(64) double x[kBlock], y[kBlock], z[kBlock], rad[kBlock], mass[kBlock];
};

/// One wall contact: cylinder_contact or floor_contact, then wall_force, as selects; every
/// statement repeats theirs with the same operands in the same order.
template <bool Update, WallKind Wall>
[[gnu::always_inline]] inline void wall_body(const WallPass& wp, double where, WallBlock& blk, std::size_t b) {
  const double radius = blk.rad[b];
  LaneContact c;
  bool touching = false;
  if constexpr (Wall == WallKind::cylinder) {
    const double cyl_radius = where;
    const double rho = std::sqrt(blk.x[b] * blk.x[b] + blk.y[b] * blk.y[b]);
    const double gap = cyl_radius - rho;
    const double s = -gap / rho;
    c.dx = s * blk.x[b];
    c.dy = s * blk.y[b];
    c.dz = 0.0;
    c.r = std::fabs(gap);
    touching = !(gap > radius || rho == 0.0) && !(c.r * c.r > radius * radius) && c.r != 0.0;
    const double r_wall = rho < cyl_radius ? -2.0 * cyl_radius : 2.0 * cyl_radius;
    c.r_eff = radius * r_wall / (r_wall + radius);
  } else {
    const double dz = blk.z[b] - where;
    c.dx = 0.0;
    c.dy = 0.0;
    c.dz = dz;
    c.r = std::fabs(dz);
    touching = !(dz * dz > radius * radius) && c.r != 0.0;
    c.r_eff = radius;
  }
  // Lanes off the wall compute on a harmless geometry; their results are discarded at the end.
  c.dx = touching ? c.dx : 1.0;
  c.dy = touching ? c.dy : 0.0;
  c.dz = touching ? c.dz : 0.0;
  c.r = touching ? c.r : 1.0;
  c.overlap = touching ? radius - c.r : 0.0;
  c.r_eff = touching ? c.r_eff : 0.0;
  c.m_eff = blk.mass[b];
  law_on_lane<Update>(c, touching, wp.law, wp.dt, blk, b);
}

template <bool Update, WallKind Wall>
[[gnu::always_inline]] inline void wall_loop(const WallPass& wp, double where, std::size_t begin, std::size_t end) {
  WallBlock blk;
  for (std::size_t k0 = begin; k0 < end; k0 += kBlock) {
    const std::size_t nb = end - k0 < kBlock ? end - k0 : kBlock;
    for (std::size_t b = 0; b < nb; ++b) {
      const std::uint32_t i = wp.index[k0 + b];
      const PackedRow& xr = wp.position_radius[i];
      const PackedRow& vm = wp.velocity[i];
      const PackedRow& w = wp.spin[i];
      // Relative to the container's axis and velocity, as side_contact and wall_force.
      blk.x[b] = xr.a - wp.axis_x;
      blk.y[b] = xr.b - wp.axis_y;
      blk.z[b] = xr.c;
      blk.rad[b] = xr.d;
      blk.mass[b] = vm.d;
      blk.vx[b] = vm.a - wp.wall_velocity.x;
      blk.vy[b] = vm.b - wp.wall_velocity.y;
      blk.vz[b] = vm.c - wp.wall_velocity.z;
      // wall_force passes radius * omega as the law's R_i omega_i + R_j omega_j.
      blk.wx[b] = w.a * xr.d;
      blk.wy[b] = w.b * xr.d;
      blk.wz[b] = w.c * xr.d;
      blk.sx[b] = wp.shear[k0 + b].x;
      blk.sy[b] = wp.shear[k0 + b].y;
      blk.sz[b] = wp.shear[k0 + b].z;
    }
#pragma omp simd
    for (std::size_t b = 0; b < nb; ++b) wall_body<Update, Wall>(wp, where, blk, b);
    for (std::size_t b = 0; b < nb; ++b) {
      wp.shear[k0 + b] = {blk.sx[b], blk.sy[b], blk.sz[b]};
      wp.force[k0 + b] = {blk.fx[b], blk.fy[b], blk.fz[b]};
      wp.n_cross_ft[k0 + b] = {blk.tx[b], blk.ty[b], blk.tz[b]};
    }
  }
}

[[gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]] void walls_any(const WallPass& wp, WallKind wall,
                                                                                     double where, std::size_t begin,
                                                                                     std::size_t end, bool update) {
  if (wall == WallKind::cylinder) {
    if (update)
      wall_loop<true, WallKind::cylinder>(wp, where, begin, end);
    else
      wall_loop<false, WallKind::cylinder>(wp, where, begin, end);
  } else {
    if (update)
      wall_loop<true, WallKind::floor>(wp, where, begin, end);
    else
      wall_loop<false, WallKind::floor>(wp, where, begin, end);
  }
}

}  // namespace

void evaluate_pairs(const PairPass& pass, std::size_t begin, std::size_t end, bool update) {
#if defined(__x86_64__)
  if (avx512::cpu_has_avx512()) return pairs_avx512(pass, begin, end, update);
#endif
  pairs_portable(pass, begin, end, update);
}

void evaluate_walls(const WallPass& pass, WallKind wall, double where, std::size_t begin, std::size_t end,
                    bool update) {
  walls_any(pass, wall, where, begin, end, update);
}

void evaluate_pairs_portable(const PairPass& pass, std::size_t begin, std::size_t end, bool update) {
  pairs_portable(pass, begin, end, update);
}

}  // namespace rodpull
