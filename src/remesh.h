// SPDX-License-Identifier: MIT
//
// Evening out a generated mesh (internal): surface nets and plane cuts leave edges far shorter
// than the grid spacing and needle triangles. Strain is measured per edge, so a 2 mm edge beside
// 2 cm ones turns a 2 mm collision push into a strain of 1; these passes remove such edges.
#pragma once

#include <functional>

#include "clothsim/mesh.h"

namespace clothsim::detail {

/// Collapses edges shorter than `min_length` (keeping the mesh manifold, the boundary on itself
/// and no triangle flipped), drops the vertices left unused and returns how many edges went.
/// Each sweep first drops triangles that share no edge with another and closes holes with a
/// perimeter below 4 × min_length.
std::size_t collapse_short_edges(TriangleMesh& mesh, Real min_length);

/// Closes holes of at most 8 edges whose perimeter is below `max_perimeter` (the grid leaves a
/// few), fanned from one corner. Returns how many were closed.
std::size_t fill_small_holes(TriangleMesh& mesh, Real max_perimeter);

/// Flips interior edges whose two opposite angles sum to more than π (Delaunay), where the two
/// triangles are nearly coplanar and the flip makes no duplicate edge. Returns the flips made.
std::size_t flip_to_delaunay(TriangleMesh& mesh);

/// Moves interior vertices toward their neighbours' centroid within their tangent plane, and
/// boundary vertices along the boundary toward their two boundary neighbours' midpoint (corners
/// sharper than about 30° stay), `iterations` times; `project` (when set) puts each moved
/// interior vertex back on the surface the mesh samples.
void relax_tangentially(TriangleMesh& mesh, int iterations, const std::function<void(Vec3&)>& project);

}  // namespace clothsim::detail
