// SPDX-License-Identifier: MIT
//
// Limits stage: tethers (long-range attachments), max distance and backstop from the skinned
// position, then the speed clamp. Each projection Δx changes the velocity by Δx/h.
#include "stages/stages.h"

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "detail/simd_lanes.h"

namespace clothsim::detail {

#if defined(CLOTHSIM_AVX2_KERNELS)
namespace {

// Tethers [k, end) four at a time, lane by lane the arithmetic of the scalar loop below, in its
// order and without fused multiply-add: the same bits. Only for independent tethers (no two of
// a batch share a particle, and no anchor is written). Returns where it stopped.
__attribute__((target("avx2"))) std::size_t project_tethers_wide(const Tether* tether, std::size_t k, std::size_t end, SReal inv_h,
                                                                  double* x, double* v) {
  const __m256d ih = _mm256_set1_pd(inv_h);
  for (; k + 4 <= end; k += 4) {
    const Tether* t = tether + k;
    double* pp[4] = {x + 3 * std::size_t(t[0].particle), x + 3 * std::size_t(t[1].particle), x + 3 * std::size_t(t[2].particle),
                     x + 3 * std::size_t(t[3].particle)};
    double* pa[4] = {x + 3 * std::size_t(t[0].anchor), x + 3 * std::size_t(t[1].anchor), x + 3 * std::size_t(t[2].anchor),
                     x + 3 * std::size_t(t[3].anchor)};
    __m256d xp[3], xa[3];
    load_lanes(pp, xp[0], xp[1], xp[2]);
    load_lanes(pa, xa[0], xa[1], xa[2]);
    const __m256d d[3] = {_mm256_sub_pd(xp[0], xa[0]), _mm256_sub_pd(xp[1], xa[1]), _mm256_sub_pd(xp[2], xa[2])};
    const __m256d l2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(d[0], d[0]), _mm256_mul_pd(d[1], d[1])), _mm256_mul_pd(d[2], d[2]));
    const __m256d max_l = _mm256_set_pd(double(t[3].max_length), double(t[2].max_length), double(t[1].max_length), double(t[0].max_length));
    const int stretched = _mm256_movemask_pd(_mm256_cmp_pd(l2, _mm256_mul_pd(max_l, max_l), _CMP_NLE_UQ));
    if (stretched == 0) continue;
    const __m256d s = _mm256_div_pd(max_l, _mm256_sqrt_pd(l2));
    __m256d target[3], vel[3];
    double* pv[4] = {v + 3 * std::size_t(t[0].particle), v + 3 * std::size_t(t[1].particle), v + 3 * std::size_t(t[2].particle),
                     v + 3 * std::size_t(t[3].particle)};
    load_lanes(pv, vel[0], vel[1], vel[2]);
    for (int c = 0; c < 3; ++c) {
      target[c] = _mm256_add_pd(xa[c], _mm256_mul_pd(d[c], s));
      vel[c] = _mm256_add_pd(vel[c], _mm256_mul_pd(_mm256_sub_pd(target[c], xp[c]), ih));
    }
    if (stretched == 0xF) {
      store_lanes(pp, target[0], target[1], target[2]);
      store_lanes(pv, vel[0], vel[1], vel[2]);
      continue;
    }
    alignas(32) double tx[3][4], tv[3][4];
    for (int c = 0; c < 3; ++c) {
      _mm256_store_pd(tx[c], target[c]);
      _mm256_store_pd(tv[c], vel[c]);
    }
    for (int j = 0; j < 4; ++j)
      if ((stretched >> j) & 1)
        for (int c = 0; c < 3; ++c) {
          pp[j][c] = tx[c][j];
          pv[j][c] = tv[c][j];
        }
  }
  return k;
}

// state_finite's test on [0, n) of x and v, four lanes at a time; returns where it stopped.
__attribute__((target("avx2"))) std::size_t finite_wide(const double* x, const double* v, std::size_t n, bool& finite) {
  const __m256d sign = _mm256_set1_pd(-0.0), bound = _mm256_set1_pd(kMaxMagnitude);
  __m256d ok_x = _mm256_cmp_pd(bound, bound, _CMP_EQ_OQ), ok_v = ok_x;
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    ok_x = _mm256_and_pd(ok_x, _mm256_cmp_pd(_mm256_andnot_pd(sign, _mm256_loadu_pd(x + i)), bound, _CMP_LT_OQ));
    ok_v = _mm256_and_pd(ok_v, _mm256_cmp_pd(_mm256_andnot_pd(sign, _mm256_loadu_pd(v + i)), bound, _CMP_LT_OQ));
  }
  finite = _mm256_movemask_pd(_mm256_and_pd(ok_x, ok_v)) == 0xF;
  return i;
}

}  // namespace
#endif

void project_tethers(const Tether* tether, std::size_t count, bool wide, SReal inv_h, SVec3* x, SVec3* v) {
  std::size_t k = 0;
#if defined(CLOTHSIM_AVX2_KERNELS)
  if (wide && count >= 4) k = project_tethers_wide(tether, 0, count, inv_h, x[0].data(), v[0].data());  // x is null without particles
#else
  (void)wide;
#endif
  for (; k < count; ++k) {
    const Tether& t = tether[k];
    const SVec3 d = x[t.particle] - x[t.anchor];
    const SReal l2 = d.squaredNorm(), max_l = t.max_length;
    if (l2 <= max_l * max_l) continue;
    const SVec3 target = x[t.anchor] + d * (max_l / std::sqrt(l2));
    v[t.particle] += (target - x[t.particle]) * inv_h;
    x[t.particle] = target;
  }
}

void apply_limits(const StageInput& in, IndexRange tethers, IndexRange limited, Real alpha, SReal h, SimulationState& state) {
  const SpringNetwork& n = in.asset.network;
  const RegionMap& r = in.asset.regions;
  const SReal inv_h = 1 / h;
  SVec3* x = state.x.data();  // locals: through the vectors, every store would reload them
  SVec3* v = state.v.data();
  project_tethers(n.tethers.data() + tethers.begin, tethers.end - tethers.begin, in.wide_kernels && in.cooked.tethers_independent,
                  inv_h, x, v);
  for (std::size_t k = limited.begin; k < limited.end; ++k) {
    const std::uint32_t p = in.cooked.limited[k];
    const std::uint32_t vtx = n.particle_vertex[p];
    const SVec3 anchor = (state.skinned_prev[vtx] + alpha * (state.skinned[vtx] - state.skinned_prev[vtx])).cast<SReal>();
    SVec3 pos = x[p];
    const SReal max_d = r.max_distance[vtx];
    if (std::isfinite(max_d)) {
      const SVec3 d = pos - anchor;
      const SReal l2 = d.squaredNorm();
      if (l2 > max_d * max_d) pos = anchor + d * (max_d / std::sqrt(l2));
    }
    const Backstop& b = r.backstop[vtx];
    if (b.radius > 0) {
      const SVec3 normal = state.skinned_normals[vtx].cast<SReal>();
      const SVec3 centre = anchor - SReal(b.offset + b.radius) * normal;
      const SVec3 d = pos - centre;
      const SReal l2 = d.squaredNorm(), radius = b.radius;
      if (l2 < radius * radius) {
        const SReal l = std::sqrt(l2);
        pos = centre + (l > 1e-12 ? SVec3(d * (radius / l)) : SVec3(radius * normal));
      }
    }
    v[p] += (pos - x[p]) * inv_h;
    x[p] = pos;
  }
}

std::uint32_t clamp_speeds(const StageInput& in, IndexRange particles, SimulationState& state) {
  std::uint32_t clamped = 0;
  const SReal vmax = in.settings.max_speed;
  SVec3* v = state.v.data();  // a local: through the vector, every store would reload it
  for (std::size_t p = particles.begin; p < particles.end; ++p) clamped += clamp_speed(v[p], vmax);
  return clamped;
}

// Finite in double is not enough: the output is float, and a state beyond ~1e38 would reach
// the user as infinity.
// One comparison per coordinate and no branch: |c| < bound is false for NaN and infinity too.
bool state_finite(const StageInput& in, const SimulationState& state) {
  const std::size_t n = 3 * std::size_t(in.asset.network.dynamic_count);
  const SReal* x = n > 0 ? state.x[0].data() : nullptr;
  const SReal* v = n > 0 ? state.v[0].data() : nullptr;
  bool finite = true;
  std::size_t i = 0;
#if defined(CLOTHSIM_AVX2_KERNELS)
  if (in.wide_kernels) i = finite_wide(x, v, n, finite);
#endif
#if defined(__SSE2__)
  // Two lanes at a time (the compiler's -O2 cost model leaves this loop scalar): |c| < bound as
  // an ordered comparison, false for NaN.
  const __m128d sign = _mm_set1_pd(-0.0), bound = _mm_set1_pd(kMaxMagnitude);
  __m128d ok_x = _mm_cmpeq_pd(bound, bound), ok_v = ok_x;
  for (; i + 2 <= n; i += 2) {
    ok_x = _mm_and_pd(ok_x, _mm_cmplt_pd(_mm_andnot_pd(sign, _mm_loadu_pd(x + i)), bound));
    ok_v = _mm_and_pd(ok_v, _mm_cmplt_pd(_mm_andnot_pd(sign, _mm_loadu_pd(v + i)), bound));
  }
  finite &= _mm_movemask_pd(_mm_and_pd(ok_x, ok_v)) == 3;
#endif
  for (; i < n; ++i) finite &= (std::abs(x[i]) < kMaxMagnitude) & (std::abs(v[i]) < kMaxMagnitude);
  return finite;
}

// Squared lengths against squared bounds: no square root or division per spring.
bool overstretched(const StageInput& in, Real limit, const SimulationState& state) {
  const SReal hi = (1 + SReal(limit)) * (1 + SReal(limit));
  const SReal lo = limit < 1 ? (1 - SReal(limit)) * (1 - SReal(limit)) : SReal(-1);
  for (const Spring& s : in.asset.network.structural) {
    const SReal rest2 = SReal(s.rest_length) * SReal(s.rest_length);
    const SReal d2 = (state.x[s.a] - state.x[s.b]).squaredNorm();
    if (d2 > hi * rest2 || d2 < lo * rest2) return true;
  }
  return false;
}

}  // namespace clothsim::detail
