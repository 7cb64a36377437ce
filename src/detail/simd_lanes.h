// SPDX-License-Identifier: MIT
//
// What the AVX2 kernels share: whether this CPU runs them, particles stored as packed xyz
// double triples gathered into (and scattered from) x, y, z lanes, four particles at a time, and
// float points of 16 bytes, eight at a time.
// x86-64 builds with GCC or Clang carry these kernels beside the scalar ones, chosen at run time.
#pragma once

#include <cstdlib>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define CLOTHSIM_AVX2_KERNELS 1
#include <immintrin.h>
#endif

namespace clothsim::detail {

/// A point as the float kernels read it: one aligned 16-byte load brings x, y, z and w (XPBD's
/// float pass: the inverse mass; the edge filter: unused).
struct alignas(16) FloatPoint {
  float x, y, z, w;
};

/// Whether the AVX2 kernels run on this CPU; CLOTHSIM_NO_AVX2 (any value) turns them off, e.g. to compare.
inline bool avx2_kernels_available() {
#if defined(CLOTHSIM_AVX2_KERNELS)
  return __builtin_cpu_supports("avx2") && std::getenv("CLOTHSIM_NO_AVX2") == nullptr;
#else
  return false;
#endif
}

#if defined(CLOTHSIM_AVX2_KERNELS)
/// Particles p[0..3] as x, y, z lanes: (x, y) as one 16-byte load, then z.
__attribute__((target("avx2"))) inline void load_lanes(double* const* p, __m256d& x, __m256d& y, __m256d& z) {
  const __m256d even = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p[0])), _mm_loadu_pd(p[2]), 1);
  const __m256d odd = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p[1])), _mm_loadu_pd(p[3]), 1);
  x = _mm256_unpacklo_pd(even, odd);
  y = _mm256_unpackhi_pd(even, odd);
  z = _mm256_set_pd(p[3][2], p[2][2], p[1][2], p[0][2]);
}

/// Writes lane j of x, y, z to particle p[j]: (x, y) as one 16-byte store, then z.
__attribute__((target("avx2"))) inline void store_lanes(double* const* p, __m256d x, __m256d y, __m256d z) {
  const __m256d even = _mm256_unpacklo_pd(x, y), odd = _mm256_unpackhi_pd(x, y);  // (x0 y0 x2 y2), (x1 y1 x3 y3)
  _mm_storeu_pd(p[0], _mm256_castpd256_pd128(even));
  _mm_storeu_pd(p[1], _mm256_castpd256_pd128(odd));
  _mm_storeu_pd(p[2], _mm256_extractf128_pd(even, 1));
  _mm_storeu_pd(p[3], _mm256_extractf128_pd(odd, 1));
  const __m128d z01 = _mm256_castpd256_pd128(z), z23 = _mm256_extractf128_pd(z, 1);
  _mm_storel_pd(p[0] + 2, z01);
  _mm_storeh_pd(p[1] + 2, z01);
  _mm_storel_pd(p[2] + 2, z23);
  _mm_storeh_pd(p[3] + 2, z23);
}

/// Points p[0..7] as x, y, z, w lanes: a 4×4 transpose in each half.
__attribute__((target("avx2"))) inline void load_lanes_f(const FloatPoint* const* p, __m256& x, __m256& y, __m256& z, __m256& w) {
  __m256 r[4];
  for (int j = 0; j < 4; ++j)
    r[j] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(&p[j]->x)), _mm_load_ps(&p[j + 4]->x), 1);
  const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);  // x0 x1 y0 y1, z0 z1 w0 w1
  const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
  x = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
  y = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
  z = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
  w = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
}

/// The inverse of load_lanes_f: lane j of x, y, z, w to point p[j].
__attribute__((target("avx2"))) inline void store_lanes_f(FloatPoint* const* p, __m256 x, __m256 y, __m256 z, __m256 w) {
  const __m256 t0 = _mm256_unpacklo_ps(x, y), t1 = _mm256_unpackhi_ps(x, y);  // x0 y0 x1 y1, x2 y2 x3 y3
  const __m256 t2 = _mm256_unpacklo_ps(z, w), t3 = _mm256_unpackhi_ps(z, w);
  const __m256 r[4] = {_mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0)), _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2)),
                       _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0)), _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2))};
  for (int j = 0; j < 4; ++j) {
    _mm_store_ps(&p[j]->x, _mm256_castps256_ps128(r[j]));
    _mm_store_ps(&p[j + 4]->x, _mm256_extractf128_ps(r[j], 1));
  }
}
#endif

}  // namespace clothsim::detail
