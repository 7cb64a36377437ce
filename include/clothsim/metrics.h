// SPDX-License-Identifier: MIT
//
// How the field measures cloth quality: edge strain, penetration, jitter, energy, and a
// determinism hash. Shared by tests, the demo and the benchmarks.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "clothsim/garment.h"
#include "clothsim/types.h"

namespace clothsim {

/// |l / l0 − 1| over the structural springs (a fraction, never a percentage).
struct StrainStats {
  Real max = 0;
  Real mean = 0;
};
/// `positions` in garment vertex order.
StrainStats structural_strain(const GarmentAsset& asset, Span<const Vec3> positions);

/// Deepest penetration (m, >= 0) of a dynamic particle into a proxy's surface (thickness not
/// counted), proxies at the garment's last step.
Real max_penetration(const Garment& garment);
/// The same for any points in the garment's frame (a render mesh's vertices, say), at its last step.
Real max_penetration(const Garment& garment, Span<const Vec3> points);
/// Each point's depth (m, >= 0) inside the deepest of the garment's proxies, into `depths` (one per
/// point; a wrong size leaves it untouched).
void penetration_depths(const Garment& garment, Span<const Vec3> points, Span<Real> depths);

/// RMS speed of the dynamic particles (m/s).
Real rms_velocity(const Garment& garment);

/// Kinetic + gravitational + spring energy of the simulated particles (J); gravity along `gravity`.
double mechanical_energy(const Garment& garment);

/// Pairs of triangles that share no vertex and cross each other (an edge of one through the
/// other, tested exactly in double): cloth that has passed through itself. Triangles that only
/// touch, or overlap in one plane, are not counted.
std::size_t self_intersections(Span<const Vec3> positions, Span<const Triangle> triangles);
/// The pairs self_intersections counts, as triangle indices (the lower first), in no set order.
std::vector<std::array<std::uint32_t, 2>> self_intersecting_pairs(Span<const Vec3> positions, Span<const Triangle> triangles);
/// The same over the garment's whole mesh as last stepped (positions()).
std::size_t self_intersections(const Garment& garment);

/// Deepest dynamic particle inside a body's own surface (m, >= 0): the particles where the
/// generalised winding number of `body_triangles` (winding_number.h) is above 0.5, at their
/// distance to the nearest triangle. The body as skinned at the garment's last pose, in the
/// frame of its positions(). Indexes the body on every call: a metric, not a collider.
Real max_body_penetration(const Garment& garment, Span<const Vec3> body_positions, Span<const Triangle> body_triangles);

/// Vertices of `outer` more than `thickness` behind `inner`'s surface: on the body side of the
/// nearest point of `inner`, along its normal there (interpolated from the corners', the faces
/// turned away from the body by the body normals at their corners' bound points, in the bind
/// pose), unless that point is on `inner`'s boundary (a point below a hem is not under it).
/// Both at their last step; `outer` seen from `inner`'s origin. Indexes `inner` on every call.
std::size_t layer_penetrations(const Garment& outer, const Garment& inner, Real thickness);

/// 64-bit FNV-1a over the bit patterns of the positions (determinism checks).
std::uint64_t hash_positions(Span<const Vec3> positions);

}  // namespace clothsim
