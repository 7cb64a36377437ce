// SPDX-License-Identifier: MIT
#include "clothsim/render_mesh.h"

#include <string>

#include "clothsim/spatial_index.h"
#include "detail/copy_strided.h"

namespace clothsim {

Result<RenderEmbedding> embed_render_mesh(const GarmentAsset& asset, const TriangleMesh& render, const RenderMeshSettings& settings) {
  if (Status s = validate_mesh(render); !s) return make_error(s.error().code, "render mesh: " + s.message());
  const TriangleMesh& sim = asset.mesh;
  if (sim.triangles.empty()) return make_error(ErrorCode::kInvalidArgument, "render mesh: the asset has no triangles to embed it in");
  if (!(settings.max_distance >= 0)) return make_error(ErrorCode::kInvalidArgument, "render mesh: max_distance must be >= 0");
  const Real reach = settings.max_distance > 0 ? settings.max_distance : Real(0.1) * compute_bounds(sim.positions).extent().norm();
  std::vector<Vec3> normals;
  compute_vertex_normals(sim.positions, sim.triangles, normals);
  const TriangleBvh bvh(sim.positions, sim.triangles);
  RenderEmbedding out;
  const std::size_t n = render.positions.size();
  out.triangle.resize(n);
  out.barycentric.resize(n);
  out.offset.resize(n);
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
    out.triangle[v] = cp.triangle;
    out.barycentric[v] = cp.barycentric;
    out.offset[v] = len > 0 ? (p - cp.point).dot(nrm) / len : Real(0);
  }
  return out;
}

Result<RenderMesh> RenderMesh::create(std::shared_ptr<const GarmentAsset> asset, const TriangleMesh& render,
                                      const RenderMeshSettings& settings) {
  if (!asset) return make_error(ErrorCode::kInvalidArgument, "render mesh: no asset");
  Result<RenderEmbedding> embedding = embed_render_mesh(*asset, render, settings);
  if (!embedding) return embedding.error();
  RenderMesh m;
  m.m_asset = std::move(asset);
  m.m_embedding = std::move(embedding.value());
  m.m_positions = render.positions;
  compute_vertex_normals(render.positions, render.triangles, m.m_normals);
  return m;
}

Status RenderMesh::update(const Garment& garment) {
  if (&garment.asset() != m_asset.get()) return make_error(ErrorCode::kInvalidArgument, "render mesh: the garment is of another asset");
  const Span<const Vec3> x = garment.positions(), n = garment.normals();
  const std::vector<Triangle>& tris = m_asset->mesh.triangles;
  for (std::size_t v = 0; v < m_positions.size(); ++v) {
    const Triangle& t = tris[m_embedding.triangle[v]];
    const Vec3& b = m_embedding.barycentric[v];
    const Vec3 normal = (b[0] * n[t.v[0]] + b[1] * n[t.v[1]] + b[2] * n[t.v[2]]).normalized();
    m_positions[v] = b[0] * x[t.v[0]] + b[1] * x[t.v[1]] + b[2] * x[t.v[2]] + m_embedding.offset[v] * normal;
    m_normals[v] = normal;
  }
  return {};
}

Status RenderMesh::copy_positions(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const {
  return detail::copy_strided(positions(), dst, stride_bytes, capacity_bytes);
}
Status RenderMesh::copy_normals(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const {
  return detail::copy_strided(normals(), dst, stride_bytes, capacity_bytes);
}

}  // namespace clothsim
