// SPDX-License-Identifier: MIT
//
// Bounding volume hierarchy over a triangle mesh for closest-point queries: binding a garment to
// a body is O(n log m) instead of the seed's O(n·m).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "clothsim/mesh.h"
#include "clothsim/types.h"

namespace clothsim {

/// The closest point on a triangle mesh to a query point.
struct ClosestPoint {
  std::uint32_t triangle = std::numeric_limits<std::uint32_t>::max();
  Vec3 barycentric = Vec3::Zero();  ///< Weights of the triangle's three vertices.
  Vec3 point = Vec3::Zero();
  Real distance = std::numeric_limits<Real>::infinity();
  bool found() const { return triangle != std::numeric_limits<std::uint32_t>::max(); }
};

/// Closest point on triangle (a, b, c) to p, with barycentric weights (Ericson, RTCD 5.1.5).
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3& barycentric);

class TriangleBvh {
 public:
  TriangleBvh() = default;
  /// Builds over the given geometry (copied). Degenerate triangles are fine.
  TriangleBvh(Span<const Vec3> positions, Span<const Triangle> triangles);

  /// Closest point within `max_distance` (not found beyond it). `hint` is a triangle likely to be
  /// close (e.g. the answer for a neighbouring query point): it bounds the search from the start.
  ClosestPoint closest_point(const Vec3& p, Real max_distance = std::numeric_limits<Real>::infinity(),
                             std::uint32_t hint = std::numeric_limits<std::uint32_t>::max()) const;

  std::size_t triangle_count() const { return m_triangles.size(); }
  const std::vector<Vec3>& positions() const { return m_positions; }
  const std::vector<Triangle>& triangles() const { return m_triangles; }

 private:
  struct Node {
    Aabb bounds;
    std::uint32_t first = 0;  ///< Leaf: first triangle in m_order; inner node: left child.
    std::uint32_t count = 0;  ///< Leaf: triangle count; 0 for an inner node.
    std::uint32_t right = 0;  ///< Inner node: right child.
  };
  std::uint32_t build_node(std::uint32_t first, std::uint32_t count, std::vector<Vec3>& centroids);

  std::vector<Vec3> m_positions;
  std::vector<Triangle> m_triangles;
  std::vector<std::uint32_t> m_order;
  std::vector<Node> m_nodes;
};

}  // namespace clothsim
