// SPDX-License-Identifier: MIT
//
// What RenderDetail reads of a coarse triangle each frame (internal): its features and its frame,
// shared by the trainer and RenderMesh::update so that both see the same numbers.
#pragma once

#include "clothsim/render_detail.h"
#include "detail/grouping.h"

namespace clothsim::detail {

/// Features padded with zeros to a multiple of four, so a vertex's three dot products vectorise.
constexpr int kPaddedFeatures = 16;
static_assert(RenderDetail::kFeatures <= kPaddedFeatures, "the features fit their padding");
/// Per coarse triangle: kPaddedFeatures features, then its frame (first-edge direction, in-plane
/// normal, normal: 3 × 3), then its longest rest edge.
constexpr int kDetailRecord = kPaddedFeatures + 10;

/// The records of every coarse triangle at positions x and unit vertex normals n; `unit_normals`
/// (one per triangle) and `records` (kDetailRecord per triangle) are scratch the caller sized.
void detail_records(const RenderDetail& detail, Span<const Triangle> triangles, Span<const Vec3> x, Span<const Vec3> n,
                    Span<Vec3> unit_normals, Span<Real> records);

/// A render vertex's learned offset from its triangle's record and its weights (component c's at
/// [kPaddedFeatures × c, … + kFeatures), zeros after), no longer than the triangle's longest rest
/// edge (a torn coarse mesh must not fling the drawing).
Vec3 detail_offset(const float* weights, const Real* record);

/// Smooth normals (the one rule, detail/normals.h) of `positions` over `triangles`, vertex v
/// summing faces around[around_begin[v] … around_begin[v + 1]) (triangles_around_vertices: the
/// order compute_vertex_normals sums them in, so the same bits), `faces` one per triangle as scratch.
void smooth_normals(Span<const Vec3> positions, Span<const Triangle> triangles, Span<const std::uint32_t> around_begin,
                    Span<const std::uint32_t> around, Span<Vec3> faces, Span<Vec3> normals);
/// The triangles around each vertex, for smooth_normals.
Groups triangles_around_vertices(Span<const Triangle> triangles, std::size_t vertex_count);

}  // namespace clothsim::detail
