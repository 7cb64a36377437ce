// SPDX-License-Identifier: MIT
//
// Limits stage: tethers (long-range attachments), max distance and backstop from the skinned
// position, then the speed clamp. Each projection Δx changes the velocity by Δx/h.
#include "stages/stages.h"

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace clothsim::detail {

void apply_limits(const StageInput& in, IndexRange tethers, IndexRange limited, Real alpha, Real h, SimulationState& state) {
  const SpringNetwork& n = in.asset.network;
  const RegionMap& r = in.asset.regions;
  const SReal inv_h = 1 / SReal(h);
  SVec3* x = state.x.data();  // locals: through the vectors, every store would reload them
  SVec3* v = state.v.data();
  const Tether* tether = n.tethers.data();
  for (std::size_t k = tethers.begin; k < tethers.end; ++k) {
      const Tether& t = tether[k];
      const SVec3 d = x[t.particle] - x[t.anchor];
      const SReal l2 = d.squaredNorm(), max_l = t.max_length;
      if (l2 <= max_l * max_l) continue;
      const SVec3 target = x[t.anchor] + d * (max_l / std::sqrt(l2));
      v[t.particle] += (target - x[t.particle]) * inv_h;
      x[t.particle] = target;
    }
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
  const SReal vmax = in.settings.max_speed, vmax2 = vmax * vmax;
  SVec3* v = state.v.data();  // a local: through the vector, every store would reload it
  for (std::size_t p = particles.begin; p < particles.end; ++p) {
    const SReal s2 = v[p].squaredNorm();
    if (s2 > vmax2) {
      v[p] *= vmax / std::sqrt(s2);
      ++clamped;
    }
  }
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
#if defined(__SSE2__)
  // Two lanes at a time (the compiler's -O2 cost model leaves this loop scalar): |c| < bound as
  // an ordered comparison, false for NaN.
  const __m128d sign = _mm_set1_pd(-0.0), bound = _mm_set1_pd(kMaxMagnitude);
  __m128d ok_x = _mm_cmpeq_pd(bound, bound), ok_v = ok_x;
  for (; i + 2 <= n; i += 2) {
    ok_x = _mm_and_pd(ok_x, _mm_cmplt_pd(_mm_andnot_pd(sign, _mm_loadu_pd(x + i)), bound));
    ok_v = _mm_and_pd(ok_v, _mm_cmplt_pd(_mm_andnot_pd(sign, _mm_loadu_pd(v + i)), bound));
  }
  finite = _mm_movemask_pd(_mm_and_pd(ok_x, ok_v)) == 3;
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
