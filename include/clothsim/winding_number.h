// SPDX-License-Identifier: MIT
//
// Generalised winding number of a triangle soup (Jacobson et al. 2013), evaluated fast with a
// BVH whose far nodes are replaced by their dipole (Barill et al. 2018, first order): "inside"
// that stays meaningful on open meshes and on bodies made of several overlapping meshes, where
// the sign of the closest triangle's normal is not.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/mesh.h"
#include "clothsim/types.h"

namespace clothsim {

/// Exact winding number of one triangle about p: its signed solid angle over 4π (Van Oosterom and
/// Strackee). Positive when the triangle, wound counter-clockwise, faces away from p.
Real triangle_winding_number(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

class WindingNumber {
 public:
  /// Indexes the geometry (copied). `accuracy` is Barill's β: a node is replaced by its dipole
  /// when the query is farther than β times the node's radius from its centre (2 is within about
  /// 1e-2 of the exact value on the bodies measured in docs/fitting.md).
  WindingNumber(Span<const Vec3> positions, Span<const Triangle> triangles, Real accuracy = 2);

  /// Sum over the triangles: about 1 inside a closed outward-facing surface, 0 outside, between
  /// for open ones. Thread-safe.
  Real at(const Vec3& p) const;
  /// The exact sum, O(triangles): the reference the fast one is tested against.
  Real exact_at(const Vec3& p) const;

 private:
  struct Node {
    Vec3 centre = Vec3::Zero();  ///< Area-weighted centroid of the node's triangles.
    Vec3 area_normal = Vec3::Zero();  ///< Sum of the triangles' area vectors (a·n).
    Real radius = 0;  ///< Farthest corner from the centre.
    std::uint32_t first = 0, count = 0;  ///< Triangle range for a leaf; children for an inner node.
    bool leaf = true;
  };
  Real node_sum(std::uint32_t node, const Vec3& p) const;

  std::vector<Vec3> m_positions;
  std::vector<Triangle> m_triangles;  ///< Reordered so that each leaf's are contiguous.
  std::vector<Node> m_nodes;
  Real m_accuracy2 = 4;
};

}  // namespace clothsim
