// SPDX-License-Identifier: MIT
//
// A garment as an offset surface of a body's skin: the level set {distance to the skin =
// offset(p)} of the space outside the skin (reached from the box's boundary, so that overlapping
// or open body parts and pockets between them make no inner sheets), extracted by surface nets
// on a grid, projected onto the exact offset, cut by planes and reduced to one piece.
#pragma once

#include <functional>
#include <vector>

#include "clothsim/body.h"
#include "clothsim/mesh.h"
#include "clothsim/result.h"
#include "clothsim/spatial_index.h"

namespace clothsim::detail {

/// Keeps the side (p − point)·normal <= 0. With `side` >= 0 it only cuts points whose skin
/// belongs to that arm (`arm_side` of the spec == 1 + side), so that a sleeve's plane leaves
/// the torso beyond it alone.
struct CutPlane {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitY();
  int side = -1;
};

struct OffsetSurfaceSpec {
  Aabb box;          ///< Where the garment can be (the grid covers it plus a margin).
  Real spacing = 0;  ///< Grid spacing (m): about the garment's edge length.
  std::function<Real(const Vec3&)> offset;  ///< Wanted distance from the skin (m), > 0.
  Real max_offset = 0;                      ///< Largest value `offset` returns.
  std::vector<CutPlane> cuts;
  /// Per body joint: 0, or 1 + side for an arm's joints (BodyLandmarks::arm_side).
  std::vector<std::uint8_t> arm_side;
  bool ignore_arms = false;  ///< Offset from the skin without the arms (trousers under hanging hands).
  Vec3 seed = Vec3::Zero();  ///< The piece kept is the one nearest this point.
};

Result<TriangleMesh> offset_surface(const Body& body, const OffsetSurfaceSpec& spec);

}  // namespace clothsim::detail
