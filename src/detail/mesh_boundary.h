// SPDX-License-Identifier: MIT
//
// A garment as the surface of a layer (internal): its triangles wound to face away from the
// body, and its boundary per triangle as bits, which the inner-layer contacts and the
// layer-penetration metric use to tell a point past a garment's hem from one under its cloth.
#pragma once

#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "clothsim/asset.h"
#include "clothsim/mesh.h"

namespace clothsim::detail {

/// The asset's triangles, each wound so that its normal points the way of the body normals at
/// its corners' bound points (bind pose): away from the body.
inline std::vector<Triangle> wound_away_from_body(const GarmentAsset& a) {
  std::vector<Triangle> outward = a.mesh.triangles;
  for (Triangle& t : outward) {
    const Vec3 &p0 = a.mesh.positions[t.v[0]], &p1 = a.mesh.positions[t.v[1]], &p2 = a.mesh.positions[t.v[2]];
    const Vec3 away = a.bind_body_normals[t.v[0]] + a.bind_body_normals[t.v[1]] + a.bind_body_normals[t.v[2]];
    if ((p1 - p0).cross(p2 - p0).dot(away) < 0) std::swap(t.v[1], t.v[2]);
  }
  return outward;
}

/// Per triangle: bit k when edge (v[k], v[k+1]) belongs to no other triangle, bit 3 + k when
/// corner v[k] is on such an edge.
inline std::vector<std::uint8_t> boundary_bits(Span<const Triangle> triangles, std::size_t vertex_count) {
  std::unordered_map<std::uint64_t, std::uint32_t> uses;
  const auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b); };
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) ++uses[key(t.v[k], t.v[(k + 1) % 3])];
  std::vector<std::uint8_t> bits(triangles.size(), 0);
  std::vector<bool> boundary_vertex(vertex_count, false);
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (uses[key(triangles[t].v[k], triangles[t].v[(k + 1) % 3])] == 1) {
        bits[t] |= std::uint8_t(1u << k);
        boundary_vertex[triangles[t].v[k]] = boundary_vertex[triangles[t].v[(k + 1) % 3]] = true;
      }
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (boundary_vertex[triangles[t].v[k]]) bits[t] |= std::uint8_t(8u << k);
  return bits;
}

/// Whether a triangle's closest point, by its barycentric coordinates as
/// closest_point_on_triangle gives them (exact zeros off the face), is on the boundary `bits`
/// describe.
inline bool on_boundary(std::uint8_t bits, const Vec3& bary) {
  if (bits == 0) return false;
  int zeros = 0, vertex = 0, edge = 0;
  for (int k = 0; k < 3; ++k) {
    if (bary[k] == 0) {
      ++zeros;
      edge = (k + 1) % 3;  // the edge opposite corner k
    } else {
      vertex = k;
    }
  }
  if (zeros == 0) return false;
  return zeros == 1 ? (bits >> edge & 1u) != 0 : (bits >> (3 + vertex) & 1u) != 0;
}

}  // namespace clothsim::detail
