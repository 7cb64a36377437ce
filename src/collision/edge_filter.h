// SPDX-License-Identifier: MIT
//
// The edge pass's wide filter (internal): eight edges at a time against each round proxy of a
// cluster, in float with AVX2, marking the (edge, proxy) pairs that may need the exact test.
// The exact test then runs on those pairs alone, in the pass's order, so the filter only ever
// saves work: it is a superset, with margins for rounding, of what the exact test accepts.
#pragma once

#include <cstddef>
#include <cstdint>

#include "clothsim/mesh.h"
#include "detail/scalar.h"
#include "detail/simd_lanes.h"

namespace clothsim::detail {

/// A sphere or (tapered) capsule at the end of the substep: its axis from `bottom` to
/// `bottom + axis` (zero for a sphere), 1 / |axis|² (0 for a sphere), and `reach`, the largest
/// distance from the axis at which an edge is pushed out (the larger end radius plus the thickness).
struct RoundAxis {
  Vec3 bottom, axis;
  Real inv_axis2 = 0;
  Real reach = 0;
};

/// out[p] = x[p] in float, for p in [0, count).
void points_to_float(const SVec3* x, std::size_t count, FloatPoint* out);

/// Whether this CPU runs the wide filter (AVX2; CLOTHSIM_NO_AVX2 turns it off, as for the solver).
bool edge_filter_available();

/// The edges of edges[0, count) (indices into `points`) that may come closer to the axis of some
/// shapes[j] (j < shape_count ≤ 64) than its reach at a point strictly inside the edge, which is
/// what the exact test in CollisionStage pushes out: their offsets in ascending order in
/// kept_edges, with bit j of kept_shapes set for each such shape. Returns how many.
std::size_t filter_edges(const Edge* edges, std::size_t count, const FloatPoint* points, const RoundAxis* shapes,
                         std::size_t shape_count, std::uint32_t* kept_edges, std::uint64_t* kept_shapes);

/// Whether a segment from `from` to `to` stays farther than `reach` from every point of the box
/// [lo, hi] (a test of the segment against the box grown by `reach`: it may answer false for a
/// segment a little farther than that from a corner).
bool segment_clear_of_box(const Vec3& from, const Vec3& to, const Vec3& lo, const Vec3& hi, Real reach);

}  // namespace clothsim::detail
