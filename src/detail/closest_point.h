// SPDX-License-Identifier: MIT
//
// The closest point of a triangle to a point (Ericson, Real-Time Collision Detection 5.1.5), the
// closest points of two segments (5.1.9) and whether a path went through a moving triangle, for
// float (the body's surface) and double (the particle state) alike.
#pragma once

#include <algorithm>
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

template <typename V>
V lerp(const V& a, const V& b, typename V::Scalar t) {
  return a + t * (b - a);
}

/// The closest points of segments p0–p1 and q0–q1, as their parameters s and t in [0, 1]
/// (p0 + s (p1 − p0), q0 + t (q1 − q0)). A segment whose squared length is at most `eps` is a
/// point; two whose a·e − b² (the squared sine of their angle times both squared lengths) is at
/// most `eps` are parallel, and get one of their closest pairs.
template <typename V>
void closest_points_on_segments(const V& p0, const V& p1, const V& q0, const V& q1, typename V::Scalar eps,
                                typename V::Scalar& s, typename V::Scalar& t) {
  using Real = typename V::Scalar;
  const V d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const Real a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  if (a <= eps && e <= eps) {
    s = t = 0;
    return;
  }
  if (a <= eps) {
    s = 0;
    t = std::clamp(f / e, Real(0), Real(1));
    return;
  }
  const Real c = d1.dot(r);
  if (e <= eps) {
    t = 0;
    s = std::clamp(-c / a, Real(0), Real(1));
    return;
  }
  const Real b = d1.dot(d2), denom = a * e - b * b;
  s = denom > eps ? std::clamp((b * f - c * e) / denom, Real(0), Real(1)) : Real(0);
  t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, Real(0), Real(1));
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, Real(0), Real(1));
  }
}

/// Whether a point's straight path from p0 to p1 went through the face of the triangle moving
/// from t0 to t1, tested where it crossed the plane: at the fraction τ where the signed
/// distances s0 (start) and s1 (end) interpolate to zero, against the triangle at τ. Exact for a
/// triangle that does not turn during the substep; close enough for one that turns a little.
template <typename V>
bool crossed_face(const V& p0, const V& p1, const V* t0, const V* t1, typename V::Scalar s0, typename V::Scalar s1) {
  using Real = typename V::Scalar;
  const Real tau = s0 / (s0 - s1);
  if (!(tau >= 0 && tau <= 1)) return false;
  const V a = lerp(t0[0], t1[0], tau), b = lerp(t0[1], t1[1], tau), c = lerp(t0[2], t1[2], tau);
  V bary;
  closest_point_on_triangle(lerp(p0, p1, tau), a, b, c, bary);
  return bary.minCoeff() > 0;
}

}  // namespace clothsim::detail
