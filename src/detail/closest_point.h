// SPDX-License-Identifier: MIT
//
// The closest point of a triangle to a point (Ericson, Real-Time Collision Detection 5.1.5), for
// float (the body's BVH) and double (the particle state) alike.
#pragma once

#include <cmath>

namespace clothsim::detail {

/// The closest point of triangle (a, b, c) to p, and its barycentric coordinates. A zero-area
/// triangle gives its nearest vertex.
template <typename V>
V closest_point_on_triangle(const V& p, const V& a, const V& b, const V& c, V& bary) {
  using Real = typename V::Scalar;
  const V ab = b - a, ac = c - a, ap = p - a;
  const Real d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    bary = V(1, 0, 0);
    return a;
  }
  const V bp = p - b;
  const Real d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    bary = V(0, 1, 0);
    return b;
  }
  const Real vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const Real v = d1 / (d1 - d3);
    bary = V(1 - v, v, 0);
    return a + v * ab;
  }
  const V cp = p - c;
  const Real d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    bary = V(0, 0, 1);
    return c;
  }
  const Real vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const Real w = d2 / (d2 - d6);
    bary = V(1 - w, 0, w);
    return a + w * ac;
  }
  const Real va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const Real w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    bary = V(0, 1 - w, w);
    return b + w * (c - b);
  }
  const Real denom = va + vb + vc;
  if (!(std::abs(denom) > Real(1e-30))) {  // degenerate (zero-area) triangle: nearest vertex
    const Real da = (p - a).squaredNorm(), db = (p - b).squaredNorm(), dc = (p - c).squaredNorm();
    if (da <= db && da <= dc) {
      bary = V(1, 0, 0);
      return a;
    }
    if (db <= dc) {
      bary = V(0, 1, 0);
      return b;
    }
    bary = V(0, 0, 1);
    return c;
  }
  const Real inv = 1 / denom;
  const Real v = vb * inv, w = vc * inv;
  bary = V(1 - v - w, v, w);
  return a + ab * v + ac * w;
}

}  // namespace clothsim::detail
