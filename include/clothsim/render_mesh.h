// SPDX-License-Identifier: MIT
//
// Simulate coarse, draw fine: a render mesh driven by a garment's simulated mesh. At bind time
// every render vertex is embedded in the simulated rest mesh (its closest triangle, barycentric
// weights and an offset along the smooth normal there); per frame it follows those three
// vertices and their normals. A separate object, so a garment drawn as it is simulated pays
// nothing for it.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "clothsim/asset.h"
#include "clothsim/colliders.h"
#include "clothsim/detail/render_keep_out.h"
#include "clothsim/garment.h"
#include "clothsim/mesh.h"
#include "clothsim/result.h"

namespace clothsim {

struct RenderDetail;

struct RenderMeshSettings {
  /// m: a render vertex farther than this from the simulated rest mesh is an error (a render
  /// mesh for another garment, or in other units). 0 = a tenth of the simulated mesh's size
  /// (the diagonal of its bounds).
  Real max_distance = 0;
  /// Draw on the curved patch through each simulated triangle's vertices and normals (a PN
  /// triangle, Vlachos et al. 2001) instead of the flat triangle: a fold between coarse vertices
  /// is drawn round, not cut by its chords. Flat cloth is drawn as before. It costs more per
  /// render vertex (BM_RenderMeshUpdate/curved) and buys 0–16 % less distance to a fine
  /// simulation (benchmarks/results/2026-12-24d-lod.md).
  bool curved = false;
  /// Push drawn vertices of loose cloth out of the garment's proxies (the closed-form shapes)
  /// after each update, to no deeper than the deepest corner of their simulated triangle: a
  /// coarse triangle over a round proxy otherwise cuts into it with its chord (the mannequin's
  /// cape at 400 particles by 4 mm), and a drawn vertex offset towards the body goes in with its
  /// offset. Drawn vertices on tight cloth are left to the skin, as their corners are. A bound per
  /// simulated triangle and per drawn vertex (a chord dips by its sagitta) skips most tests, but
  /// on a garment resting on the body many remain (the fitted poncho: half the frame's own cost
  /// again), hence off by default.
  bool keep_out_of_proxies = false;
};

/// Where one render vertex sits on the simulated rest mesh (asset.mesh): the corners of its
/// closest triangle, their barycentric weights, and an offset along the interpolated smooth normal
/// (from the flat triangle, or from its curved patch with RenderMeshSettings::curved).
struct EmbeddedPoint {
  std::uint32_t corner[3];
  Real weight[3];
  Real offset;
  std::uint32_t triangle;  ///< The simulated triangle of those corners.
};

/// Embeds `render` (in the asset's bind frame and units) in the asset's rest mesh.
/// Errors: an invalid render mesh; a vertex beyond settings.max_distance (named, with how far).
Result<std::vector<EmbeddedPoint>> embed_render_mesh(const GarmentAsset& asset, const TriangleMesh& render,
                                                      const RenderMeshSettings& settings = {});

/// A render mesh that follows one Garment. update() costs a skinning-like pass over the render
/// vertices and allocates nothing.
class RenderMesh {
 public:
  /// Embeds `render` in `asset`'s rest mesh (embed_render_mesh's errors).
  static Result<RenderMesh> create(std::shared_ptr<const GarmentAsset> asset, const TriangleMesh& render,
                                   const RenderMeshSettings& settings = {});

  /// Positions and normals from the garment's current ones (garment.positions(), normals()).
  /// Error: a garment of another asset.
  Status update(const Garment& garment);

  /// Learned fine detail (render_detail.h) added by every update, which then draws the render
  /// mesh's own smooth normals; null removes it. Error: a detail learned for another embedding
  /// or with the other drawing (flat or curved).
  Status set_detail(std::shared_ptr<const RenderDetail> detail);

  /// In the render mesh's vertex order, in the garment's frame (relative to garment.origin()).
  /// Before the first update: the render mesh as given, and its own smooth normals.
  Span<const Vec3> positions() const { return Span<const Vec3>(m_positions); }
  Span<const Vec3> normals() const { return Span<const Vec3>(m_normals); }
  /// Copies xyz floats into `dst`, one vertex every `stride_bytes` (>= 12), as Garment's do.
  Status copy_positions(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const;
  Status copy_normals(void* dst, std::size_t stride_bytes, std::size_t capacity_bytes) const;

  Span<const EmbeddedPoint> embedding() const { return Span<const EmbeddedPoint>(m_points); }
  std::size_t vertex_count() const { return m_positions.size(); }

 private:
  void add_detail(const Garment& garment);

  std::shared_ptr<const GarmentAsset> m_asset;
  std::vector<EmbeddedPoint> m_points;
  std::vector<Vec3> m_positions, m_normals;
  bool m_curved = false;
  std::optional<detail::RenderKeepOut> m_keep_out;  ///< With keep_out_of_proxies.
  std::vector<Vec3> m_patches;  ///< With `curved`: 7 control points per simulated triangle, each update.
  std::shared_ptr<const RenderDetail> m_detail;
  std::vector<Triangle> m_triangles;  ///< The render mesh's own, for its normals under detail.
  std::vector<Real> m_records;        ///< With detail: each simulated triangle's features and frame, each update.
  std::vector<Vec3> m_faces;          ///< With detail: scratch, one per simulated and per render triangle.
  std::vector<float> m_detail_weights;  ///< The detail's weights, each component's padded for the dot products.
  std::vector<std::uint32_t> m_around_begin, m_around;  ///< Per render vertex, its triangles (for its normals).
};

}  // namespace clothsim
