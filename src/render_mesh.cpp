// SPDX-License-Identifier: MIT
#include "clothsim/render_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "clothsim/colliders.h"
#include "clothsim/render_detail.h"
#include "clothsim/spatial_index.h"
#include "detail/bits.h"
#include "detail/copy_strided.h"
#include "detail/embedded_points.h"
#include "detail/normals.h"
#include "detail/render_features.h"

namespace clothsim {

Result<std::vector<EmbeddedPoint>> embed_render_mesh(const GarmentAsset& asset, const TriangleMesh& render, const RenderMeshSettings& settings) {
  if (Status s = validate_mesh(render); !s) return make_error(s.error().code, "render mesh: " + s.message());
  const TriangleMesh& sim = asset.mesh;
  if (sim.triangles.empty()) return make_error(ErrorCode::kInvalidArgument, "render mesh: the asset has no triangles to embed it in");
  if (!(settings.max_distance >= 0)) return make_error(ErrorCode::kInvalidArgument, "render mesh: max_distance must be >= 0");
  const Real reach = settings.max_distance > 0 ? settings.max_distance : Real(0.1) * compute_bounds(sim.positions).extent().norm();
  std::vector<Vec3> normals;
  compute_vertex_normals(sim.positions, sim.triangles, normals);
  const TriangleBvh bvh(sim.positions, sim.triangles);
  std::vector<Vec3> patches;
  if (settings.curved) {
    patches.resize(7 * sim.triangles.size());
    detail::curved_patches(sim.triangles, sim.positions, normals, patches);
  }
  const std::size_t n = render.positions.size();
  std::vector<EmbeddedPoint> out(n);
  std::uint32_t hint = std::numeric_limits<std::uint32_t>::max();
  for (std::size_t v = 0; v < n; ++v) {
    const Vec3& p = render.positions[v];
    const ClosestPoint cp = bvh.closest_point(p, reach, hint);
    if (!cp.found())
      return make_error(ErrorCode::kInvalidArgument, "render mesh: vertex " + std::to_string(v) + " is farther than " +
                                                         std::to_string(reach) + " m from the simulated mesh");
    hint = cp.triangle;
    const Triangle& t = sim.triangles[cp.triangle];
    const Vec3 nrm = interpolate(normals, t, cp.barycentric);
    const Real len = nrm.norm();
    Vec3 on_surface = cp.point;
    if (settings.curved) {
      const Vec3 corners[3] = {sim.positions[t.v[0]], sim.positions[t.v[1]], sim.positions[t.v[2]]};
      const Real w[3] = {cp.barycentric[0], cp.barycentric[1], cp.barycentric[2]};
      on_surface = detail::curved_point(corners, &patches[7 * std::size_t(cp.triangle)], w);
    }
    out[v] = {{t.v[0], t.v[1], t.v[2]},
              {cp.barycentric[0], cp.barycentric[1], cp.barycentric[2]},
              len > 0 ? (p - on_surface).dot(nrm) / len : Real(0), cp.triangle};
  }
  return out;
}

namespace detail {

void interpolate_embedded(Span<const EmbeddedPoint> points, Span<const Vec3> x, Span<const Vec3> n, Span<Vec3> positions,
                          Span<Vec3> normals) {
  // Plain float arithmetic on packed records: this runs over every render vertex each frame.
  const Real* xs = x.data()->data();
  const Real* ns = n.data()->data();
  Real* out_x = positions.data()->data();
  Real* out_n = normals.data()->data();
  const auto plain = [&](std::size_t v) {
    const EmbeddedPoint& e = points[v];
    const std::size_t i0 = 3 * std::size_t(e.corner[0]), i1 = 3 * std::size_t(e.corner[1]), i2 = 3 * std::size_t(e.corner[2]);
    const Real w0 = e.weight[0], w1 = e.weight[1], w2 = e.weight[2];
    Real nrm[3], len2 = 0;
    for (int k = 0; k < 3; ++k) {
      nrm[k] = w0 * ns[i0 + k] + w1 * ns[i1 + k] + w2 * ns[i2 + k];
      len2 += nrm[k] * nrm[k];
    }
    const Real scale = len2 > 0 ? Real(1) / std::sqrt(len2) : Real(0);
    for (int k = 0; k < 3; ++k) {
      nrm[k] *= scale;
      out_x[3 * v + k] = w0 * xs[i0 + k] + w1 * xs[i1 + k] + w2 * xs[i2 + k] + e.offset * nrm[k];
      out_n[3 * v + k] = nrm[k];
    }
  };
#if defined(__SSE2__)
  // The same operations on x, y, z in three lanes of one register (the same bits). Loads and
  // stores take four floats, the fourth the next vertex's x: a point on the last simulated vertex,
  // and the last point, go the plain way (a stray fourth lane is overwritten by the next point).
  const std::size_t last = x.size() - 1;
  for (std::size_t v = 0; v < points.size(); ++v) {
    const EmbeddedPoint& e = points[v];
    const std::uint32_t c0 = e.corner[0], c1 = e.corner[1], c2 = e.corner[2];
    if (v + 1 == points.size() || c0 >= last || c1 >= last || c2 >= last) {
      plain(v);
      continue;
    }
    const Real *x0 = xs + 3 * std::size_t(c0), *x1 = xs + 3 * std::size_t(c1), *x2 = xs + 3 * std::size_t(c2);
    const Real *n0 = ns + 3 * std::size_t(c0), *n1 = ns + 3 * std::size_t(c1), *n2 = ns + 3 * std::size_t(c2);
    const __m128 w0 = _mm_set1_ps(e.weight[0]), w1 = _mm_set1_ps(e.weight[1]), w2 = _mm_set1_ps(e.weight[2]);
    __m128 nrm = _mm_add_ps(_mm_add_ps(_mm_mul_ps(w0, _mm_loadu_ps(n0)), _mm_mul_ps(w1, _mm_loadu_ps(n1))), _mm_mul_ps(w2, _mm_loadu_ps(n2)));
    alignas(16) Real lane[4];
    _mm_store_ps(lane, nrm);
    const Real len2 = (lane[0] * lane[0] + lane[1] * lane[1]) + lane[2] * lane[2];
    const Real scale = len2 > 0 ? Real(1) / std::sqrt(len2) : Real(0);
    nrm = _mm_mul_ps(nrm, _mm_set1_ps(scale));
    const __m128 p = _mm_add_ps(_mm_add_ps(_mm_mul_ps(w0, _mm_loadu_ps(x0)), _mm_mul_ps(w1, _mm_loadu_ps(x1))), _mm_mul_ps(w2, _mm_loadu_ps(x2)));
    _mm_storeu_ps(out_x + 3 * v, _mm_add_ps(p, _mm_mul_ps(_mm_set1_ps(e.offset), nrm)));
    _mm_storeu_ps(out_n + 3 * v, nrm);
  }
#else
  for (std::size_t v = 0; v < points.size(); ++v) plain(v);
#endif
}

void curved_patches(Span<const Triangle> triangles, Span<const Vec3> x, Span<const Vec3> n, Span<Vec3> patches) {
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const std::uint32_t* v = triangles[t].v;
    // Each edge's thirds pulled onto its end's tangent plane, and a centre point lifted by half of
    // their mean's rise above the flat centre.
    const auto edge_point = [&](int i, int j) {
      const Vec3 &pi = x[v[i]], &pj = x[v[j]], &ni = n[v[i]];
      return Vec3((2 * pi + pj - (pj - pi).dot(ni) * ni) / Real(3));
    };
    Vec3* c = &patches[7 * t];
    c[0] = edge_point(0, 1), c[1] = edge_point(1, 0), c[2] = edge_point(1, 2);
    c[3] = edge_point(2, 1), c[4] = edge_point(2, 0), c[5] = edge_point(0, 2);
    const Vec3 mean = (c[0] + c[1] + c[2] + c[3] + c[4] + c[5]) / Real(6);
    c[6] = mean + (mean - (x[v[0]] + x[v[1]] + x[v[2]]) / Real(3)) / Real(2);
  }
}

Vec3 curved_point(const Vec3* p, const Vec3* c, const Real* w) {
  const Real a = w[0], b = w[1], d = w[2];
  return a * a * a * p[0] + b * b * b * p[1] + d * d * d * p[2] + 3 * a * a * b * c[0] + 3 * a * b * b * c[1] +
         3 * b * b * d * c[2] + 3 * b * d * d * c[3] + 3 * a * d * d * c[4] + 3 * a * a * d * c[5] + 6 * a * b * d * c[6];
}

void interpolate_embedded_curved(Span<const EmbeddedPoint> points, Span<const Vec3> patches, Span<const Vec3> x,
                                 Span<const Vec3> n, Span<Vec3> positions, Span<Vec3> normals) {
  for (std::size_t v = 0; v < points.size(); ++v) {
    const EmbeddedPoint& e = points[v];
    const Vec3 corners[3] = {x[e.corner[0]], x[e.corner[1]], x[e.corner[2]]};
    const Vec3 normal = unit_normal(e.weight[0] * n[e.corner[0]] + e.weight[1] * n[e.corner[1]] + e.weight[2] * n[e.corner[2]]);
    positions[v] = curved_point(corners, &patches[7 * std::size_t(e.triangle)], e.weight) + e.offset * normal;
    normals[v] = normal;
  }
}

void interpolate_embedded_values(Span<const EmbeddedPoint> points, Span<const Vec3> values, Span<Vec3> out) {
  for (std::size_t v = 0; v < points.size(); ++v) {
    const EmbeddedPoint& e = points[v];
    out[v] = e.weight[0] * values[e.corner[0]] + e.weight[1] * values[e.corner[1]] + e.weight[2] * values[e.corner[2]];
  }
}

}  // namespace detail

Result<RenderMesh> RenderMesh::create(std::shared_ptr<const GarmentAsset> asset, const TriangleMesh& render,
                                      const RenderMeshSettings& settings) {
  if (!asset) return make_error(ErrorCode::kInvalidArgument, "render mesh: no asset");
  Result<std::vector<EmbeddedPoint>> embedding = embed_render_mesh(*asset, render, settings);
  if (!embedding) return embedding.error();
  RenderMesh m;
  m.m_asset = std::move(asset);
  m.m_points = std::move(embedding.value());
  m.m_curved = settings.curved;
  if (settings.keep_out_of_proxies) m.m_keep_out = detail::RenderKeepOut(*m.m_asset, Span<const EmbeddedPoint>(m.m_points));
  if (m.m_curved) m.m_patches.resize(7 * m.m_asset->mesh.triangles.size());
  m.m_positions = render.positions;
  m.m_triangles = render.triangles;
  compute_vertex_normals(render.positions, render.triangles, m.m_normals);
  return m;
}

Status RenderMesh::set_detail(std::shared_ptr<const RenderDetail> detail) {
  if (detail) {
    const std::size_t nt = m_asset->mesh.triangles.size();
    bool fits = detail->triangle.size() == m_points.size() && detail->across.size() == 3 * nt &&
                detail->rest_length.size() == 3 * nt && detail->weights.size() == 3 * std::size_t(RenderDetail::kFeatures) * m_points.size();
    for (std::size_t v = 0; fits && v < m_points.size(); ++v) fits = detail->triangle[v] == m_points[v].triangle;
    for (std::size_t k = 0; fits && k < detail->across.size(); ++k) fits = detail->across[k] < std::int32_t(nt);
    if (!fits) return make_error(ErrorCode::kInvalidArgument, "render mesh: the detail was learned for another embedding");
    if (detail->curved != m_curved)
      return make_error(ErrorCode::kInvalidArgument, std::string("render mesh: the detail was learned on ") +
                                                         (detail->curved ? "curved patches" : "flat triangles"));
    m_records.resize(std::size_t(detail::kDetailRecord) * nt);
    m_faces.resize(std::max(nt, m_triangles.size()));
    constexpr int kF = RenderDetail::kFeatures, kPad = detail::kPaddedFeatures;
    m_detail_weights.assign(std::size_t(3 * kPad) * m_points.size(), 0.0f);
    for (std::size_t v = 0; v < m_points.size(); ++v)
      for (int k = 0; k < kF; ++k)
        for (int c = 0; c < 3; ++c)
          m_detail_weights[std::size_t(3 * kPad) * v + std::size_t(kPad * c + k)] = detail->weights[std::size_t(3 * kF) * v + std::size_t(3 * k + c)];
    detail::Groups around = detail::triangles_around_vertices(Span<const Triangle>(m_triangles), m_points.size());
    m_around_begin = std::move(around.begin);
    m_around = std::move(around.values);
  }
  m_detail = std::move(detail);
  return {};
}

Status RenderMesh::update(const Garment& garment) {
  if (&garment.asset() != m_asset.get()) return make_error(ErrorCode::kInvalidArgument, "render mesh: the garment is of another asset");
  if (m_curved) {
    detail::curved_patches(m_asset->mesh.triangles, garment.positions(), garment.normals(), Span<Vec3>(m_patches));
    detail::interpolate_embedded_curved(Span<const EmbeddedPoint>(m_points), Span<const Vec3>(m_patches), garment.positions(),
                                        garment.normals(), Span<Vec3>(m_positions), Span<Vec3>(m_normals));
  } else {
    detail::interpolate_embedded(Span<const EmbeddedPoint>(m_points), garment.positions(), garment.normals(),
                                 Span<Vec3>(m_positions), Span<Vec3>(m_normals));
  }
  if (m_detail) add_detail(garment);
  if (m_keep_out) m_keep_out->apply(garment, !m_curved && !m_detail, Span<const EmbeddedPoint>(m_points), Span<Vec3>(m_positions));
  return {};
}

void RenderMesh::add_detail(const Garment& garment) {
  const RenderDetail& d = *m_detail;
  const Span<const Triangle> triangles(m_asset->mesh.triangles);
  detail::detail_records(d, triangles, garment.positions(), garment.normals(), Span<Vec3>(m_faces.data(), triangles.size()),
                         Span<Real>(m_records));
  for (std::size_t v = 0; v < m_points.size(); ++v)
    m_positions[v] += detail::detail_offset(&m_detail_weights[std::size_t(3 * detail::kPaddedFeatures) * v],
                                            &m_records[std::size_t(detail::kDetailRecord) * d.triangle[v]]);
  detail::smooth_normals(Span<const Vec3>(m_positions), Span<const Triangle>(m_triangles), Span<const std::uint32_t>(m_around_begin),
                         Span<const std::uint32_t>(m_around), Span<Vec3>(m_faces.data(), m_triangles.size()), Span<Vec3>(m_normals));
}

Status RenderMesh::copy_positions(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const {
  return detail::copy_strided(positions(), dst, stride_bytes, capacity_bytes);
}
Status RenderMesh::copy_normals(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const {
  return detail::copy_strided(normals(), dst, stride_bytes, capacity_bytes);
}

}  // namespace clothsim
