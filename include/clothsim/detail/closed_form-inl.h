// SPDX-License-Identifier: MIT
//
// Closed-form point queries against round shapes (inline: they are the collision hot path).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace clothsim {

inline Vec3 any_perpendicular(const Vec3& axis) {
  const Vec3 a = axis.cwiseAbs();
  const Vec3 other = (a.x() <= a.y() && a.x() <= a.z()) ? Vec3::UnitX() : (a.y() <= a.z() ? Vec3::UnitY() : Vec3::UnitZ());
  const Vec3 c = axis.cross(other);
  const Real n = c.norm();
  return n > Real(1e-30) ? Vec3(c / n) : Vec3::UnitX();
}

namespace detail {
constexpr Real kDirectionEpsilon = Real(1e-12);
}

inline SurfaceDistance distance_to_sphere(const Vec3& p, const Vec3& centre, Real radius) {
  const Vec3 d = p - centre;
  const Real l = d.norm();
  return {l - radius, l > detail::kDirectionEpsilon ? Vec3(d / l) : Vec3::UnitY()};
}

inline SurfaceDistance distance_to_capsule(const Vec3& p, const Vec3& bottom, const Vec3& top, Real radius) {
  const Vec3 &a = bottom, &b = top;
  const Vec3 ab = b - a;
  const Real len2 = ab.squaredNorm();
  const Real t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, Real(0), Real(1)) : Real(0);
  const Vec3 d = p - (a + t * ab);
  const Real l = d.norm();
  if (l > detail::kDirectionEpsilon) return {l - radius, d / l};
  return {-radius, len2 > 0 ? any_perpendicular(ab) : Vec3::UnitY()};
}

namespace detail {

inline TaperedCapsuleAxis tapered_capsule_axis(const Vec3& bottom, const Vec3& top, Real ra, Real rb) {
  TaperedCapsuleAxis t;
  t.made = true;
  const Vec3 ab = top - bottom;
  const Real d = ab.norm();
  if (d <= std::abs(ra - rb) || d < kDirectionEpsilon) return t;
  t.one_sphere = false;
  t.u = ab / d;
  // The side is the line tangent to both circles; sin φ = (ra − rb) / d.
  t.sin_phi = (ra - rb) / d;
  t.cos_phi = std::sqrt(std::max(Real(0), 1 - t.sin_phi * t.sin_phi));
  t.side_length = d * t.cos_phi;
  return t;
}

inline SurfaceDistance distance_to_tapered_capsule(const Vec3& p, const Vec3& bottom, const Vec3& top, Real radius,
                                                   Real radius_top, const TaperedCapsuleAxis& axis) {
  const Vec3 &a = bottom, &b = top;  // the math's names: spheres (a, ra) and (b, rb)
  const Real ra = radius, rb = radius_top;
  if (axis.one_sphere) return ra >= rb ? distance_to_sphere(p, a, ra) : distance_to_sphere(p, b, rb);
  const Vec3& u = axis.u;
  const Vec3 w = p - a;
  const Real t = w.dot(u);
  const Vec3 radial = w - t * u;
  const Real q = radial.norm();
  const Vec3 er = q > kDirectionEpsilon ? Vec3(radial / q) : any_perpendicular(u);
  const Real sin_phi = axis.sin_phi, cos_phi = axis.cos_phi;
  const Real along = t * cos_phi - q * sin_phi;  // position along the tangent line
  if (along < 0) {
    const Real l = w.norm();
    return {l - ra, l > kDirectionEpsilon ? Vec3(w / l) : er};
  }
  if (along > axis.side_length) {
    const Vec3 wb = p - b;
    const Real l = wb.norm();
    return {l - rb, l > kDirectionEpsilon ? Vec3(wb / l) : er};
  }
  return {t * sin_phi + q * cos_phi - ra, sin_phi * u + cos_phi * er};
}

}  // namespace detail

inline SurfaceDistance distance_to_tapered_capsule(const Vec3& p, const Vec3& bottom, const Vec3& top, Real radius,
                                                   Real radius_top) {
  return detail::distance_to_tapered_capsule(p, bottom, top, radius, radius_top,
                                             detail::tapered_capsule_axis(bottom, top, radius, radius_top));
}

namespace detail {

/// A sphere around a placed shape, for a cheap test before its query: centred on the axis'
/// middle; its radius is infinity for a plane and for the shapes without a closed form.
inline Vec3 bounding_centre(const PlacedShape& s) { return Real(0.5) * (s.bottom + s.top); }
inline Real bounding_radius(const PlacedShape& s) {
  switch (s.type) {
    case ShapeType::kSphere:
    case ShapeType::kCapsule:
    case ShapeType::kTaperedCapsule:
    case ShapeType::kCylinder:
      return Real(0.5) * (s.top - s.bottom).norm() + std::max(s.radius, s.radius_top);
    default:
      return std::numeric_limits<Real>::infinity();
  }
}

}  // namespace detail

inline SurfaceDistance distance_to_cylinder(const Vec3& p, const Vec3& bottom, const Vec3& top, Real radius) {
  const Vec3 &a = bottom, &b = top;
  const Vec3 ab = b - a;
  const Real len = ab.norm();
  const Vec3 u = len > detail::kDirectionEpsilon ? Vec3(ab / len) : Vec3::UnitY();
  const Real h = Real(0.5) * len;
  const Vec3 w = p - Real(0.5) * (a + b);
  const Real t = w.dot(u);
  const Vec3 radial = w - t * u;
  const Real q = radial.norm();
  const Vec3 er = q > detail::kDirectionEpsilon ? Vec3(radial / q) : any_perpendicular(u);
  const Real dx = q - radius, dy = std::abs(t) - h;
  const Vec3 cap_n = t >= 0 ? u : Vec3(-u);
  if (dx > 0 && dy > 0) {
    const Real l = std::sqrt(dx * dx + dy * dy);
    return {l, (dx * er + dy * cap_n) / l};
  }
  if (dx >= dy) return {dx, er};
  return {dy, cap_n};
}

inline SurfaceDistance distance_to_plane(const Vec3& p, const Vec3& point, const Vec3& unit_normal) {
  return {(p - point).dot(unit_normal), unit_normal};
}

inline SurfaceDistance distance_to(const PlacedShape& s, const Vec3& p) {
  switch (s.type) {
    case ShapeType::kSphere:
      return distance_to_sphere(p, s.bottom, s.radius);
    case ShapeType::kCapsule:
      return distance_to_capsule(p, s.bottom, s.top, s.radius);
    case ShapeType::kTaperedCapsule:
      return s.tapered.made ? detail::distance_to_tapered_capsule(p, s.bottom, s.top, s.radius, s.radius_top, s.tapered)
                            : distance_to_tapered_capsule(p, s.bottom, s.top, s.radius, s.radius_top);
    case ShapeType::kCylinder:
      return distance_to_cylinder(p, s.bottom, s.top, s.radius);
    case ShapeType::kPlane:
      return distance_to_plane(p, s.bottom, s.normal);
    case ShapeType::kBox:
    case ShapeType::kConvex:
      break;
  }
  CLOTHSIM_ASSERT(false, "distance_to: boxes and hulls have no closed form (use signed_distance)");
  return {std::numeric_limits<Real>::infinity(), Vec3::UnitY()};
}

}  // namespace clothsim
