// SPDX-License-Identifier: MIT
#include "clothsim/mesh.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <string>

#include "detail/grouping.h"
#include "detail/normals.h"

namespace clothsim {

Status validate_mesh(const TriangleMesh& mesh) {
  if (mesh.positions.empty()) return make_error(ErrorCode::kInvalidArgument, "mesh has no vertices");
  if (mesh.triangles.empty()) return make_error(ErrorCode::kInvalidArgument, "mesh has no triangles");
  if (mesh.positions.size() >= std::numeric_limits<std::uint32_t>::max())
    return make_error(ErrorCode::kInvalidArgument, "mesh has too many vertices");
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    if (!mesh.positions[i].allFinite())
      return make_error(ErrorCode::kInvalidArgument, "vertex " + std::to_string(i) + " has a non-finite coordinate");
    if (!all_finite_below(mesh.positions[i], kMaxMeshCoordinate))
      return make_error(ErrorCode::kInvalidArgument, "vertex " + std::to_string(i) + " has a coordinate beyond 1e9");
  }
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

std::size_t drop_degenerate_triangles(TriangleMesh& mesh, Real min_triangle_area) {
  const std::size_t before = mesh.triangles.size();
  const auto degenerate = [&](const Triangle& t) {
    if (t.v[0] == t.v[1] || t.v[1] == t.v[2] || t.v[0] == t.v[2]) return true;
    const Vec3& a = mesh.positions[t.v[0]];
    const Vec3& b = mesh.positions[t.v[1]];
    const Vec3& c = mesh.positions[t.v[2]];
    const Real area = Real(0.5) * (b - a).cross(c - a).norm();
    return !(area > min_triangle_area);
  };
  mesh.triangles.erase(std::remove_if(mesh.triangles.begin(), mesh.triangles.end(), degenerate), mesh.triangles.end());
  return before - mesh.triangles.size();
}

void compute_vertex_normals(Span<const Vec3> positions, Span<const Triangle> triangles, std::vector<Vec3>& normals) {
  std::vector<Vec3> faces(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t)
    faces[t] = detail::face_normal(positions[triangles[t].v[0]], positions[triangles[t].v[1]], positions[triangles[t].v[2]]);
  const detail::Groups around = detail::group_by_key(triangles.size(), positions.size(), [&](std::size_t t, auto emit) {
    for (std::uint32_t v : triangles[t].v) emit(v, static_cast<std::uint32_t>(t));
  });
  normals.resize(positions.size());
  for (std::size_t v = 0; v < positions.size(); ++v) {
    Vec3 sum = Vec3::Zero();
    for (std::uint32_t k = around.begin[v]; k < around.begin[v + 1]; ++k) sum += faces[around.values[k]];
    normals[v] = detail::unit_normal(sum);
  }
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

std::vector<std::vector<std::uint32_t>> boundary_loops(const TriangleMesh& mesh) {
  // Edges used by one triangle, in that triangle's direction; next[a] = b walks a loop.
  std::vector<std::uint64_t> keys;
  keys.reserve(mesh.triangles.size() * 3);
  const auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); };
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) keys.push_back(key(t.v[k], t.v[(k + 1) % 3]));
  std::sort(keys.begin(), keys.end());
  const auto used_once = [&](std::uint64_t k) {
    const auto range = std::equal_range(keys.begin(), keys.end(), k);
    return range.second - range.first == 1;
  };
  std::vector<std::vector<std::uint32_t>> next(mesh.positions.size());
  for (const Triangle& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t.v[k], b = t.v[(k + 1) % 3];
      if (used_once(key(a, b))) next[a].push_back(b);
    }
  std::vector<std::vector<std::uint32_t>> loops;
  std::vector<std::uint8_t> used(mesh.positions.size(), 0);
  for (std::uint32_t start = 0; start < next.size(); ++start) {
    if (next[start].empty() || used[start]) continue;
    std::vector<std::uint32_t> loop;
    for (std::uint32_t v = start; !used[v];) {
      used[v] = 1;
      loop.push_back(v);
      // Where loops touch at a vertex (non-manifold), take any unused way on.
      std::uint32_t to = v;
      for (std::uint32_t w : next[v])
        if (!used[w] || w == start) {
          to = w;
          break;
        }
      if (to == v) break;
      v = to;
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

Geodesics geodesic_distances(const VertexAdjacency& adj, Span<const Vec3> positions, Span<const std::uint8_t> is_source) {
  const std::size_t n = is_source.size();
  Geodesics out;
  out.distance.assign(n, std::numeric_limits<Real>::infinity());
  out.nearest_source.assign(n, -1);
  using Item = std::pair<Real, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (std::size_t v = 0; v < n; ++v)
    if (is_source[v]) {
      out.distance[v] = 0;
      out.nearest_source[v] = static_cast<std::int32_t>(v);
      queue.push({Real(0), static_cast<std::uint32_t>(v)});
    }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > out.distance[v]) continue;
    for (std::uint32_t k = adj.begin[v]; k < adj.begin[v + 1]; ++k) {
      const std::uint32_t w = adj.neighbours[k];
      const Real nd = d + (positions[v] - positions[w]).norm();
      if (nd < out.distance[w]) {
        out.distance[w] = nd;
        out.nearest_source[w] = out.nearest_source[v];
        queue.push({nd, w});
      }
    }
  }
  return out;
}

VertexAdjacency vertex_adjacency(Span<const Edge> edges, std::size_t vertex_count) {
  detail::Groups g = detail::group_by_key(edges.size(), vertex_count, [&](std::size_t i, auto emit) {
    emit(edges[i].a, edges[i].b);
    emit(edges[i].b, edges[i].a);
  });
  return VertexAdjacency{std::move(g.begin), std::move(g.values)};
}

Aabb compute_bounds(Span<const Vec3> points) {
  Aabb box;
  for (const Vec3& p : points) box.grow(p);
  return box;
}

}  // namespace clothsim
