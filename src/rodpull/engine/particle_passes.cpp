#include "rodpull/engine/particle_passes.hpp"

#include <algorithm>
#include <cstring>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

// Compiled with -ffp-contract=off (src/rodpull/CMakeLists.txt): a fused multiply-add would round
// v + (dt/2m) F once where the scalar pass rounds twice.

namespace rodpull {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are read as packed doubles");
static_assert(sizeof(PackedRow) == 4 * sizeof(double), "PackedRow arrays are written as packed doubles");

namespace {

/// One particle of the pass, as Simulation's drift did it: the order of every operation fixes
/// the bits the AVX-512 body must give.
[[gnu::always_inline]] inline void drift_one(const DriftPass& p, std::size_t i, double& max_d2) {
  Vec3 xi, vi, wi = p.omega[i];
  if (p.kinematic[i]) {
    xi = p.x_ref[i] + p.rod_offset;
    vi = p.rod_velocity;
  } else {
    vi = p.v[i] + p.kick_v[i] * p.force[i];
    xi = p.x[i] + p.dt * vi;
    wi += p.kick_omega[i] * p.torque[i];
    p.omega[i] = wi;
  }
  p.x[i] = xi;
  p.v[i] = vi;
  if (p.x_build != nullptr) max_d2 = std::max(max_d2, norm2(xi - p.x_build[i]));
  const double r = p.radius[i];
  p.position_radius[i] = {xi.x, xi.y, xi.z, r};
  p.velocity[i] = {vi.x, vi.y, vi.z, p.mass[i]};
  p.spin_radius[i] = {wi.x * r, wi.y * r, wi.z * r, 0.0};
}

double drift_scalar(const DriftPass& p, std::size_t begin, std::size_t end) {
  double max_d2 = 0.0;
  for (std::size_t i = begin; i < end; ++i) drift_one(p, i, max_d2);
  return max_d2;
}

#if defined(__x86_64__)
#if defined(__AVX512F__)
#define RODPULL_AVX512_TARGET
#else
#define RODPULL_AVX512_TARGET gnu::target("arch=x86-64-v4"),
#endif
// GCC 12's AVX-512 intrinsics pass _mm512_undefined_pd() as the unused merge source, which
// -Wuninitialized reports at every use (GCC bug 105593, fixed in GCC 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

/// Eight particles' 3-vectors as one vector per component.
struct Lanes3 {
  __m512d x, y, z;
};

/// Eight consecutive Vec3 (24 doubles) into components: two permutes per component, the
/// first picking from the first 16 doubles, the second completing from the last 8.
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline Lanes3 load3(const Vec3* at) {
  const double* d = &at->x;
  const __m512d a0 = _mm512_loadu_pd(d), a1 = _mm512_loadu_pd(d + 8), a2 = _mm512_loadu_pd(d + 16);
  Lanes3 out;
  out.x = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a0, _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), a1),
                                 _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13), a2);
  out.y = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a0, _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), a1),
                                 _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14), a2);
  out.z = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a0, _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), a1),
                                 _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15), a2);
  return out;
}

/// load3's inverse.
[[RODPULL_AVX512_TARGET gnu::always_inline]] inline void store3(Vec3* at, const Lanes3& v) {
  double* d = &at->x;
  _mm512_storeu_pd(d, _mm512_permutex2var_pd(
                          _mm512_permutex2var_pd(v.x, _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10), v.y),
                          _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7), v.z));
  _mm512_storeu_pd(d + 8, _mm512_permutex2var_pd(
                              _mm512_permutex2var_pd(v.x, _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5), v.y),
                              _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7), v.z));
  _mm512_storeu_pd(d + 16, _mm512_permutex2var_pd(
                               _mm512_permutex2var_pd(v.x, _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0), v.y),
                               _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15), v.z));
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

/// drift_one on eight particles, lane by lane the same operations; a rod sphere's lanes take
/// the placement by a blend.
[[RODPULL_AVX512_TARGET]] double drift_avx512(const DriftPass& p, std::size_t begin, std::size_t end) {
  constexpr std::size_t kLanes = 8;
  const __m512d dt = _mm512_set1_pd(p.dt);
  const __m512d off_x = _mm512_set1_pd(p.rod_offset.x), off_y = _mm512_set1_pd(p.rod_offset.y),
                off_z = _mm512_set1_pd(p.rod_offset.z);
  const __m512d rod_vx = _mm512_set1_pd(p.rod_velocity.x), rod_vy = _mm512_set1_pd(p.rod_velocity.y),
                rod_vz = _mm512_set1_pd(p.rod_velocity.z);
  __m512d max_d2 = _mm512_setzero_pd();
  std::size_t i = begin;
  for (; i + kLanes <= end; i += kLanes) {
    std::uint64_t kin_bytes;
    std::memcpy(&kin_bytes, p.kinematic + i, sizeof kin_bytes);
    const __m128i kin_vec = _mm_cvtsi64_si128(static_cast<long long>(kin_bytes));
    const auto rod = static_cast<__mmask8>(_mm_test_epi8_mask(kin_vec, kin_vec));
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
      max_d2 = _mm512_max_pd(d2, max_d2);
    }
    const __m512d r = _mm512_loadu_pd(p.radius + i);
    store_rows(p.position_radius + i, xi.x, xi.y, xi.z, r);
    store_rows(p.velocity + i, vi.x, vi.y, vi.z, _mm512_loadu_pd(p.mass + i));
    store_rows(p.spin_radius + i, _mm512_mul_pd(wi.x, r), _mm512_mul_pd(wi.y, r), _mm512_mul_pd(wi.z, r),
               _mm512_setzero_pd());
  }
  // A maximum is exact in any order.
  alignas(64) double lanes[kLanes];
  _mm512_store_pd(lanes, max_d2);
  double out = 0.0;
  for (const double m : lanes) out = std::max(out, m);
  for (; i < end; ++i) drift_one(p, i, out);
  return out;
}
#pragma GCC diagnostic pop
#endif

}  // namespace

double drift_particles(const DriftPass& pass, std::size_t begin, std::size_t end) {
#if defined(__x86_64__)
  static const bool avx512 = __builtin_cpu_supports("x86-64-v4");
  if (avx512) return drift_avx512(pass, begin, end);
#endif
  return drift_scalar(pass, begin, end);
}

double drift_particles_scalar(const DriftPass& pass, std::size_t begin, std::size_t end) {
  return drift_scalar(pass, begin, end);
}

}  // namespace rodpull
