#pragma once
/// \file AVX-512 helpers shared by the engine's vectorised passes (pair_forces.cpp,
/// particle_passes.cpp), for x86-64 builds only; internal to those two files.
///
/// Their functions are compiled for x86-64-v4 in a portable build. A build for an AVX-512 CPU
/// (-march=native, the `native` preset) targets it everywhere already, and naming the narrower
/// x86-64-v4 there would forbid inlining the intrinsics, which carry the build's target.
#include <immintrin.h>

#include "rodpull/core/vec3.hpp"

#if defined(__AVX512F__)
#define RODPULL_AVX512_TARGET
#else
#define RODPULL_AVX512_TARGET gnu::target("arch=x86-64-v4"),
#endif

namespace rodpull::avx512 {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are read as packed doubles");

/// Whether the AVX-512 bodies run here (x86-64-v4), asked once per process.
inline bool cpu_has_avx512() {
  static const bool avx512 = __builtin_cpu_supports("x86-64-v4");
  return avx512;
}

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
  _mm512_storeu_pd(d,
                   _mm512_permutex2var_pd(_mm512_permutex2var_pd(v.x, _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10), v.y),
                                          _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7), v.z));
  _mm512_storeu_pd(d + 8,
                   _mm512_permutex2var_pd(_mm512_permutex2var_pd(v.x, _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5), v.y),
                                          _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7), v.z));
  _mm512_storeu_pd(
      d + 16, _mm512_permutex2var_pd(_mm512_permutex2var_pd(v.x, _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0), v.y),
                                     _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15), v.z));
}

#pragma GCC diagnostic pop

}  // namespace rodpull::avx512
