// SPDX-License-Identifier: MIT
//
// Points embedded in a triangle mesh, moved with it (internal): RenderMesh's
// render vertices, and GarmentLod's particles of one level on another level's mesh.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/render_mesh.h"

namespace clothsim::detail {

/// Positions and unit normals of the embedded points on a mesh whose current positions and smooth
/// normals are `x` and `n` (one per simulated vertex); `positions` and `normals` have one entry
/// per point. Allocates nothing.
void interpolate_embedded(Span<const EmbeddedPoint> points, Span<const Vec3> x, Span<const Vec3> n, Span<Vec3> positions,
                          Span<Vec3> normals);

/// The barycentric blend of per-vertex `values` (velocities, say) at each embedded point, no offset.
void interpolate_embedded_values(Span<const EmbeddedPoint> points, Span<const Vec3> values, Span<Vec3> out);

}  // namespace clothsim::detail
