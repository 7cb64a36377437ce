// SPDX-License-Identifier: MIT
#include "collision/edge_filter.h"

#include <algorithm>
#include <cmath>

#include "detail/bits.h"
#include "detail/simd_lanes.h"

namespace clothsim::detail {

bool edge_filter_available() { return avx2_kernels_available(); }

namespace {
FloatPoint to_float(const SVec3& p) {
  return FloatPoint{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 0};
}
}  // namespace

#if defined(CLOTHSIM_AVX2_KERNELS)
__attribute__((target("avx2"))) void points_to_float(const SVec3* x, std::size_t count, FloatPoint* out) {
  static_assert(sizeof(SVec3) == 3 * sizeof(double), "packed xyz doubles");
  // Four doubles from each point (its x, y, z and the next one's x): the last point on its own.
  const __m128 xyz = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1));
  std::size_t p = 0;
  for (; p + 1 < count; ++p)
    _mm_store_ps(&out[p].x, _mm_and_ps(_mm256_cvtpd_ps(_mm256_loadu_pd(x[p].data())), xyz));
  for (; p < count; ++p) out[p] = to_float(x[p]);
}
#else
void points_to_float(const SVec3* x, std::size_t count, FloatPoint* out) {
  for (std::size_t p = 0; p < count; ++p) out[p] = to_float(x[p]);
}
#endif

namespace {
// Margins that keep the filters a superset of the exact test despite their other rounding
// (another order of operations, products by reciprocals): distances 0.1 % and 10 µm longer, edge
// parameters 10⁻³ beyond (0, 1), and every pair whose answer turns on a near tie kept (nearly
// parallel segments, a closest point near an end of the axis, where the exact test's branches
// may go the other way).
constexpr float kRelative = 1e-3f, kAbsolute = 1e-5f, kParameter = 1e-3f, kParallel = 1e-4f;
}  // namespace

#if defined(CLOTHSIM_AVX2_KERNELS)
namespace {

struct Lanes3 {
  __m256 x, y, z;
};

__attribute__((target("avx2"))) inline __m256 dot(const Lanes3& a, const Lanes3& b) {
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(a.x, b.x), _mm256_mul_ps(a.y, b.y)), _mm256_mul_ps(a.z, b.z));
}
__attribute__((target("avx2"))) inline Lanes3 sub(const Lanes3& a, const Lanes3& b) {
  return {_mm256_sub_ps(a.x, b.x), _mm256_sub_ps(a.y, b.y), _mm256_sub_ps(a.z, b.z)};
}
// a + s b
__attribute__((target("avx2"))) inline Lanes3 add_scaled(const Lanes3& a, __m256 s, const Lanes3& b) {
  return {_mm256_add_ps(a.x, _mm256_mul_ps(s, b.x)), _mm256_add_ps(a.y, _mm256_mul_ps(s, b.y)),
          _mm256_add_ps(a.z, _mm256_mul_ps(s, b.z))};
}
__attribute__((target("avx2"))) inline __m256 clamp01(__m256 v) {
  return _mm256_min_ps(_mm256_max_ps(v, _mm256_setzero_ps()), _mm256_set1_ps(1));
}
__attribute__((target("avx2"))) inline Lanes3 broadcast(const Vec3& v) {
  return {_mm256_set1_ps(v.x()), _mm256_set1_ps(v.y()), _mm256_set1_ps(v.z())};
}
}  // namespace

__attribute__((target("avx2"))) std::size_t filter_edges(const Edge* edges, std::size_t count,
                                                         const FloatPoint* points, const RoundAxis* shapes,
                                                         std::size_t shape_count, std::uint32_t* kept_edges,
                                                         std::uint64_t* kept_shapes) {
  std::size_t kept = 0;
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1), half_one = _mm256_set1_ps(0.5f);
  const __m256 grow = _mm256_set1_ps(1 + kRelative), pad = _mm256_set1_ps(kAbsolute);
  const __m256 below = _mm256_set1_ps(-kParameter), above = _mm256_set1_ps(1 + kParameter);
  for (std::size_t i = 0; i < count; i += 8) {
    const std::size_t n = std::min<std::size_t>(8, count - i);
    const FloatPoint* pa[8];
    const FloatPoint* pb[8];
    for (std::size_t j = 0; j < 8; ++j) {  // a short last group repeats its last edge
      const Edge& e = edges[i + std::min(j, n - 1)];
      pa[j] = points + e.a;
      pb[j] = points + e.b;
    }
    Lanes3 a, b;
    __m256 unused;
    load_lanes_f(pa, a.x, a.y, a.z, unused);
    load_lanes_f(pb, b.x, b.y, b.z, unused);
    const Lanes3 d1 = sub(b, a);
    const __m256 aa = dot(d1, d1), inv_aa = _mm256_div_ps(one, aa);
    const Lanes3 mid = add_scaled(a, half_one, d1);
    const __m256 half = _mm256_mul_ps(half_one, _mm256_sqrt_ps(aa));
    const unsigned valid = (1u << n) - 1;
    std::uint64_t lanes[8] = {};  // bit k: shape k may touch lane's edge
    unsigned any = 0;             // the lanes with a bit
    // The edges' bounding spheres against each axis inflated by its reach, first for every shape
    // (most pairs end here, and without a branch each), then the closer test where one passed.
    unsigned near_lanes[64];
    std::uint64_t near_shapes = 0;
    for (std::size_t k = 0; k < shape_count; ++k) {
      const RoundAxis& s = shapes[k];
      const Lanes3 from_bottom = sub(mid, broadcast(s.bottom)), axis = broadcast(s.axis);
      const __m256 along = clamp01(_mm256_mul_ps(dot(from_bottom, axis), _mm256_set1_ps(s.inv_axis2)));
      const Lanes3 off_axis = add_scaled(from_bottom, _mm256_sub_ps(zero, along), axis);
      const __m256 limit = _mm256_add_ps(_mm256_mul_ps(_mm256_add_ps(_mm256_set1_ps(s.reach), half), grow), pad);
      near_lanes[k] = static_cast<unsigned>(
                          _mm256_movemask_ps(_mm256_cmp_ps(dot(off_axis, off_axis), _mm256_mul_ps(limit, limit), _CMP_LE_OQ))) &
                      valid;
      near_shapes |= std::uint64_t(near_lanes[k] != 0) << k;
    }
    for (; near_shapes != 0; near_shapes &= near_shapes - 1) {
      const std::size_t k = lowest_set_bit(near_shapes);
      const RoundAxis& s = shapes[k];
      const Lanes3 bottom = broadcast(s.bottom), axis = broadcast(s.axis);
      const __m256 inv_e = _mm256_set1_ps(s.inv_axis2), reach = _mm256_set1_ps(s.reach);
      // The exact test's closest points of the edge and the axis (closest_points_on_segments).
      const Lanes3 r = sub(a, bottom);
      const __m256 c = dot(d1, r);
      __m256 s_raw, t, tie;
      const float e2 = s.axis.squaredNorm();
      if (e2 <= 1e-12f) {  // a sphere: the exact test's single-point branch
        s_raw = _mm256_mul_ps(_mm256_sub_ps(zero, c), inv_aa);
        t = zero;
        tie = _mm256_cmp_ps(aa, _mm256_set1_ps(1e-11f), _CMP_LE_OQ);
      } else {
        const __m256 e = _mm256_set1_ps(e2), f = dot(axis, r), bb = dot(d1, axis);
        const __m256 ae = _mm256_mul_ps(aa, e);
        const __m256 denom = _mm256_sub_ps(ae, _mm256_mul_ps(bb, bb));
        const __m256 s0_raw = _mm256_div_ps(_mm256_sub_ps(_mm256_mul_ps(bb, f), _mm256_mul_ps(c, e)), denom);
        const __m256 t0 = _mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(bb, clamp01(s0_raw)), f), inv_e);
        const __m256 s_low = _mm256_mul_ps(_mm256_sub_ps(zero, c), inv_aa);  // t clamped to 0
        const __m256 s_high = _mm256_mul_ps(_mm256_sub_ps(bb, c), inv_aa);   // t clamped to 1
        s_raw = _mm256_blendv_ps(_mm256_blendv_ps(s0_raw, s_low, _mm256_cmp_ps(t0, zero, _CMP_LT_OQ)), s_high,
                                 _mm256_cmp_ps(t0, one, _CMP_GT_OQ));
        t = clamp01(t0);
        const __m256 parallel = _mm256_cmp_ps(
            denom, _mm256_max_ps(_mm256_mul_ps(_mm256_set1_ps(kParallel), ae), _mm256_set1_ps(1e-11f)), _CMP_LE_OQ);
        const __m256 at_end = _mm256_or_ps(
            _mm256_cmp_ps(_mm256_andnot_ps(_mm256_set1_ps(-0.0f), t0), _mm256_set1_ps(kParameter), _CMP_LT_OQ),
            _mm256_cmp_ps(_mm256_andnot_ps(_mm256_set1_ps(-0.0f), _mm256_sub_ps(t0, one)), _mm256_set1_ps(kParameter),
                          _CMP_LT_OQ));
        tie = _mm256_or_ps(parallel, at_end);
      }
      const Lanes3 p = add_scaled(a, clamp01(s_raw), d1), q = add_scaled(bottom, t, axis);
      const Lanes3 gap = sub(p, q);
      const __m256 limit = _mm256_add_ps(_mm256_mul_ps(reach, grow), pad);
      const __m256 inside = _mm256_and_ps(
          _mm256_and_ps(_mm256_cmp_ps(s_raw, below, _CMP_GT_OQ), _mm256_cmp_ps(s_raw, above, _CMP_LT_OQ)),
          _mm256_cmp_ps(dot(gap, gap), _mm256_mul_ps(limit, limit), _CMP_LT_OQ));
      unsigned mask = static_cast<unsigned>(_mm256_movemask_ps(_mm256_or_ps(tie, inside))) & near_lanes[k];
      any |= mask;
      for (; mask != 0; mask &= mask - 1) lanes[lowest_set_bit(mask)] |= std::uint64_t(1) << k;
    }
    for (; any != 0; any &= any - 1) {
      const std::size_t j = lowest_set_bit(any);
      kept_edges[kept] = static_cast<std::uint32_t>(i + j);
      kept_shapes[kept++] = lanes[j];
    }
  }
  return kept;
}
#else
std::size_t filter_edges(const Edge*, std::size_t count, const FloatPoint*, const RoundAxis*, std::size_t shape_count,
                         std::uint32_t* kept_edges, std::uint64_t* kept_shapes) {
  // Built without the wide filter: every pair goes to the exact test.
  const std::uint64_t all = shape_count >= 64 ? ~std::uint64_t{0} : (std::uint64_t(1) << shape_count) - 1;
  for (std::size_t i = 0; i < count; ++i) {
    kept_edges[i] = static_cast<std::uint32_t>(i);
    kept_shapes[i] = all;
  }
  return count;
}
#endif

bool segment_clear_of_box(const Vec3& from, const Vec3& to, const Vec3& lo, const Vec3& hi, Real reach) {
  // Separating axes of a segment and a box: the box's three, then the segment's direction
  // crossed with each (Ericson, Real-Time Collision Detection, 5.3.3).
  const Vec3 extent = Real(0.5) * (hi - lo) + Vec3::Constant(reach * (1 + kRelative) + kAbsolute);
  const Vec3 m = Real(0.5) * (from + to) - Real(0.5) * (lo + hi);
  const Vec3 d = Real(0.5) * (to - from);
  const Vec3 ad = d.cwiseAbs() + Vec3::Constant(Real(1e-6));  // the slack keeps a near-parallel segment's cross axes safe
  if (std::abs(m.x()) > extent.x() + ad.x() || std::abs(m.y()) > extent.y() + ad.y() || std::abs(m.z()) > extent.z() + ad.z())
    return true;
  if (std::abs(m.y() * d.z() - m.z() * d.y()) > extent.y() * ad.z() + extent.z() * ad.y()) return true;
  if (std::abs(m.z() * d.x() - m.x() * d.z()) > extent.x() * ad.z() + extent.z() * ad.x()) return true;
  return std::abs(m.x() * d.y() - m.y() * d.x()) > extent.x() * ad.y() + extent.y() * ad.x();
}

}  // namespace clothsim::detail
