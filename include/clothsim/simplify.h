// SPDX-License-Identifier: MIT
//
// A coarser simulation mesh made from a render-density garment: simulate coarse, draw fine
// (render_mesh.h drives the given mesh from the coarse one).
#pragma once

#include <cstddef>

#include "clothsim/mesh.h"
#include "clothsim/result.h"

namespace clothsim {

struct SimplifySettings {
  std::size_t target_vertices = 1000;  ///< About this many vertices.
  int relax_iterations = 3;  ///< Tangential smoothing passes after the collapses, kept on the input's surface.
};

/// Collapses the garment's shortest edges until about `target_vertices` remain (the closest of a
/// bisection on the collapse length), keeping it
/// manifold, its openings open, its boundary on itself and no triangle flipped; then evens the
/// triangles (Delaunay flips, tangential relaxation projected back onto the input). The result is
/// a new mesh (new vertex order) in the input's frame. Corners of the outline may be cut by up
/// to about one coarse edge (a flag pinned at its corners wants its own coarse mesh). A target at or above the input's vertex
/// count returns the input. Errors: an invalid mesh, a target below 16.
Result<TriangleMesh> simplify_mesh(const TriangleMesh& mesh, const SimplifySettings& settings = {});

}  // namespace clothsim
