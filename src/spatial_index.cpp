// SPDX-License-Identifier: MIT
#include "clothsim/spatial_index.h"

#include <algorithm>
#include <cmath>

namespace clothsim {

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3& bary) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const Real d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    bary = Vec3(1, 0, 0);
    return a;
  }
  const Vec3 bp = p - b;
  const Real d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    bary = Vec3(0, 1, 0);
    return b;
  }
  const Real vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const Real v = d1 / (d1 - d3);
    bary = Vec3(1 - v, v, 0);
    return a + v * ab;
  }
  const Vec3 cp = p - c;
  const Real d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    bary = Vec3(0, 0, 1);
    return c;
  }
  const Real vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const Real w = d2 / (d2 - d6);
    bary = Vec3(1 - w, 0, w);
    return a + w * ac;
  }
  const Real va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const Real w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    bary = Vec3(0, 1 - w, w);
    return b + w * (c - b);
  }
  const Real denom = va + vb + vc;
  if (!(std::abs(denom) > Real(1e-30))) {  // degenerate (zero-area) triangle: nearest vertex
    const Real da = (p - a).squaredNorm(), db = (p - b).squaredNorm(), dc = (p - c).squaredNorm();
    if (da <= db && da <= dc) {
      bary = Vec3(1, 0, 0);
      return a;
    }
    if (db <= dc) {
      bary = Vec3(0, 1, 0);
      return b;
    }
    bary = Vec3(0, 0, 1);
    return c;
  }
  const Real inv = 1 / denom;
  const Real v = vb * inv, w = vc * inv;
  bary = Vec3(1 - v - w, v, w);
  return a + ab * v + ac * w;
}

TriangleBvh::TriangleBvh(Span<const Vec3> positions, Span<const Triangle> triangles)
    : m_positions(positions.begin(), positions.end()), m_triangles(triangles.begin(), triangles.end()) {
  const std::size_t n = m_triangles.size();
  m_order.resize(n);
  std::vector<Vec3> centroids(n);
  for (std::size_t t = 0; t < n; ++t) {
    m_order[t] = static_cast<std::uint32_t>(t);
    const Triangle& tri = m_triangles[t];
    centroids[t] = (m_positions[tri.v[0]] + m_positions[tri.v[1]] + m_positions[tri.v[2]]) / Real(3);
  }
  if (n == 0) return;
  m_nodes.reserve(2 * n);
  build_node(0, static_cast<std::uint32_t>(n), centroids);
}

std::uint32_t TriangleBvh::build_node(std::uint32_t first, std::uint32_t count, std::vector<Vec3>& centroids) {
  const std::uint32_t index = static_cast<std::uint32_t>(m_nodes.size());
  m_nodes.emplace_back();
  Aabb bounds, centre_bounds;
  for (std::uint32_t i = first; i < first + count; ++i) {
    const Triangle& tri = m_triangles[m_order[i]];
    for (std::uint32_t v : tri.v) bounds.grow(m_positions[v]);
    centre_bounds.grow(centroids[m_order[i]]);
  }
  m_nodes[index].bounds = bounds;
  constexpr std::uint32_t kLeafSize = 8;
  if (count <= kLeafSize) {
    m_nodes[index].first = first;
    m_nodes[index].count = count;
    return index;
  }
  int axis = 0;
  const Vec3 ext = centre_bounds.extent();
  if (ext.y() > ext.x()) axis = 1;
  if (ext.z() > ext[axis]) axis = 2;
  const std::uint32_t mid = first + count / 2;
  std::nth_element(m_order.begin() + first, m_order.begin() + mid, m_order.begin() + first + count,
                   [&](std::uint32_t a, std::uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
  const std::uint32_t left = build_node(first, mid - first, centroids);
  const std::uint32_t right = build_node(mid, first + count - mid, centroids);
  m_nodes[index].first = left;
  m_nodes[index].right = right;
  m_nodes[index].count = 0;
  return index;
}

ClosestPoint TriangleBvh::closest_point(const Vec3& p, Real max_distance, std::uint32_t hint) const {
  ClosestPoint best;
  if (m_nodes.empty() || !p.allFinite()) return best;
  Real best_d2 = std::isfinite(max_distance) ? max_distance * max_distance : std::numeric_limits<Real>::infinity();
  if (hint < m_triangles.size()) {
    const Triangle& tri = m_triangles[hint];
    Vec3 bary;
    const Vec3 q = closest_point_on_triangle(p, m_positions[tri.v[0]], m_positions[tri.v[1]], m_positions[tri.v[2]], bary);
    const Real d2 = (q - p).squaredNorm();
    if (d2 <= best_d2) {
      best_d2 = d2;
      best.triangle = hint;
      best.barycentric = bary;
      best.point = q;
    }
  }
  const auto box_d2 = [&](const Aabb& b) {
    const Vec3 d = (b.min - p).cwiseMax(p - b.max).cwiseMax(Vec3::Zero());
    return d.squaredNorm();
  };
  // Depth is O(log n) for median splits; 64 levels covers any mesh that fits in memory. Each
  // entry carries its box distance, computed once when its parent ordered its children.
  struct Entry {
    std::uint32_t node;
    Real d2;
  };
  Entry stack[64];
  int top = 0;
  stack[top++] = {0, box_d2(m_nodes[0].bounds)};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.d2 > best_d2) continue;
    const Node& node = m_nodes[e.node];
    if (node.count > 0) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
        const std::uint32_t t = m_order[i];
        const Triangle& tri = m_triangles[t];
        Vec3 bary;
        const Vec3 q = closest_point_on_triangle(p, m_positions[tri.v[0]], m_positions[tri.v[1]], m_positions[tri.v[2]], bary);
        const Real d2 = (q - p).squaredNorm();
        if (d2 < best_d2 || (!best.found() && d2 <= best_d2)) {
          best_d2 = d2;
          best.triangle = t;
          best.barycentric = bary;
          best.point = q;
        }
      }
      continue;
    }
    // Visit the nearer child first: push it last.
    const Real dl = box_d2(m_nodes[node.first].bounds);
    const Real dr = box_d2(m_nodes[node.right].bounds);
    if (dl <= dr) {
      if (dr <= best_d2) stack[top++] = {node.right, dr};
      if (dl <= best_d2) stack[top++] = {node.first, dl};
    } else {
      if (dl <= best_d2) stack[top++] = {node.first, dl};
      if (dr <= best_d2) stack[top++] = {node.right, dr};
    }
  }
  if (best.found()) best.distance = std::sqrt(best_d2);
  return best;
}

}  // namespace clothsim
