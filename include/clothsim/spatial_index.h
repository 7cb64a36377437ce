// SPDX-License-Identifier: MIT
//
// Bounding volume hierarchy over a triangle mesh for closest-point queries: binding a garment to
// a body is O(n log m) instead of the seed's O(n·m).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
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
  TriangleBvh();  ///< Empty: finds nothing.
  /// Builds over the given geometry (copied). Degenerate triangles are fine. Copies share the
  /// built (immutable) hierarchy.
  TriangleBvh(Span<const Vec3> positions, Span<const Triangle> triangles);

  /// Closest point within `search_radius` (not found beyond it). `hint` is a triangle likely to be
  /// close (e.g. the answer for a neighbouring query point): it bounds the search from the start.
  ClosestPoint closest_point(const Vec3& p, Real search_radius = std::numeric_limits<Real>::infinity(),
                             std::uint32_t hint = std::numeric_limits<std::uint32_t>::max()) const;

  std::size_t triangle_count() const { return triangles().size(); }
  const std::vector<Vec3>& positions() const;
  const std::vector<Triangle>& triangles() const;

 private:
  struct Data;  // nodes and triangle packets (spatial_index.cpp)
  std::shared_ptr<const Data> m_data;
};

}  // namespace clothsim
