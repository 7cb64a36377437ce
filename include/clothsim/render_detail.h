// SPDX-License-Identifier: MIT
//
// Fine detail for a render mesh drawn on a coarse simulation, learned from a fine one (after
// Kavan et al. 2011, "Physics-inspired upsampling for cloth simulation in games"). The linear
// embedding (render_mesh.h) draws each render vertex on its coarse triangle; what a fine
// simulation would add there (the small folds between coarse vertices) is predicted per render
// vertex by a ridge regression from the shape of that triangle: a bias, its three edges'
// strains, its three dihedral angles' sines and its corners' normals in its own frame. Bending
// matters: XPBD resists compression, so a coarse mesh shows a fold as bending, not as compressed
// edges (a first attempt that read only the edges' compression made the drawing worse; results
// README, 2026-12-24d and 2026-12-25b).
//
// Bind time: train_render_detail (runs a fine simulation that tracks the coarse one), or
// RenderDetailTrainer with fine frames of your own, then RenderMesh::set_detail. Per frame:
// update() adds the detail and draws the render mesh's own smooth normals.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "clothsim/asset.h"
#include "clothsim/garment.h"
#include "clothsim/mesh.h"
#include "clothsim/pose.h"
#include "clothsim/render_mesh.h"
#include "clothsim/result.h"

namespace clothsim {

/// What a render mesh learned: plain data (save it as you like; RenderMesh::set_detail checks it
/// belongs to the render mesh's embedding).
struct RenderDetail {
  /// Per triangle: 1, the three edge strains, the sines of its three dihedral angles, then the
  /// three corners' normals' two in-plane components in the triangle's frame.
  static constexpr int kFeatures = 13;
  /// Per render vertex: its coarse triangle (the embedding's), and kFeatures × 3 weights (row k:
  /// feature k's contribution to the offset along the triangle's first edge, its in-plane
  /// normal, its normal).
  std::vector<std::uint32_t> triangle;
  std::vector<float> weights;
  /// Per coarse triangle: the triangle across each edge (v0v1, v1v2, v2v0; -1 at a boundary) and
  /// each edge's rest length.
  std::vector<std::int32_t> across;
  std::vector<Real> rest_length;
  bool curved = false;  ///< Learned on curved patches (RenderMeshSettings::curved).
  int frames = 0;       ///< How many frames it learned from.
};

struct RenderDetailSettings {
  int frames = 240;      ///< Frames of the tracked fine simulation learned from.
  int skip_frames = 10;  ///< First frames stepped but not learned from (the start settles).
  Real fps = 60;
  /// Ridge (Tikhonov) weight per feature and frame: larger keeps the detail smaller where the
  /// frames say little (1e-3 and 1e-2 measured best of 1e-5 … 1e-2 on the mannequin's garments).
  Real ridge = Real(1e-3);
  RenderMeshSettings render;  ///< How the render mesh is drawn (the detail is learned on top of it).
};

/// Accumulates frames of a coarse garment and where a fine simulation put the render vertices.
class RenderDetailTrainer {
 public:
  /// `render` in `coarse`'s bind frame (embed_render_mesh's errors).
  static Result<RenderDetailTrainer> create(std::shared_ptr<const GarmentAsset> coarse, const TriangleMesh& render,
                                            const RenderMeshSettings& settings = {});
  /// One frame: `coarse` as it is now, and the render vertices where they should be (render
  /// order, the garment's frame). Errors: another asset, a wrong count, a non-finite position.
  Status add_frame(const Garment& coarse, Span<const Vec3> fine_positions);
  /// The regression over the frames added. Errors: no frame, ridge < 0.
  Result<std::shared_ptr<const RenderDetail>> finish(Real ridge = Real(1e-3)) const;
  int frames() const { return m_frames; }

 private:
  RenderDetailTrainer() = default;
  std::shared_ptr<const GarmentAsset> m_asset;
  std::optional<RenderMesh> m_drawn;  // the linear drawing the offsets are measured from
  RenderDetail m_shape;                 // the per-triangle tables, weights empty
  std::vector<double> m_ftf, m_ftr;     // per render vertex: FᵀF (upper, 91) and FᵀR (39)
  std::vector<Real> m_records;     // each coarse triangle's features and frame, each frame
  std::vector<Vec3> m_unit_normals;  // each coarse triangle's, each frame
  int m_frames = 0;
};

/// A fine simulation of the render mesh held to a coarse one: each step, where the coarse
/// vertices lie on the fine cloth is moved onto the coarse simulation, the move spread over the
/// fine vertices through the embedding, so that what remains between the two is what the coarse
/// mesh cannot draw (untracked, the two drift apart within a second). What train_render_detail
/// learns from, and what to measure a drawing against.
class TrackedFineGarment {
 public:
  /// `fine`: a garment built from the render mesh, in `coarse`'s bind frame (embed_render_mesh's
  /// errors both ways, Garment::create's).
  static Result<TrackedFineGarment> create(std::shared_ptr<const GarmentAsset> coarse, std::shared_ptr<const GarmentAsset> fine,
                                           const GarmentSettings& settings);
  /// Steps the fine garment to `pose`, then holds it to `coarse`, already stepped to the same
  /// pose. Errors: a garment of another asset, a failed step.
  Status step(const Garment& coarse, const Pose& pose, Real dt);
  /// The fine garment (its settings, body collider, …).
  Garment& garment() { return m_fine; }
  Span<const Vec3> positions() const { return m_fine.positions(); }

 private:
  explicit TrackedFineGarment(Garment fine) : m_fine(std::move(fine)) {}
  Garment m_fine;
  std::shared_ptr<const GarmentAsset> m_coarse;
  std::vector<EmbeddedPoint> m_coarse_on_fine, m_fine_on_coarse;
  std::vector<Vec3> m_on_fine, m_on_fine_normals, m_error, m_pull, m_tracked;
};

/// Learns the detail of drawing `fine` (a garment built from the render mesh, in `coarse`'s bind
/// frame) on `coarse`: both are stepped through `pose_at` with `settings`, the fine one tracking
/// the coarse one (TrackedFineGarment). Costs about the two simulations' frames.
Result<std::shared_ptr<const RenderDetail>> train_render_detail(std::shared_ptr<const GarmentAsset> coarse,
                                                                std::shared_ptr<const GarmentAsset> fine,
                                                                const GarmentSettings& settings,
                                                                const std::function<void(double, Pose&)>& pose_at,
                                                                const RenderDetailSettings& detail = {});

}  // namespace clothsim
