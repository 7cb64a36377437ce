// SPDX-License-Identifier: MIT
//
// What the proxies' and the world colliders' stages share (internal): the bounds of a particle
// cluster over a frame, and what a particle does once a contact is found: it moves to the
// contact target less Coulomb friction on its displacement relative to the surface (Macklin et
// al. 2014), its velocity changes by the correction / h, and no velocity is left into the surface.
#pragma once

#include <algorithm>
#include <cmath>

#include "clothsim/mesh.h"
#include "clothsim/spring_network.h"
#include "clothsim/types.h"
#include "detail/scalar.h"

namespace clothsim::detail {

/// Particles [first, last) now, grown by how far they can travel in dt (1.5× the fastest one's
/// speed, plus a free fall from rest under gravity `g`) and by `thickness` and 1 cm.
inline Aabb particle_bounds(std::uint32_t first, std::uint32_t last, const SVec3* x, const SVec3* v, Real dt, Real g,
                            Real thickness) {
  Aabb box;
  Real vmax2 = 0;
  for (std::uint32_t p = first; p < last; ++p) {
    box.grow(x[p].cast<Real>());
    vmax2 = std::max(vmax2, static_cast<Real>(v[p].squaredNorm()));
  }
  const Real margin = Real(1.5) * std::sqrt(vmax2) * dt + g * dt * dt + thickness + Real(0.01);
  box.min.array() -= margin;
  box.max.array() += margin;
  return box;
}

/// Cluster c's particles, as particle_bounds grows them.
inline Aabb cluster_bounds(const SpringNetwork& net, std::size_t c, const SVec3* x, const SVec3* v, Real dt, Real g,
                           Real thickness) {
  return particle_bounds(net.cluster_begin[c], net.cluster_begin[c + 1], x, v, dt, g, thickness);
}

/// x0: the particle at the substep's start; x1: now (x[p] as float); target and n: the contact;
/// surface_motion: how far the surface at the target moved this substep; depth_held: a depth the
/// solver held off this substep, counted as pressed in. Returns the corrected position (x[p]).
inline Vec3 respond_to_contact(SVec3& x, SVec3& v, const Vec3& x0, const Vec3& x1, const Vec3& target, const Vec3& n,
                               const Vec3& surface_motion, Real depth_held, Real mu_s, Real mu_k, Real inv_h) {
  const Real depth = std::max(Real(0), (target - x1).dot(n)) + depth_held;
  const Vec3 rel = (target - x0) - surface_motion;
  const Vec3 rel_t = rel - rel.dot(n) * n;
  const Real t_len = rel_t.norm();
  Vec3 friction = Vec3::Zero();
  if (t_len > 0) friction = t_len <= mu_s * depth ? Vec3(-rel_t) : Vec3(-rel_t * std::min(Real(1), mu_k * depth / t_len));
  const Vec3 corrected = target + friction;
  const SVec3 correction = (corrected - x1).cast<SReal>();
  v += correction * SReal(inv_h);
  const SVec3 nd = n.cast<SReal>();
  const SReal vn = (v - (surface_motion * inv_h).cast<SReal>()).dot(nd);
  if (vn < 0) v -= vn * nd;
  x += correction;
  return corrected;
}

}  // namespace clothsim::detail
