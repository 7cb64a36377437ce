// SPDX-License-Identifier: MIT
//
// The one smooth-normal rule (internal): a vertex's normal is the normalised sum of its faces'
// (b − a) × (c − a), whose lengths (twice the areas) weight the average. Used at bind time
// (compute_vertex_normals) and every frame (the output stage), over faces grouped per vertex.
#pragma once

#include <cmath>
#include <limits>

#include "clothsim/types.h"

namespace clothsim::detail {

// Plain float arithmetic in a fixed order (Eigen's cross and squaredNorm may round otherwise):
// bind-time normals orient backstops, so these bits are physics.
inline Vec3 face_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Real e1x = b[0] - a[0], e1y = b[1] - a[1], e1z = b[2] - a[2];
  const Real e2x = c[0] - a[0], e2y = c[1] - a[1], e2z = c[2] - a[2];
  return Vec3(e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x);
}

/// The unit normal of a sum of face normals; zero when it has no direction.
inline Vec3 unit_normal(const Vec3& sum) {
  const Real len2 = sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2];
  if (len2 > Real(1e-30) && len2 <= std::numeric_limits<Real>::max()) {
    const Real inv = 1 / std::sqrt(len2);
    return Vec3(sum[0] * inv, sum[1] * inv, sum[2] * inv);
  }
  if (sum.allFinite() && len2 > 0) return (sum / sum.cwiseAbs().maxCoeff()).normalized();  // the square overflowed
  return Vec3::Zero();  // degenerate, or a cross product that overflowed itself
}

}  // namespace clothsim::detail
