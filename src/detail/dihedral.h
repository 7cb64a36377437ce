// SPDX-License-Identifier: MIT
//
// Signed dihedral angle across an edge and its gradient (internal).
// Edge x0–x1, wing x2 on triangle (x0, x1, x2), wing x3 on triangle (x1, x0, x3); 0 when flat.
#pragma once

#include <cmath>

#include "detail/scalar.h"

namespace clothsim::detail {

struct DihedralGradient {
  SReal angle = 0;
  SVec3 g[4];     ///< dθ/dx0 … dθ/dx3
  bool valid = false;  ///< False for degenerate (zero-area) wings or edge.
};

inline DihedralGradient dihedral_gradient(const SVec3& x0, const SVec3& x1, const SVec3& x2, const SVec3& x3) {
  DihedralGradient out;
  const SVec3 e = x1 - x0;
  const SReal e2 = e.squaredNorm();
  const SVec3 na = e.cross(x2 - x0);
  const SVec3 nb = (x0 - x1).cross(x3 - x1);
  const SReal na2 = na.squaredNorm(), nb2 = nb.squaredNorm();
  if (!(e2 > SReal(1e-20)) || !(na2 > SReal(1e-24)) || !(nb2 > SReal(1e-24))) return out;
  const SReal el = std::sqrt(e2);
  const SVec3 ua = na / std::sqrt(na2), ub = nb / std::sqrt(nb2);
  out.angle = std::atan2(ua.cross(ub).dot(e / el), ua.dot(ub));
  // Wing gradients are normal to their triangle with magnitude 1 / height; the edge vertices
  // share the opposite, split where each wing's foot falls on the edge (sum zero, no torque).
  const SVec3 g2 = -el / na2 * na;
  const SVec3 g3 = -el / nb2 * nb;
  const SReal s = (x2 - x0).dot(e) / e2;
  const SReal t = (x3 - x0).dot(e) / e2;
  out.g[0] = -(1 - s) * g2 - (1 - t) * g3;
  out.g[1] = -s * g2 - t * g3;
  out.g[2] = g2;
  out.g[3] = g3;
  out.valid = true;
  return out;
}

/// Wraps an angle difference into (−π, π]. Far outside a few turns (only a corrupt rest angle
/// gets there) a subtraction no longer changes the value: the remainder there, not a loop.
inline SReal wrap_angle(SReal a) {
  constexpr SReal pi = 3.14159265358979323846;
  if (!(std::abs(a) < 64 * pi)) return std::isfinite(a) ? std::remainder(a, 2 * pi) : a;
  while (a > pi) a -= 2 * pi;
  while (a <= -pi) a += 2 * pi;
  return a;
}

}  // namespace clothsim::detail
