// SPDX-License-Identifier: MIT
//
// Triangle mesh: the garment's and the body's geometry, and the checks every input goes through.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "clothsim/result.h"
#include "clothsim/types.h"

namespace clothsim {

/// Indexed triangle mesh. "#V by 3" positions, "#F by 3" indices (as arrays of small structs).
struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;
  /// Optional per-vertex RGBA colours in [0, 1] (empty or one per vertex). The regions module
  /// reads them as a painted mask.
  std::vector<Vec4> colors;

  std::size_t vertex_count() const { return positions.size(); }
  std::size_t triangle_count() const { return triangles.size(); }
};

/// Checks a mesh for user-input errors: no vertices or triangles, coordinates not finite or beyond 1e9,
/// indices out of range, a colour array of the wrong size.
Status validate_mesh(const TriangleMesh& mesh);

/// Removes triangles with repeated indices or (near) zero area, returning how many were removed.
/// `min_triangle_area` is in m² and is compared against the triangle's area.
std::size_t drop_degenerate_triangles(TriangleMesh& mesh, Real min_triangle_area = Real(1e-12));

/// Area-weighted vertex normals (unit length; zero for vertices with no non-degenerate triangle).
/// `normals` is resized to the vertex count.
void compute_vertex_normals(Span<const Vec3> positions, Span<const Triangle> triangles, std::vector<Vec3>& normals);

/// A per-vertex quantity (smooth normals, say) at a point of a triangle given by its barycentric
/// weights (not normalised: a blend of unit normals is shorter than one).
inline Vec3 interpolate(Span<const Vec3> per_vertex, const Triangle& t, const Vec3& barycentric) {
  return barycentric[0] * per_vertex[t.v[0]] + barycentric[1] * per_vertex[t.v[1]] +
         barycentric[2] * per_vertex[t.v[2]];
}

/// Each undirected edge once, as (smaller, larger) vertex index pairs, sorted.
struct Edge {
  std::uint32_t a, b;
};
std::vector<Edge> unique_edges(Span<const Triangle> triangles);

/// Boundary loops (the openings of a garment), each as its vertices in order along edges used by
/// one triangle; where loops touch at a vertex, each goes on by any way not yet taken.
std::vector<std::vector<std::uint32_t>> boundary_loops(const TriangleMesh& mesh);

/// The vertices joined to each vertex by `edges`, as compressed rows: vertex v's neighbours are
/// `neighbours[begin[v]]` up to `neighbours[begin[v + 1]]`, in edge order.
struct VertexAdjacency {
  std::vector<std::uint32_t> begin;  ///< vertex_count + 1 offsets
  std::vector<std::uint32_t> neighbours;
};
/// Every edge index must be < vertex_count.
VertexAdjacency vertex_adjacency(Span<const Edge> edges, std::size_t vertex_count);

/// Edge-path (geodesic) distance of every vertex from the nearest source vertex, and which source
/// that is (Dijkstra from all sources at once; edge lengths from `positions`). Unreached vertices
/// get infinity and -1.
struct Geodesics {
  std::vector<Real> distance;
  std::vector<std::int32_t> nearest_source;
};
Geodesics geodesic_distances(const VertexAdjacency& adjacency, Span<const Vec3> positions, Span<const std::uint8_t> is_source);

/// Axis-aligned bounds of a point set.
struct Aabb {
  Vec3 min = Vec3::Constant(std::numeric_limits<Real>::max());
  Vec3 max = Vec3::Constant(-std::numeric_limits<Real>::max());
  void grow(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void grow(const Aabb& b) {
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
  bool empty() const { return (min.array() > max.array()).any(); }
  Vec3 center() const { return Real(0.5) * (min + max); }
  Vec3 extent() const { return max - min; }
  bool overlaps(const Aabb& o) const {
    return (min.array() <= o.max.array()).all() && (o.min.array() <= max.array()).all();
  }
};
Aabb compute_bounds(Span<const Vec3> points);

}  // namespace clothsim
