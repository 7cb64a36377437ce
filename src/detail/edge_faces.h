// SPDX-License-Identifier: MIT
//
// Each edge of a triangle mesh once, with its one or two faces (internal): the spring network's
// shear and bending springs and hinges, and a render detail's triangle across each edge.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "clothsim/types.h"

namespace clothsim::detail {

constexpr std::uint32_t kNoFace = std::numeric_limits<std::uint32_t>::max();

struct EdgeFaces {
  std::uint32_t a, b;  // a < b
  std::uint32_t opposite[2] = {kNoFace, kNoFace};  ///< Each face's third vertex.
  std::uint32_t face[2] = {kNoFace, kNoFace};
};

/// The edges of `tris` (vertices below `vertex_count`) in order of (a, b); a third face of a
/// non-manifold edge is left out.
std::vector<EdgeFaces> edges_with_faces(const std::vector<Triangle>& tris, std::size_t vertex_count);

}  // namespace clothsim::detail
