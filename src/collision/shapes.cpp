// SPDX-License-Identifier: MIT
#include <cmath>
#include <iterator>
#include <string>

#include "clothsim/colliders.h"
#include "collision/fcl_backend.h"

namespace clothsim {

const char* to_string(ShapeType type) {
  switch (type) {
    case ShapeType::kSphere: return "sphere";
    case ShapeType::kCapsule: return "capsule";
    case ShapeType::kTaperedCapsule: return "tapered-capsule";
    case ShapeType::kCylinder: return "cylinder";
    case ShapeType::kPlane: return "plane";
    case ShapeType::kBox: return "box";
    case ShapeType::kConvex: return "convex";
  }
  return "unknown";
}

ColliderShape ColliderShape::sphere(Real radius) {
  ColliderShape s;
  s.type = ShapeType::kSphere;
  s.radius = s.radius_top = radius;
  return s;
}
ColliderShape ColliderShape::capsule(Real radius, Real half_height) {
  ColliderShape s;
  s.type = ShapeType::kCapsule;
  s.radius = s.radius_top = radius;
  s.half_height = half_height;
  return s;
}
ColliderShape ColliderShape::tapered_capsule(Real radius, Real radius_top, Real half_height) {
  ColliderShape s;
  s.type = ShapeType::kTaperedCapsule;
  s.radius = radius;
  s.radius_top = radius_top;
  s.half_height = half_height;
  return s;
}
ColliderShape ColliderShape::cylinder(Real radius, Real half_height) {
  ColliderShape s;
  s.type = ShapeType::kCylinder;
  s.radius = s.radius_top = radius;
  s.half_height = half_height;
  return s;
}
ColliderShape ColliderShape::plane() {
  ColliderShape s;
  s.type = ShapeType::kPlane;
  return s;
}
ColliderShape ColliderShape::box(const Vec3& half_extents) {
  ColliderShape s;
  s.type = ShapeType::kBox;
  s.half_extents = half_extents;
  return s;
}
ColliderShape ColliderShape::convex(std::vector<Vec3> points) {
  ColliderShape s;
  s.type = ShapeType::kConvex;
  s.points = std::move(points);
  return s;
}

Status validate_shape(const ColliderShape& s) {
  // Sizes are capped at 1000 km: beyond that a shape is a unit error, and the closed forms'
  // squared distances in float would overflow.
  constexpr Real kMaxSize = 1e6f;
  const auto positive = [](Real x) { return x > 0 && x <= kMaxSize; };  // false for NaN
  const auto non_negative = [](Real x) { return x >= 0 && x <= kMaxSize; };
  switch (s.type) {
    case ShapeType::kSphere:
      if (!positive(s.radius)) return make_error(ErrorCode::kInvalidArgument, "sphere radius must be in (0, 1e6] m");
      break;
    case ShapeType::kCapsule:
    case ShapeType::kCylinder:
      if (!positive(s.radius) || !non_negative(s.half_height))
        return make_error(ErrorCode::kInvalidArgument, std::string(to_string(s.type)) +
                                                           " needs a radius in (0, 1e6] m and half_height in [0, 1e6] m");
      if (s.type == ShapeType::kCylinder && !(s.half_height > 0))
        return make_error(ErrorCode::kInvalidArgument, "cylinder half_height must be > 0");
      break;
    case ShapeType::kTaperedCapsule:
      if (!positive(s.radius) || !positive(s.radius_top) || !non_negative(s.half_height))
        return make_error(ErrorCode::kInvalidArgument, "tapered capsule needs radii in (0, 1e6] m and half_height in [0, 1e6] m");
      break;
    case ShapeType::kPlane:
      break;
    case ShapeType::kBox:
      if (!positive(s.half_extents.x()) || !positive(s.half_extents.y()) || !positive(s.half_extents.z()))
        return make_error(ErrorCode::kInvalidArgument, "box half extents must be in (0, 1e6] m");
      break;
    case ShapeType::kConvex:
      if (s.points.size() < 4) return make_error(ErrorCode::kInvalidArgument, "convex shape needs at least 4 points");
      for (const Vec3& p : s.points)
        if (!(p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxSize))
          return make_error(ErrorCode::kInvalidArgument, "convex shape has a point not finite or beyond 1e6 m");
      break;
  }
  return {};
}

PlacedShape place_shape(const ColliderShape& shape, const Transform& t) {
  PlacedShape p;
  p.type = shape.type;
  // Radii follow the transform's (assumed uniform) scale.
  const Real scale = t.linear().col(0).norm();
  p.bottom = t * Vec3(0, -shape.half_height, 0);
  p.top = t * Vec3(0, shape.half_height, 0);
  p.radius = shape.radius * scale;
  p.radius_top = shape.radius_top * scale;
  if (shape.type == ShapeType::kSphere) p.bottom = p.top = t.translation();
  if (shape.type == ShapeType::kTaperedCapsule) p.tapered = detail::tapered_capsule_axis(p.bottom, p.top, p.radius, p.radius_top);
  if (shape.type == ShapeType::kPlane) {
    p.bottom = t.translation();
    p.normal = (t.linear() * Vec3::UnitY()).normalized();
  }
  return p;
}

Result<SurfaceDistance> signed_distance(const ColliderShape& shape, const Transform& shape_to_world, const Vec3& p,
                                        DistancePath path) {
  if (Status s = validate_shape(shape); !s) return s.error();
  if (!all_finite_below(shape_to_world.matrix(), kMaxMagnitude) || !all_finite_below(p, kMaxMagnitude))
    return make_error(ErrorCode::kInvalidArgument, "transform or point not finite or beyond 1e15");
  if (path == DistancePath::kClosedFormWhereAvailable && shape.closed_form())
    return distance_to(place_shape(shape, shape_to_world), p);
  return detail::fcl_signed_distance_once(shape, shape_to_world, p);
}

Span<const ShapeType> shape_types() {
  static const ShapeType kAll[] = {ShapeType::kSphere, ShapeType::kCapsule, ShapeType::kTaperedCapsule, ShapeType::kCylinder,
                                   ShapeType::kPlane,  ShapeType::kBox,     ShapeType::kConvex};
  return Span<const ShapeType>(kAll, std::size(kAll));
}

}  // namespace clothsim
