// SPDX-License-Identifier: MIT
//
// RenderMeshSettings::keep_out_of_proxies (internal, held by RenderMesh): a render mesh's drawn
// vertices pushed out of the garment's closed-form proxies after each update, testing only those
// a bound on the simulated triangle under them cannot clear.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/colliders.h"
#include "clothsim/mesh.h"
#include "clothsim/types.h"

namespace clothsim {

class Garment;
struct GarmentAsset;
struct EmbeddedPoint;

namespace detail {

class RenderKeepOut {
 public:
  /// For drawn vertices embedded in `asset`'s rest mesh at `points` (corners in their triangle's
  /// order, as embed_render_mesh gives them).
  RenderKeepOut(const GarmentAsset& asset, Span<const EmbeddedPoint> points);

  /// Pushes out `positions` (drawn on the garment's current mesh at `points`, the same as given to
  /// the constructor; `flat`: on its flat triangles with no learned detail) of the garment's
  /// proxies. Allocates nothing.
  void apply(const Garment& garment, bool flat, Span<const EmbeddedPoint> points, Span<Vec3> positions);

 private:
  struct KeepOutProxy;
  static Real round_clearance(const KeepOutProxy& k, const Vec3& p, Real grow);
  static void round_clearances(const KeepOutProxy& k, const Real* lanes, std::uint32_t width, Real* out);
  // The simulated triangles with a loose corner in chunks of nearby ones (a median-split tree's
  // leaves); each triangle's drawn vertices; per
  // triangle the largest |offset| of its drawn vertices, and that plus its longest rest edge.
  struct KeepOutProxy {  // a round one (sphere, capsule, tapered capsule) as a ball swept along its axis
    PlacedShape placed;
    Aabb box;                   ///< Its bounds (unbounded for a plane).
    bool round = false, plane = false;
    Vec3 start = Vec3::Zero();  ///< Round: the first ball's centre,
    Vec3 axis = Vec3::Zero();   ///< from it to the last one's,
    Real start_radius = 0;      ///< the first ball's radius,
    Real radius_change = 0;     ///< the last one's minus it,
    Real largest_radius = 0;    ///< the larger of the two,
    Real inv_taper2 = 0;        ///< and 1 / (|axis|² − radius_change²) (0 for one ball).
  };
  struct NearTriangle {  // a simulated triangle, the proxies it is not clear of, and the first four's corner clearances
    std::uint32_t triangle = 0;
    std::uint64_t proxies = 0;
    Real clearance[4][3] = {};  ///< Per proxy, its three corners', in the triangle's order.
    std::uint8_t proxy[4] = {};
    std::uint8_t count = 0;
  };
  static constexpr std::uint32_t kChunkTriangles = 16, kChunkCorners = 3 * kChunkTriangles;
  static_assert(kChunkTriangles % 4 == 0 && kChunkTriangles <= 32, "a chunk's triangles are a 32-bit mask, tested four at a time");
  struct Sphere {
    Vec3 centre;
    Real radius;
  };
  std::vector<std::uint32_t> m_chunk_begin, m_chunk_triangles;
  std::vector<std::uint32_t> m_chunk_vertex_begin, m_chunk_vertices;  ///< Each chunk's simulated vertices, once,
  std::vector<std::uint8_t> m_chunk_corners;                          ///< and its triangles' corners among them.
  std::vector<std::uint32_t> m_chunk_lane_begin;  ///< Each chunk's vertices padded to a multiple of 4,
  std::vector<Real> m_lanes;                      ///< scratch: as x, y, z rows, each update.
  std::vector<std::uint32_t> m_drawn_begin, m_drawn;
  std::vector<Real> m_triangle_lift, m_triangle_reach;
  std::vector<Real> m_edges2;                   ///< Scratch: per simulated triangle, its edges now, squared (v0v1, v1v2, v2v0);
  std::vector<Real> m_ask_base, m_ask_per_radius;  ///< per chunk slot, what a round proxy of larger radius R asks of its least corner: base + R per_radius.
  std::vector<Aabb> m_chunk_boxes;              ///< Scratch: per chunk, where its drawn vertices can be,
  std::vector<Sphere> m_chunk_spheres;          ///< and a sphere around that box.
  std::vector<KeepOutProxy> m_kept;             ///< Scratch: a group of up to 64 proxies, placed.
  std::vector<NearTriangle> m_near;             ///< Scratch: the triangles near a proxy of the group, in the order found,
  std::vector<std::int32_t> m_near_slot;        ///< and per simulated triangle its place there (-1: none).
};

}  // namespace detail
}  // namespace clothsim
