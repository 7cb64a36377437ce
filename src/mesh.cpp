// SPDX-License-Identifier: MIT
#include "clothsim/mesh.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace clothsim {

Status validate_mesh(const TriangleMesh& mesh) {
  if (mesh.positions.empty()) return make_error(ErrorCode::kInvalidArgument, "mesh has no vertices");
  if (mesh.triangles.empty()) return make_error(ErrorCode::kInvalidArgument, "mesh has no triangles");
  if (mesh.positions.size() >= std::numeric_limits<std::uint32_t>::max())
    return make_error(ErrorCode::kInvalidArgument, "mesh has too many vertices");
  for (std::size_t i = 0; i < mesh.positions.size(); ++i)
    if (!mesh.positions[i].allFinite())
      return make_error(ErrorCode::kInvalidArgument, "vertex " + std::to_string(i) + " has a non-finite coordinate");
  const std::size_t n = mesh.positions.size();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t].v)
      if (v >= n)
        return make_error(ErrorCode::kInvalidArgument, "triangle " + std::to_string(t) + " uses vertex " +
                                                           std::to_string(v) + " of " + std::to_string(n));
  if (!mesh.colors.empty() && mesh.colors.size() != n)
    return make_error(ErrorCode::kInvalidArgument, "mesh has " + std::to_string(mesh.colors.size()) +
                                                       " colours for " + std::to_string(n) + " vertices");
  for (std::size_t i = 0; i < mesh.colors.size(); ++i)
    if (!mesh.colors[i].allFinite())
      return make_error(ErrorCode::kInvalidArgument, "colour " + std::to_string(i) + " is not finite");
  return {};
}

std::size_t drop_degenerate_triangles(TriangleMesh& mesh, Real min_area) {
  const std::size_t before = mesh.triangles.size();
  const auto degenerate = [&](const Triangle& t) {
    if (t.v[0] == t.v[1] || t.v[1] == t.v[2] || t.v[0] == t.v[2]) return true;
    const Vec3& a = mesh.positions[t.v[0]];
    const Vec3& b = mesh.positions[t.v[1]];
    const Vec3& c = mesh.positions[t.v[2]];
    const Real area = Real(0.5) * (b - a).cross(c - a).norm();
    return !(area > min_area);
  };
  mesh.triangles.erase(std::remove_if(mesh.triangles.begin(), mesh.triangles.end(), degenerate), mesh.triangles.end());
  return before - mesh.triangles.size();
}

void compute_vertex_normals_into(Span<const Vec3> positions, Span<const Triangle> triangles, Span<Vec3> normals) {
  for (Vec3& n : normals) n.setZero();
  for (const Triangle& t : triangles) {
    const Vec3& a = positions[t.v[0]];
    const Vec3& b = positions[t.v[1]];
    const Vec3& c = positions[t.v[2]];
    const Vec3 n = (b - a).cross(c - a);  // length = 2 × area: area weighting for free
    normals[t.v[0]] += n;
    normals[t.v[1]] += n;
    normals[t.v[2]] += n;
  }
  for (Vec3& n : normals) {
    const Real len2 = n.squaredNorm();
    if (len2 > Real(1e-30))
      n /= std::sqrt(len2);
    else
      n.setZero();
  }
}

void compute_vertex_normals(Span<const Vec3> positions, Span<const Triangle> triangles, std::vector<Vec3>& normals) {
  normals.resize(positions.size());
  compute_vertex_normals_into(positions, triangles, normals);
}

std::vector<Edge> unique_edges(Span<const Triangle> triangles) {
  std::vector<Edge> edges;
  edges.reserve(triangles.size() * 3);
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t.v[k], b = t.v[(k + 1) % 3];
      if (a == b) continue;
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  edges.erase(std::unique(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.a == y.a && x.b == y.b; }),
              edges.end());
  return edges;
}

Aabb compute_bounds(Span<const Vec3> points) {
  Aabb box;
  for (const Vec3& p : points) box.grow(p);
  return box;
}

}  // namespace clothsim
