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

/// The inner control points of the curved (PN, Vlachos et al. 2001) patch through each
/// triangle's corners x and unit normals n: 7 per triangle into `patches` (sized 7 × triangles).
void curved_patches(Span<const Triangle> triangles, Span<const Vec3> x, Span<const Vec3> n, Span<Vec3> patches);
/// The point at barycentric weights `w` of the patch with corners p[3] and inner control points c[7].
Vec3 curved_point(const Vec3* p, const Vec3* c, const Real* w);

/// interpolate_embedded on the patches (curved_patches of the current x and n); the points'
/// offsets must have been measured from the rest mesh's patches (embed_render_mesh with `curved`).
void interpolate_embedded_curved(Span<const EmbeddedPoint> points, Span<const Vec3> patches, Span<const Vec3> x,
                                 Span<const Vec3> n, Span<Vec3> positions, Span<Vec3> normals);

/// The barycentric blend of per-vertex `values` (velocities, say) at each embedded point, no offset.
void interpolate_embedded_values(Span<const EmbeddedPoint> points, Span<const Vec3> values, Span<Vec3> out);

}  // namespace clothsim::detail
