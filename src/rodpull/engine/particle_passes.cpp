#include "rodpull/engine/particle_passes.hpp"
#include "rodpull/integrate/verlet.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <utility>

#if defined(__x86_64__)
#include "rodpull/engine/avx512_lanes.hpp"
#endif

// Compiled with -ffp-contract=off (src/rodpull/CMakeLists.txt): a fused multiply-add would round
// v + (dt/2m) F once where the scalar pass rounds twice.

namespace rodpull {

static_assert(sizeof(PackedRow) == 4 * sizeof(double), "PackedRow arrays are written as packed doubles");

namespace {

/// One particle of the pass, as Simulation's drift did it: the order of every operation fixes
/// the bits the AVX-512 body must give.
[[gnu::always_inline]] inline void drift_one(const DriftPass& p, std::size_t i, double& max_d2) {
  Vec3 xi, vi, wi = p.omega[i];
  if (p.kinematic[i]) {
    xi = integrate::placed(p.x_ref[i], p.rod_offset);
    vi = p.rod_velocity;
  } else {
    vi = integrate::kicked(p.v[i], p.kick_v[i], p.force[i]);
    xi = integrate::drifted(p.x[i], p.dt, vi);
    wi = integrate::kicked(wi, p.kick_omega[i], p.torque[i]);
    p.omega[i] = wi;
  }
  p.x[i] = xi;
  p.v[i] = vi;
  if (p.x_build != nullptr) max_d2 = std::max(max_d2, norm2(xi - p.x_build[i]));
  const double r = p.radius[i];
  p.position_radius[i] = {xi.x, xi.y, xi.z, r};
  p.velocity[i] = {vi.x, vi.y, vi.z, p.mass[i]};
  p.spin[i] = {wi.x, wi.y, wi.z, 0.0};
}

double drift_scalar(const DriftPass& p, std::size_t begin, std::size_t end) {
  double max_d2 = 0.0;
  for (std::size_t i = begin; i < end; ++i) drift_one(p, i, max_d2);
  return max_d2;
}

Moved drift_apart_scalar(const DriftPass& p, std::size_t begin, std::size_t end) {
  Moved out;
  for (std::size_t i = begin; i < end; ++i) drift_one(p, i, p.kinematic[i] ? out.rod : out.grains);
  return out;
}

/// The first of a wall's candidates at or after particle i.
std::size_t first_candidate(const WallResults& wall, std::size_t i) {
  return static_cast<std::size_t>(std::lower_bound(wall.candidates, wall.candidates + wall.count, i) - wall.candidates);
}

/// One particle of the finishing pass, from the sums the pair pass formed.
[[gnu::always_inline]] inline void finish_one(const FinishPass& p, std::size_t i, std::size_t& side_slot,
                                              std::size_t& floor_slot) {
  const Vec3 f = p.sums[i].force, t = p.sums[i].n_cross_ft;
  p.sums[i] = {};  // zero for the next pass
  finish_one_in_step(p, i, f, t, side_slot, floor_slot);
}

/// finish_one with the next step's kick and drift (FinishPass::ahead), in the operations of
/// finish_one_particle and then of drift_one.
[[gnu::always_inline]] inline void finish_ahead_one(const FinishPass& p, std::size_t i, std::size_t& side_slot,
                                                    std::size_t& floor_slot, Moved& moved) {
  Vec3 f = p.sums[i].force;
  const Vec3 t = p.sums[i].n_cross_ft;
  p.sums[i] = {};  // zero for the next pass
  PackedRow& xr = p.ahead.position_radius[i];
  PackedRow& vr = p.ahead.velocity[i];
  PackedRow& wr = p.ahead.spin[i];
  const Vec3 v{vr.a, vr.b, vr.c};
  const Vec3 torque = particle_forces(p, i, f, t, v, [&](Vec3& force, Vec3& torque_out) {
    add_wall_result(p.side, p.radius, i, side_slot, force, torque_out);
    add_wall_result(p.floor, p.radius, i, floor_slot, force, torque_out);
  });
  Vec3 xi, vi, wi{wr.a, wr.b, wr.c};
  if (p.kinematic[i]) {
    p.force[i] = f;
    p.torque[i] = torque;
    xi = integrate::placed(p.ahead.x_ref[i], p.ahead.rod_offset);
    vi = p.ahead.rod_velocity;
  } else {
    const Vec3 v_full = integrate::kicked(v, p.kick_v[i], f);
    const Vec3 w_full = integrate::kicked(wi, p.kick_omega[i], torque);
    vi = integrate::kicked(v_full, p.kick_v[i], f);
    xi = integrate::drifted(Vec3{xr.a, xr.b, xr.c}, p.ahead.dt, vi);
    wi = integrate::kicked(w_full, p.kick_omega[i], torque);
  }
  if (p.ahead.x_build != nullptr) {
    double& max_d2 = p.kinematic[i] ? moved.rod : moved.grains;
    max_d2 = std::max(max_d2, norm2(xi - p.ahead.x_build[i]));
  }
  xr = {xi.x, xi.y, xi.z, xr.d};
  vr = {vi.x, vi.y, vi.z, vr.d};
  wr = {wi.x, wi.y, wi.z, 0.0};
}

Moved finish_scalar(const FinishPass& p, std::size_t begin, std::size_t end) {
  std::size_t side_slot = first_candidate(p.side, begin), floor_slot = first_candidate(p.floor, begin);
  Moved moved;
  if (p.ahead.position_radius != nullptr)
    for (std::size_t i = begin; i < end; ++i) finish_ahead_one(p, i, side_slot, floor_slot, moved);
  else
    for (std::size_t i = begin; i < end; ++i) finish_one(p, i, side_slot, floor_slot);
  return moved;
}

#if defined(__x86_64__)
using avx512::Lanes3;
using avx512::load3;
using avx512::store3;
// GCC 12's AVX-512 intrinsics pass _mm512_undefined_pd() as the unused merge source, which
// -Wuninitialized reports at every use (GCC bug 105593, fixed in GCC 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

/// The lanes of the rod spheres among eight particles from `kinematic`.
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline __mmask8 rod_lanes(const std::uint8_t* kinematic) {
  std::uint64_t bytes;
  std::memcpy(&bytes, kinematic, sizeof bytes);
  const __m128i flags = _mm_cvtsi64_si128(static_cast<long long>(bytes));
  return static_cast<__mmask8>(_mm_test_epi8_mask(flags, flags));
}

/// Eight rows (a, b, c, d) from one vector per member: a 4 x 8 transpose.
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline void store_rows(PackedRow* at, __m512d a, __m512d b, __m512d c,
                                                                    __m512d d) {
  const __m512d ab_even = _mm512_unpacklo_pd(a, b), ab_odd = _mm512_unpackhi_pd(a, b);
  const __m512d cd_even = _mm512_unpacklo_pd(c, d), cd_odd = _mm512_unpackhi_pd(c, d);
  const __m512i first = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11);
  const __m512i second = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
  const __m512d rows02 = _mm512_permutex2var_pd(ab_even, first, cd_even);   // rows 0, 2
  const __m512d rows46 = _mm512_permutex2var_pd(ab_even, second, cd_even);  // rows 4, 6
  const __m512d rows13 = _mm512_permutex2var_pd(ab_odd, first, cd_odd);     // rows 1, 3
  const __m512d rows57 = _mm512_permutex2var_pd(ab_odd, second, cd_odd);    // rows 5, 7
  double* out = &at->a;
  _mm512_storeu_pd(out, _mm512_shuffle_f64x2(rows02, rows13, 0x44));
  _mm512_storeu_pd(out + 8, _mm512_shuffle_f64x2(rows02, rows13, 0xEE));
  _mm512_storeu_pd(out + 16, _mm512_shuffle_f64x2(rows46, rows57, 0x44));
  _mm512_storeu_pd(out + 24, _mm512_shuffle_f64x2(rows46, rows57, 0xEE));
}

/// Particles ahead of the AVX-512 drift that DriftPass::prefetch asks for: eight iterations, about
/// the latency of memory at the pass's pace.
constexpr std::size_t kDriftPrefetch = 64;

/// Ask for the cache lines of a[j], ..., a[j + 7].
template <class T>
[[gnu::always_inline]] inline void prefetch_eight(const T* a, std::size_t j) {
  // An address, not a pointer into a: near the range's end it lies past the array, where a
  // prefetch, a hint, never faults.
  const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(a) + j * sizeof(T);
  for (std::size_t b = 0; b < 8 * sizeof(T); b += 64) __builtin_prefetch(reinterpret_cast<const void*>(at + b), 0, 3);
}

/// The largest lane of each of the grains' and the rod spheres' running maxima (a maximum is
/// exact in any order).
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline Moved lane_maxima(__m512d grains, __m512d rod) {
  alignas(64) double lanes[2][8];
  _mm512_store_pd(lanes[0], grains);
  _mm512_store_pd(lanes[1], rod);
  Moved out;
  for (std::size_t l = 0; l < 8; ++l) {
    out.grains = std::max(out.grains, lanes[0][l]);
    out.rod = std::max(out.rod, lanes[1][l]);
  }
  return out;
}

/// drift_one on eight particles, lane by lane the same operations; a rod sphere's lanes take
/// the placement by a blend. Apart: the grains' and the rod spheres' maxima apart (in `grains`
/// and `rod`), otherwise the largest of all in `grains`.
template <bool Apart>
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline Moved drift_avx512_body(const DriftPass& p, std::size_t begin,
                                                                            std::size_t end) {
  constexpr std::size_t kLanes = 8;
  const __m512d dt = _mm512_set1_pd(p.dt);
  const __m512d off_x = _mm512_set1_pd(p.rod_offset.x), off_y = _mm512_set1_pd(p.rod_offset.y),
                off_z = _mm512_set1_pd(p.rod_offset.z);
  const __m512d rod_vx = _mm512_set1_pd(p.rod_velocity.x), rod_vy = _mm512_set1_pd(p.rod_velocity.y),
                rod_vz = _mm512_set1_pd(p.rod_velocity.z);
  __m512d max_d2 = _mm512_setzero_pd(), max_rod = _mm512_setzero_pd();
  std::size_t i = begin;
  for (; i + kLanes <= end; i += kLanes) {
    if (p.prefetch) {
      const std::size_t j = i + kDriftPrefetch;
      for (const Vec3* a : {p.x, p.v, p.omega, p.force, p.torque}) prefetch_eight(a, j);
      if (p.x_build != nullptr) prefetch_eight(p.x_build, j);
      for (const double* a : {p.kick_v, p.kick_omega, p.radius, p.mass}) prefetch_eight(a, j);
    }
    const __mmask8 rod = rod_lanes(p.kinematic + i);
    const __m512d kv = _mm512_loadu_pd(p.kick_v + i), kw = _mm512_loadu_pd(p.kick_omega + i);
    const Lanes3 x = load3(p.x + i), v = load3(p.v + i), w = load3(p.omega + i);
    const Lanes3 f = load3(p.force + i), t = load3(p.torque + i);
    // vi = v + (dt/2m) F; xi = x + dt vi; wi = omega + (dt/2I) T.
    Lanes3 vi{_mm512_add_pd(v.x, _mm512_mul_pd(f.x, kv)), _mm512_add_pd(v.y, _mm512_mul_pd(f.y, kv)),
              _mm512_add_pd(v.z, _mm512_mul_pd(f.z, kv))};
    Lanes3 xi{_mm512_add_pd(x.x, _mm512_mul_pd(dt, vi.x)), _mm512_add_pd(x.y, _mm512_mul_pd(dt, vi.y)),
              _mm512_add_pd(x.z, _mm512_mul_pd(dt, vi.z))};
    Lanes3 wi{_mm512_add_pd(w.x, _mm512_mul_pd(t.x, kw)), _mm512_add_pd(w.y, _mm512_mul_pd(t.y, kw)),
              _mm512_add_pd(w.z, _mm512_mul_pd(t.z, kw))};
    if (rod != 0) {
      const Lanes3 ref = load3(p.x_ref + i);
      xi.x = _mm512_mask_blend_pd(rod, xi.x, _mm512_add_pd(ref.x, off_x));
      xi.y = _mm512_mask_blend_pd(rod, xi.y, _mm512_add_pd(ref.y, off_y));
      xi.z = _mm512_mask_blend_pd(rod, xi.z, _mm512_add_pd(ref.z, off_z));
      vi.x = _mm512_mask_blend_pd(rod, vi.x, rod_vx);
      vi.y = _mm512_mask_blend_pd(rod, vi.y, rod_vy);
      vi.z = _mm512_mask_blend_pd(rod, vi.z, rod_vz);
      // A rod sphere's spin is not integrated: it keeps (and is written back with) its own.
      wi.x = _mm512_mask_blend_pd(rod, wi.x, w.x);
      wi.y = _mm512_mask_blend_pd(rod, wi.y, w.y);
      wi.z = _mm512_mask_blend_pd(rod, wi.z, w.z);
    }
    store3(p.x + i, xi);
    store3(p.v + i, vi);
    store3(p.omega + i, wi);
    if (p.x_build != nullptr) {
      const Lanes3 xb = load3(p.x_build + i);
      const __m512d dx = _mm512_sub_pd(xi.x, xb.x), dy = _mm512_sub_pd(xi.y, xb.y), dz = _mm512_sub_pd(xi.z, xb.z);
      const __m512d d2 =
          _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
      // vmaxpd returns its second operand when the first is NaN, as std::max(max, d2) keeps max.
      if constexpr (Apart) {
        max_d2 = _mm512_mask_max_pd(max_d2, static_cast<__mmask8>(~rod), d2, max_d2);
        max_rod = _mm512_mask_max_pd(max_rod, rod, d2, max_rod);
      } else {
        max_d2 = _mm512_max_pd(d2, max_d2);
      }
    }
    store_rows(p.position_radius + i, xi.x, xi.y, xi.z, _mm512_loadu_pd(p.radius + i));
    store_rows(p.velocity + i, vi.x, vi.y, vi.z, _mm512_loadu_pd(p.mass + i));
    store_rows(p.spin + i, wi.x, wi.y, wi.z, _mm512_setzero_pd());
  }
  Moved out = lane_maxima(max_d2, max_rod);
  for (; i < end; ++i) drift_one(p, i, Apart && p.kinematic[i] ? out.rod : out.grains);
  return out;
}

[[RODPULL_AVX512_TARGET]] double drift_avx512(const DriftPass& p, std::size_t begin, std::size_t end) {
  return drift_avx512_body<false>(p, begin, end).grains;
}

[[RODPULL_AVX512_TARGET]] Moved drift_apart_avx512(const DriftPass& p, std::size_t begin, std::size_t end) {
  return drift_avx512_body<true>(p, begin, end);
}

/// A wall's results for the candidates among eight particles from `first`, as lanes: the mask
/// of the candidates, their forces and n x F_t (zero elsewhere). Keeps each candidate's force.
struct WallLanes {
  __mmask8 mask = 0;
  alignas(64) double fx[8], fy[8], fz[8], tx[8], ty[8], tz[8];
};

[[RODPULL_AVX512_TARGET gnu::always_inline]] inline bool wall_lanes(const WallResults& wall, std::size_t first,
                                                                    std::size_t& slot, WallLanes& out) {
  if (slot >= wall.count || wall.candidates[slot] >= first + 8) return false;
  out.mask = 0;
  for (double* a : {out.fx, out.fy, out.fz, out.tx, out.ty, out.tz}) _mm512_store_pd(a, _mm512_setzero_pd());
  for (; slot < wall.count && wall.candidates[slot] < first + 8; ++slot) {
    const std::uint32_t i = wall.candidates[slot];
    const std::size_t l = i - first;
    const Vec3& cf = wall.force[slot];
    const Vec3& ncf = wall.n_cross_ft[slot];
    if (wall.kept != nullptr) wall.kept[i] = cf;
    out.mask = static_cast<__mmask8>(out.mask | (1u << l));
    out.fx[l] = cf.x, out.fy[l] = cf.y, out.fz[l] = cf.z;
    out.tx[l] = ncf.x, out.ty[l] = ncf.y, out.tz[l] = ncf.z;
  }
  return true;
}

/// f += cf and torque -= R ncf on a wall's candidate lanes (add_wall_result).
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline void add_wall_lanes(const WallLanes& w, __mmask8 grain, __m512d r,
                                                                        Lanes3& f, Lanes3& torque) {
  const __mmask8 m = w.mask & grain;
  f.x = _mm512_mask_add_pd(f.x, m, f.x, _mm512_load_pd(w.fx));
  f.y = _mm512_mask_add_pd(f.y, m, f.y, _mm512_load_pd(w.fy));
  f.z = _mm512_mask_add_pd(f.z, m, f.z, _mm512_load_pd(w.fz));
  torque.x = _mm512_mask_sub_pd(torque.x, m, torque.x, _mm512_mul_pd(_mm512_load_pd(w.tx), r));
  torque.y = _mm512_mask_sub_pd(torque.y, m, torque.y, _mm512_mul_pd(_mm512_load_pd(w.ty), r));
  torque.z = _mm512_mask_sub_pd(torque.z, m, torque.z, _mm512_mul_pd(_mm512_load_pd(w.tz), r));
}

/// store_rows' inverse: eight rows from `at` into one vector per member.
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline void load_rows(const PackedRow* at, __m512d& a, __m512d& b,
                                                                   __m512d& c, __m512d& d) {
  const double* in = &at->a;
  const __m512d r01 = _mm512_loadu_pd(in), r23 = _mm512_loadu_pd(in + 8);
  const __m512d r45 = _mm512_loadu_pd(in + 16), r67 = _mm512_loadu_pd(in + 24);
  const __m512d ac03 = _mm512_unpacklo_pd(r01, r23), bd03 = _mm512_unpackhi_pd(r01, r23);  // a0 a2 c0 c2 a1 a3 c1 c3
  const __m512d ac47 = _mm512_unpacklo_pd(r45, r67), bd47 = _mm512_unpackhi_pd(r45, r67);
  const __m512i first = _mm512_setr_epi64(0, 4, 1, 5, 8, 12, 9, 13);
  const __m512i second = _mm512_setr_epi64(2, 6, 3, 7, 10, 14, 11, 15);
  a = _mm512_permutex2var_pd(ac03, first, ac47);
  b = _mm512_permutex2var_pd(bd03, first, bd47);
  c = _mm512_permutex2var_pd(ac03, second, ac47);
  d = _mm512_permutex2var_pd(bd03, second, bd47);
}

/// u += k by on the lanes of `on` (a half-kick; a lambda would not inherit the target).
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline void kick_lanes(Lanes3& u, const Lanes3& by, __m512d k,
                                                                    __mmask8 on) {
  u.x = _mm512_mask_add_pd(u.x, on, u.x, _mm512_mul_pd(by.x, k));
  u.y = _mm512_mask_add_pd(u.y, on, u.y, _mm512_mul_pd(by.y, k));
  u.z = _mm512_mask_add_pd(u.z, on, u.z, _mm512_mul_pd(by.z, k));
}

/// finish_one (Ahead false) or finish_ahead_one (Ahead true) on eight particles, lane by lane
/// the same operations; the eight sums (one 64-byte row each) are transposed into components.
template <bool Ahead>
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline Moved finish_avx512_body(const FinishPass& p, std::size_t begin,
                                                                             std::size_t end) {
  constexpr std::size_t kLanes = 8;
  std::size_t side_slot = first_candidate(p.side, begin), floor_slot = first_candidate(p.floor, begin);
  const __m512d gx = _mm512_set1_pd(p.gravity.x), gy = _mm512_set1_pd(p.gravity.y), gz = _mm512_set1_pd(p.gravity.z);
  const __m512d drag = _mm512_set1_pd(p.drag);
  const __m512d sign = _mm512_set1_pd(-0.0);
  const __m512d dt = _mm512_set1_pd(p.ahead.dt);
  const __m512d half = _mm512_set1_pd(0.5 * p.ahead.dt), two_fifths = _mm512_set1_pd(0.4);
  const Vec3 off = p.ahead.rod_offset, rod_v = p.ahead.rod_velocity;
  const __m512i lo = _mm512_setr_epi64(0, 1, 4, 5, 8, 9, 12, 13), hi = _mm512_setr_epi64(2, 3, 6, 7, 10, 11, 14, 15);
  WallLanes side, floor;
  __m512d max_d2 = _mm512_setzero_pd(), max_rod = _mm512_setzero_pd();
  const SumsRing sums = p.sums;  // a local: SumsRing
  std::size_t i = begin;
  for (; i + kLanes <= end; i += kLanes) {
    if constexpr (Ahead) {
      if (p.ahead.x_build_ahead != 0 && p.ahead.x_build != nullptr)
        prefetch_eight(p.ahead.x_build, i + p.ahead.x_build_ahead);
    }
    double* const rows = &sums[i].force.x;
    __m512d row[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) {
      row[l] = _mm512_load_pd(rows + 8 * l);
      _mm512_store_pd(rows + 8 * l, _mm512_setzero_pd());  // zero for the next pass
    }
    // An 8 x 8 transpose, of which six members are wanted: (fx fy fz tx ty tz).
    const __m512d t0 = _mm512_unpacklo_pd(row[0], row[1]), t1 = _mm512_unpackhi_pd(row[0], row[1]);
    const __m512d t2 = _mm512_unpacklo_pd(row[2], row[3]), t3 = _mm512_unpackhi_pd(row[2], row[3]);
    const __m512d t4 = _mm512_unpacklo_pd(row[4], row[5]), t5 = _mm512_unpackhi_pd(row[4], row[5]);
    const __m512d t6 = _mm512_unpacklo_pd(row[6], row[7]), t7 = _mm512_unpackhi_pd(row[6], row[7]);
    const __m512d m04 = _mm512_shuffle_f64x2(t0, t2, 0x88), n04 = _mm512_shuffle_f64x2(t4, t6, 0x88);  // 0, 4
    const __m512d m26 = _mm512_shuffle_f64x2(t0, t2, 0xDD), n26 = _mm512_shuffle_f64x2(t4, t6, 0xDD);  // 2, (6)
    const __m512d m15 = _mm512_shuffle_f64x2(t1, t3, 0x88), n15 = _mm512_shuffle_f64x2(t5, t7, 0x88);  // 1, 5
    const __m512d m37 = _mm512_shuffle_f64x2(t1, t3, 0xDD), n37 = _mm512_shuffle_f64x2(t5, t7, 0xDD);  // 3, (7)
    Lanes3 f{_mm512_permutex2var_pd(m04, lo, n04), _mm512_permutex2var_pd(m15, lo, n15),
             _mm512_permutex2var_pd(m26, lo, n26)};
    const Lanes3 t{_mm512_permutex2var_pd(m37, lo, n37), _mm512_permutex2var_pd(m04, hi, n04),
                   _mm512_permutex2var_pd(m15, hi, n15)};
    // The state in: the arrays, or with Ahead the rows, whose radius and mass are the arrays'.
    Lanes3 x{}, v{}, w{};
    __m512d r, m;
    if constexpr (Ahead) {
      load_rows(p.ahead.position_radius + i, x.x, x.y, x.z, r);
      load_rows(p.ahead.velocity + i, v.x, v.y, v.z, m);
      __m512d unused;
      load_rows(p.ahead.spin + i, w.x, w.y, w.z, unused);
    } else {
      r = _mm512_loadu_pd(p.radius + i);
      m = _mm512_loadu_pd(p.mass + i);
    }
    const __m512d minus_r = _mm512_xor_pd(r, sign);
    Lanes3 torque{_mm512_mul_pd(t.x, minus_r), _mm512_mul_pd(t.y, minus_r), _mm512_mul_pd(t.z, minus_r)};

    const __mmask8 rod = rod_lanes(p.kinematic + i);
    const auto grain = static_cast<__mmask8>(~rod);
    if (wall_lanes(p.side, i, side_slot, side)) add_wall_lanes(side, grain, r, f, torque);
    if (wall_lanes(p.floor, i, floor_slot, floor)) add_wall_lanes(floor, grain, r, f, torque);
    f.x = _mm512_mask_add_pd(f.x, grain, f.x, _mm512_mul_pd(gx, m));
    f.y = _mm512_mask_add_pd(f.y, grain, f.y, _mm512_mul_pd(gy, m));
    f.z = _mm512_mask_add_pd(f.z, grain, f.z, _mm512_mul_pd(gz, m));
    const bool drags = p.drag > 0.0;
    if constexpr (!Ahead) {
      if (drags || p.second_kick) v = load3(p.v + i);
    }
    if (drags) {
      const __m512d dm = _mm512_mul_pd(drag, m);
      f.x = _mm512_mask_sub_pd(f.x, grain, f.x, _mm512_mul_pd(v.x, dm));
      f.y = _mm512_mask_sub_pd(f.y, grain, f.y, _mm512_mul_pd(v.y, dm));
      f.z = _mm512_mask_sub_pd(f.z, grain, f.z, _mm512_mul_pd(v.z, dm));
    }
    if constexpr (Ahead) {
      if (rod != 0) {
        // Only the rod spheres' F and T are kept (for the rod's total).
        alignas(64) double lanes[6][kLanes];
        for (const auto& [at, from] : {std::pair{lanes[0], f.x},
                                       {lanes[1], f.y},
                                       {lanes[2], f.z},
                                       {lanes[3], torque.x},
                                       {lanes[4], torque.y},
                                       {lanes[5], torque.z}})
          _mm512_store_pd(at, from);
        for (std::size_t l = 0; l < kLanes; ++l) {
          if (((rod >> l) & 1u) == 0) continue;
          p.force[i + l] = {lanes[0][l], lanes[1][l], lanes[2][l]};
          p.torque[i + l] = {lanes[3][l], lanes[4][l], lanes[5][l]};
        }
      }
    } else {
      store3(p.force + i, f);
      store3(p.torque + i, torque);
    }
    if (Ahead || p.second_kick) {
      __m512d kv, kw;
      if constexpr (Ahead) {
        // The kick factors from the rows' mass and radius, in derive_kick_factors' operations
        // (dt/2 over m and over sphere_inertia), so with the arrays' bits: in a bed larger than
        // the caches the two arrays were streams from memory that this pass waited on.
        kv = _mm512_div_pd(half, m);
        kw = _mm512_div_pd(half, _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(two_fifths, m), r), r));
      } else {
        kv = _mm512_loadu_pd(p.kick_v + i);
        kw = _mm512_loadu_pd(p.kick_omega + i);
        w = load3(p.omega + i);
      }
      kick_lanes(v, f, kv, grain);
      kick_lanes(w, torque, kw, grain);
      if constexpr (Ahead) {
        // The next step's first half-kick and drift (drift_one), on the grains' lanes; the rod
        // spheres' keep their rows.
        kick_lanes(v, f, kv, grain);
        kick_lanes(w, torque, kw, grain);
        x.x = _mm512_mask_add_pd(x.x, grain, x.x, _mm512_mul_pd(dt, v.x));
        x.y = _mm512_mask_add_pd(x.y, grain, x.y, _mm512_mul_pd(dt, v.y));
        x.z = _mm512_mask_add_pd(x.z, grain, x.z, _mm512_mul_pd(dt, v.z));
        if (rod != 0) {
          // The rod spheres' placement at the next step, as drift_avx512's; their spin is kept.
          const Lanes3 ref = load3(p.ahead.x_ref + i);
          x.x = _mm512_mask_add_pd(x.x, rod, ref.x, _mm512_set1_pd(off.x));
          x.y = _mm512_mask_add_pd(x.y, rod, ref.y, _mm512_set1_pd(off.y));
          x.z = _mm512_mask_add_pd(x.z, rod, ref.z, _mm512_set1_pd(off.z));
          v.x = _mm512_mask_mov_pd(v.x, rod, _mm512_set1_pd(rod_v.x));
          v.y = _mm512_mask_mov_pd(v.y, rod, _mm512_set1_pd(rod_v.y));
          v.z = _mm512_mask_mov_pd(v.z, rod, _mm512_set1_pd(rod_v.z));
        }
        if (p.ahead.x_build != nullptr) {
          const Lanes3 xb = load3(p.ahead.x_build + i);
          const __m512d dx = _mm512_sub_pd(x.x, xb.x), dy = _mm512_sub_pd(x.y, xb.y), dz = _mm512_sub_pd(x.z, xb.z);
          const __m512d d2 =
              _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
          // As drift_avx512's maximum, the grains' and the rod spheres' apart.
          max_d2 = _mm512_mask_max_pd(max_d2, grain, d2, max_d2);
          if (rod != 0) max_rod = _mm512_mask_max_pd(max_rod, rod, d2, max_rod);
        }
        store_rows(p.ahead.position_radius + i, x.x, x.y, x.z, r);
        store_rows(p.ahead.velocity + i, v.x, v.y, v.z, m);
        store_rows(p.ahead.spin + i, w.x, w.y, w.z, _mm512_setzero_pd());
      } else {
        store3(p.v + i, v);
        store3(p.omega + i, w);
      }
    }
  }
  Moved out = lane_maxima(max_d2, max_rod);
  for (; i < end; ++i) {
    if constexpr (Ahead)
      finish_ahead_one(p, i, side_slot, floor_slot, out);
    else
      finish_one(p, i, side_slot, floor_slot);
  }
  return out;
}

[[RODPULL_AVX512_TARGET]] Moved finish_avx512(const FinishPass& p, std::size_t begin, std::size_t end) {
  return p.ahead.position_radius != nullptr ? finish_avx512_body<true>(p, begin, end)
                                            : finish_avx512_body<false>(p, begin, end);
}
#pragma GCC diagnostic pop
#endif

}  // namespace

double drift_particles(const DriftPass& pass, std::size_t begin, std::size_t end) {
#if defined(__x86_64__)
  if (avx512::cpu_has_avx512()) return drift_avx512(pass, begin, end);
#endif
  return drift_scalar(pass, begin, end);
}

double drift_particles_scalar(const DriftPass& pass, std::size_t begin, std::size_t end) {
  return drift_scalar(pass, begin, end);
}

Moved finish_particles(const FinishPass& pass, std::size_t begin, std::size_t end) {
#if defined(__x86_64__)
  // The gas's drag (a log, an exp and a power per grain) is written only in the scalar body.
  if (pass.gas == nullptr && avx512::cpu_has_avx512()) return finish_avx512(pass, begin, end);
#endif
  return finish_scalar(pass, begin, end);
}

Moved finish_particles_scalar(const FinishPass& pass, std::size_t begin, std::size_t end) {
  return finish_scalar(pass, begin, end);
}

Moved drift_particles_apart(const DriftPass& pass, std::size_t begin, std::size_t end) {
#if defined(__x86_64__)
  if (avx512::cpu_has_avx512()) return drift_apart_avx512(pass, begin, end);
#endif
  return drift_apart_scalar(pass, begin, end);
}

Moved drift_particles_apart_scalar(const DriftPass& pass, std::size_t begin, std::size_t end) {
  return drift_apart_scalar(pass, begin, end);
}

}  // namespace rodpull
