// SPDX-License-Identifier: MIT
//
// Skin transfer: garment vertices take their skin weights from the body surface they lie on.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/body.h"
#include "clothsim/mesh.h"
#include "clothsim/result.h"
#include "clothsim/skinned_mesh.h"
#include "clothsim/body_surface.h"

namespace clothsim {

enum class TransferMode {
  kNearestVertex,  ///< The seed's: weights of the nearest body vertex (kept for comparison).
  kClosestPoint,   ///< Closest point on the surface; the triangle's weights blended barycentrically.
};

struct SkinTransferSettings {
  TransferMode mode = TransferMode::kClosestPoint;
  /// Laplacian passes of weight smoothing along the garment (0 = off), so skinned folds do not crease.
  int smoothing_passes = 0;
  Real smoothing_strength = Real(0.5);  ///< Per pass, in [0, 1].
  /// How far (m) from a garment vertex the body surface is searched; a vertex with no body within
  /// it is reported as an error (naming the likely units when the garment's size is off from the
  /// body's by about 10×, 100× or 1000×). 0 = half the body's size (its bind-pose extent).
  Real search_radius = 0;
  /// Loose vertices take their skinning from the control points they hang from: the nearest one's
  /// weights at the boundary, blending over `loose_blend_distance` metres of geodesic distance into
  /// the mean of the region's control points, so a skirt's targets do not tear between the thighs.
  /// false keeps the body-surface weights.
  bool loose_from_control_points = true;
  Real loose_blend_distance = Real(0.1);
  /// Per body joint, non-zero where garment vertices may follow it; empty = every joint. A weight
  /// on another joint goes to its nearest allowed ancestor (one with none keeps it), so a garment
  /// lying against a limb it does not cover follows the torso: a tube top under hanging arms, a
  /// waistband beside the hands (builtin_build_settings sets it for the built-ins).
  std::vector<std::uint8_t> follow_joints;
};

struct SkinTransfer {
  std::vector<SkinWeights> weights;       ///< Per garment vertex.
  std::vector<ClosestPoint> body_point;   ///< Per garment vertex (closest-point mode; nearest vertex as a degenerate point otherwise).
};

/// Transfers weights from `body` to every garment vertex. Fails naming the first vertex farther than
/// `search_radius` (and how many there are). `closest` may pass each vertex's closest body point
/// when the caller already has them (classify_regions computes the same ones).
Result<SkinTransfer> transfer_skin_weights(const BodySurface& body, const TriangleMesh& garment,
                                           const SkinTransferSettings& settings,
                                           const std::vector<ClosestPoint>* closest = nullptr);

/// The seed's O(n·m) brute-force nearest-vertex search, for benchmarks and tests.
std::vector<std::uint32_t> nearest_vertices_brute_force(Span<const Vec3> body, Span<const Vec3> garment);

}  // namespace clothsim
