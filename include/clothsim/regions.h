// SPDX-License-Identifier: MIT
//
// Region classification: which parts of a garment follow the skin (tight), which are simulated
// (loose), and the control points between them. The seed's rule: a polygon is tight when its
// distance to the body is below max(factor × mean distance, floor).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "clothsim/body.h"
#include "clothsim/mesh.h"
#include "clothsim/result.h"
#include "clothsim/body_surface.h"

namespace clothsim {

enum class VertexClass : std::uint8_t {
  kTight,    ///< Skinned; never simulated.
  kControl,  ///< Shared by a tight and a loose polygon: simulated with zero inverse mass, pinned to its skin.
  kLoose,    ///< Simulated.
};

/// An artist's painted class for one vertex; kAuto leaves the computed class.
enum class PaintedClass : std::uint8_t { kAuto, kTight, kLoose };

struct RegionSettings {
  /// Tight when distance < max(tight_factor × mean polygon distance, tight_floor). The seed's 0.25.
  Real tight_factor = Real(0.25);
  /// Metres; keeps a garment that hugs the body everywhere from being called loose.
  Real tight_floor = Real(0.005);
  /// Tight islands smaller than this fraction of the garment's triangles become loose (a patch of
  /// cloth that happens to touch a thigh must not be dragged along by it). 0 keeps every island.
  Real min_tight_island = Real(0.02);
  /// A piece of cloth (connected component) left with no tight polygon hangs on nothing: this
  /// fraction of its polygons, its closest to the body, are made tight. A close-fitting garment
  /// whose gap is even (jeans 2 cm off the legs everywhere) has no polygon under the seed's
  /// threshold. 0 lets such a piece fall freely (build_garment warns).
  Real free_piece_anchor = Real(0.25);
  /// Cordier & Magnenat-Thalmann's third class: loose regions wrapped around a limb bone.
  bool detect_sleeves = false;
  /// Fraction of the full turn a loose region must cover around a bone to be a sleeve.
  Real sleeve_min_coverage = Real(0.75);
  /// Loose max distance = scale × geodesic distance to the nearest control point.
  /// Infinity (or no control point) leaves the vertex unlimited.
  Real max_distance_scale = Real(1.0);
  /// Backstop: a sphere of this radius (m) behind each loose vertex's skinned position, its surface
  /// `backstop_margin` above the body. 0 disables backstops.
  Real backstop_radius = Real(0.5);
  Real backstop_margin = Real(0.002);
  /// Painted override, one per garment vertex (empty = none). Wins over the computed class.
  std::vector<PaintedClass> painted;
  /// When true and `painted` is empty, the garment's vertex colours are the mask: red < 0.25 is
  /// tight, red > 0.75 is loose, anything between is automatic.
  bool use_vertex_colors = false;
};

/// A sphere behind the skinned position along the skinned body normal n:
/// centre = skinned − n·(offset + radius); the vertex must stay outside it. radius 0 = none.
struct Backstop {
  Real offset = 0;
  Real radius = 0;
};

struct RegionMap {
  std::vector<VertexClass> vertex_class;     ///< Per garment vertex.
  /// Per vertex: the limb joint of a sleeve vertex (a subset of loose), or -1 for any other vertex.
  std::vector<std::int32_t> sleeve_joint;
  std::vector<std::uint8_t> triangle_tight;  ///< Per triangle: 1 when tight.
  std::vector<Real> body_distance;           ///< Per vertex, metres.
  std::vector<ClosestPoint> body_point;      ///< Per vertex: nearest body triangle and barycentric point.
  std::vector<Real> control_distance;        ///< Per vertex: geodesic distance to the nearest control point (m; infinity if none).
  std::vector<std::int32_t> nearest_control; ///< Per vertex: that control point, or -1.
  std::vector<Real> max_distance;            ///< Per vertex: 0 tight/control, >= 0 or infinity for loose.
  std::vector<Backstop> backstop;            ///< Per vertex.
  Real mean_distance = 0;                    ///< Mean polygon distance to the body.
  Real threshold = 0;                        ///< The tight/loose threshold that was applied.

  std::size_t count(VertexClass c) const;
  std::size_t sleeve_count() const;
};

/// Classifies every garment vertex against the body's bind-pose surface.
/// Errors: mismatched painted mask size, empty inputs.
Result<RegionMap> classify_regions(const BodySurface& body, const TriangleMesh& garment,
                                   const RegionSettings& settings);

}  // namespace clothsim
