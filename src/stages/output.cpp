// SPDX-License-Identifier: MIT
//
// Output stage: positions, velocities and smooth normals in the garment's own vertex order.
#include "stages/stages.h"

#include <algorithm>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "detail/normals.h"

namespace clothsim::detail {

namespace {

constexpr std::size_t kBlock = SimulationAsset::kNormalBlock;

#if defined(__SSE2__)
// (x, y, z, 0) from three floats, reading none past them.
inline __m128 load_point(const Real* p) {
  return _mm_movelh_ps(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(p)), _mm_load_ss(p + 2));
}
// The first three floats of v, writing none past them.
inline void store_point(Real* p, __m128 v) {
  _mm_storel_pi(reinterpret_cast<__m64*>(p), v);
  _mm_store_ss(p + 2, _mm_movehl_ps(v, v));
}
// Four points' twelve coordinates from double to float (static_cast's rounding), two at a time.
inline void to_float_four(const SReal* from, Real* to) {
  for (int k = 0; k < 12; k += 4)
    _mm_storeu_ps(to + k, _mm_movelh_ps(_mm_cvtpd_ps(_mm_loadu_pd(from + k)), _mm_cvtpd_ps(_mm_loadu_pd(from + k + 2))));
}
inline __m128 yzx(__m128 v) { return _mm_shuffle_ps(v, v, _MM_SHUFFLE(3, 0, 2, 1)); }
inline __m128 zxy(__m128 v) { return _mm_shuffle_ps(v, v, _MM_SHUFFLE(3, 1, 0, 2)); }
#endif

}  // namespace

void write_output(const StageInput& in, IndexRange vertices, Real dt, SimulationState& state) {
  const SpringNetwork& n = in.asset.network;
  const Real inv_dt = dt > 0 ? 1 / dt : Real(0);
  const std::int32_t* particle = n.vertex_particle.data();
  for (std::size_t vtx = vertices.begin; vtx < vertices.end; ++vtx) {
    const std::int32_t p = particle[vtx];
#if defined(__SSE2__)
    // Four vertices of four consecutive particles: twelve coordinates converted two at a time.
    if (p >= 0 && vtx + 4 <= vertices.end && particle[vtx + 1] == p + 1 && particle[vtx + 2] == p + 2 && particle[vtx + 3] == p + 3) {
      to_float_four(state.x[std::size_t(p)].data(), state.positions[vtx].data());
      to_float_four(state.v[std::size_t(p)].data(), state.velocities[vtx].data());
      vtx += 3;
      continue;
    }
#endif
    if (p >= 0) {
      state.positions[vtx] = state.x[static_cast<std::size_t>(p)].cast<Real>();
      state.velocities[vtx] = state.v[static_cast<std::size_t>(p)].cast<Real>();
    } else {
      state.positions[vtx] = state.skinned[vtx];
      state.velocities[vtx] = (state.skinned[vtx] - state.skinned_prev[vtx]) * inv_dt;
    }
  }
}

void face_normals(const StageInput& in, IndexRange triangles, const SimulationState& state, StepScratch& scratch) {
  const std::vector<Triangle>& tris = in.asset.mesh.triangles;
#if defined(__SSE2__)
  const Real* x = state.positions.data()->data();
  const std::size_t last = state.positions.size() - 1;
  // One load of four floats, the fourth the next vertex's x (its lane in the normal is not used),
  // except at the last vertex, which has none after it.
  const auto point = [&](std::uint32_t v) { return v < last ? _mm_loadu_ps(x + 3 * std::size_t(v)) : load_point(x + 3 * last); };
  for (std::size_t t = triangles.begin; t < triangles.end; ++t) {
    const __m128 a = point(tris[t].v[0]);
    const __m128 e1 = _mm_sub_ps(point(tris[t].v[1]), a), e2 = _mm_sub_ps(point(tris[t].v[2]), a);
    // face_normal's products and differences lane by lane: the same bits.
    _mm_store_ps(scratch.face_normals[t].n, _mm_sub_ps(_mm_mul_ps(yzx(e1), zxy(e2)), _mm_mul_ps(zxy(e1), yzx(e2))));
  }
#else
  const std::vector<Vec3>& x = state.positions;
  for (std::size_t t = triangles.begin; t < triangles.end; ++t) {
    const Vec3 n = detail::face_normal(x[tris[t].v[0]], x[tris[t].v[1]], x[tris[t].v[2]]);
    scratch.face_normals[t] = {{n[0], n[1], n[2], 0}};
  }
#endif
}

// Four vertices at a time, each summing its faces in its own order (the padding adds +0, which
// leaves a sum that started at +0 unchanged): the bits of compute_vertex_normals, without the
// latency of one sum after another.
void vertex_normals(const StageInput& in, IndexRange blocks, const StepScratch& scratch, SimulationState& state) {
  const std::uint32_t* begin = in.cooked.normal_block_begin.data();
  const std::uint32_t* faces = in.cooked.normal_block_faces.data();
  const FaceNormal* fn = scratch.face_normals.data();
  const std::size_t nv = state.normals.size();
  for (std::size_t b = blocks.begin; b < blocks.end; ++b) {
    const std::size_t first = b * kBlock, count = std::min(kBlock, nv - first);
#if defined(__SSE2__)
    __m128 s0 = _mm_setzero_ps(), s1 = s0, s2 = s0, s3 = s0;
    for (std::uint32_t k = begin[b]; k < begin[b + 1]; k += kBlock) {
      s0 = _mm_add_ps(s0, _mm_load_ps(fn[faces[k]].n));
      s1 = _mm_add_ps(s1, _mm_load_ps(fn[faces[k + 1]].n));
      s2 = _mm_add_ps(s2, _mm_load_ps(fn[faces[k + 2]].n));
      s3 = _mm_add_ps(s3, _mm_load_ps(fn[faces[k + 3]].n));
    }
    // unit_normal's operations in its order, on the four at once.
    __m128 x = s0, y = s1, z = s2, w = s3;
    _MM_TRANSPOSE4_PS(x, y, z, w);
    const __m128 len2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z));
    const __m128 inv = _mm_div_ps(_mm_set1_ps(1), _mm_sqrt_ps(len2));
    const int direct = _mm_movemask_ps(_mm_and_ps(_mm_cmpgt_ps(len2, _mm_set1_ps(Real(1e-30))),
                                                  _mm_cmple_ps(len2, _mm_set1_ps(std::numeric_limits<Real>::max()))));
    x = _mm_mul_ps(x, inv);
    y = _mm_mul_ps(y, inv);
    z = _mm_mul_ps(z, inv);
    _MM_TRANSPOSE4_PS(x, y, z, w);
    Real* out = state.normals[first].data();
    if (direct == 0xF && count == kBlock) {  // each store's fourth float is the next vertex's x, written next
      _mm_storeu_ps(out, x);
      _mm_storeu_ps(out + 3, y);
      _mm_storeu_ps(out + 6, z);
      store_point(out + 9, w);
      continue;
    }
    const __m128 unit[kBlock] = {x, y, z, w}, sum[kBlock] = {s0, s1, s2, s3};
    for (std::size_t j = 0; j < count; ++j) {
      if (direct >> j & 1) {
        store_point(out + 3 * j, unit[j]);
      } else {
        alignas(16) Real s[4];
        _mm_store_ps(s, sum[j]);
        state.normals[first + j] = detail::unit_normal(Vec3(s[0], s[1], s[2]));
      }
    }
#else
    for (std::size_t j = 0; j < count; ++j) {
      Vec3 sum = Vec3::Zero();
      for (std::uint32_t k = begin[b] + j; k < begin[b + 1]; k += kBlock) sum += Vec3(fn[faces[k]].n[0], fn[faces[k]].n[1], fn[faces[k]].n[2]);
      state.normals[first + j] = detail::unit_normal(sum);
    }
#endif
  }
}

void all_normals(const StageInput& in, StepScratch& scratch, SimulationState& state) {
  face_normals(in, {0, in.asset.mesh.triangles.size()}, state, scratch);
  vertex_normals(in, {0, in.cooked.normal_block_begin.size() - 1}, scratch, state);
}

}  // namespace clothsim::detail
