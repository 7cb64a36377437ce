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
    std::uint32_t first = 0;  ///< Leaf: its first packet in m_packets; inner node: left child.
    std::uint32_t count = 0;  ///< Leaf: triangle count; 0 for an inner node.
    std::uint32_t right = 0;  ///< Inner node: right child.
  };
  /// Four triangles of one leaf by coordinate, so that one pass of plain loops (vectorised by the
  /// compiler, no branches) bounds all four distances; only a triangle that may beat the best so
  /// far gets the exact (branchy) test. Short leaves repeat their last triangle.
  struct TrianglePacket {
    static constexpr int kWidth = 4;
    Real ax[kWidth], ay[kWidth], az[kWidth];  ///< Vertex a.
    Real ux[kWidth], uy[kWidth], uz[kWidth];  ///< b - a.
    Real vx[kWidth], vy[kWidth], vz[kWidth];  ///< c - a.
    Real uu[kWidth], uv[kWidth], vv[kWidth];  ///< Dot products of the edges.
    Real inv_det[kWidth];                     ///< 1 / (uu·vv - uv²).
    Real regular[kWidth];                     ///< 0 for a nearly degenerate triangle: bound 0.
    Real inv_uu[kWidth], inv_vv[kWidth], inv_ww[kWidth];  ///< 1 / squared lengths of ab, ac, bc.
    std::uint32_t triangle[kWidth];
  };
  std::uint32_t build_node(std::uint32_t first, std::uint32_t count, std::vector<std::uint32_t>& order,
                           const std::vector<Vec3>& centroids);
  void add_packets(Node& leaf, const std::uint32_t* triangles);
  /// Exact test of one triangle; it becomes `best` when closer (or the first within best_d2).
  void test_triangle(std::uint32_t id, const Vec3& p, Real& best_d2, ClosestPoint& best) const;
  void test_leaf(const Node& leaf, const Vec3& p, Real& best_d2, ClosestPoint& best) const;

  std::vector<Vec3> m_positions;
  std::vector<Triangle> m_triangles;
  std::vector<Node> m_nodes;
  std::vector<TrianglePacket> m_packets;
};

}  // namespace clothsim
