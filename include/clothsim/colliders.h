// SPDX-License-Identifier: MIT
//
// Collider proxies: spheres, capsules, tapered capsules, cylinders and planes with closed-form
// particle queries (the hot path), boxes and convex hulls through FCL; bound to a joint with a
// local offset, or placed in the world. Fitted automatically from a body's skin.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "clothsim/body.h"
#include "clothsim/result.h"
#include "clothsim/types.h"

namespace clothsim {

enum class ShapeType : std::uint8_t {
  kSphere,
  kCapsule,
  kTaperedCapsule,
  kCylinder,
  kPlane,   ///< Half-space: local y < 0 is inside.
  kBox,     ///< Through FCL.
  kConvex,  ///< Convex hull of `points`, through FCL.
};

const char* to_string(ShapeType type);

/// A shape in its own frame. Round shapes have their axis along local +Y, centred at the origin,
/// from the bottom end (y = −half_height) to the top end (y = +half_height).
struct ColliderShape {
  ShapeType type = ShapeType::kSphere;
  Real radius = Real(0.1);      ///< Sphere, capsule, cylinder; tapered capsule: the radius at the bottom end.
  Real radius_top = Real(0.1);  ///< Tapered capsule: the radius at the top end (= radius for the others).
  Real half_height = 0;         ///< Half the axis segment (capsules, cylinder).
  Vec3 half_extents = Vec3::Constant(Real(0.1));  ///< Box.
  std::vector<Vec3> points;     ///< Convex hull points.

  static ColliderShape sphere(Real radius);
  static ColliderShape capsule(Real radius, Real half_height);
  static ColliderShape tapered_capsule(Real radius, Real radius_top, Real half_height);
  static ColliderShape cylinder(Real radius, Real half_height);
  static ColliderShape plane();
  static ColliderShape box(const Vec3& half_extents);
  static ColliderShape convex(std::vector<Vec3> points);

  /// True for the shapes with a closed-form particle query.
  bool closed_form() const { return type != ShapeType::kBox && type != ShapeType::kConvex; }
};

/// Checks that sizes are positive where they must be and at most 1e6 m (a larger one is a unit error).
Status validate_shape(const ColliderShape& shape);

/// A collider bound to a joint (moves with it) or to the world (`joint` = kWorldJoint, `local` is
/// its world placement; move it with Garment::set_world_proxy).
struct ColliderProxy {
  std::string name;
  ColliderShape shape;
  std::int32_t joint = kWorldJoint;
  Transform local = Transform::Identity();  ///< Shape frame → joint frame (or world).
  bool fitted = false;                      ///< Made by fit_proxies.
};

/// Signed distance to a surface (negative inside) and the outward unit normal at the closest point.
struct SurfaceDistance {
  Real distance = 0;
  Vec3 normal = Vec3::UnitY();
};

// Closed-form queries in world space, a few nanoseconds each (inline, detail/closed_form-inl.h;
// benchmarks/results/README.md has the measured costs). A point exactly on an axis (or at a
// centre) gets a fixed push-out direction: any_perpendicular(axis) (+Y for a sphere's centre).
inline SurfaceDistance distance_to_sphere(const Vec3& p, const Vec3& centre, Real radius);
inline SurfaceDistance distance_to_capsule(const Vec3& p, const Vec3& bottom, const Vec3& top, Real radius);
/// Convex hull of the spheres (bottom, radius) and (top, radius_top): exact signed distance.
inline SurfaceDistance distance_to_tapered_capsule(const Vec3& p, const Vec3& bottom, const Vec3& top, Real radius,
                                                   Real radius_top);
/// Finite cylinder with axis bottom → top and flat caps.
inline SurfaceDistance distance_to_cylinder(const Vec3& p, const Vec3& bottom, const Vec3& top, Real radius);
inline SurfaceDistance distance_to_plane(const Vec3& p, const Vec3& point, const Vec3& unit_normal);

/// A unit vector perpendicular to `axis` (deterministic).
inline Vec3 any_perpendicular(const Vec3& axis);

namespace detail {
/// The terms of a tapered capsule's query that depend on the shape alone (tapered_capsule_axis).
/// Made once per placement, they take two square roots and two divisions off each point query,
/// with the same bits as making them per query.
struct TaperedCapsuleAxis {
  bool made = false;       ///< False: not made (a PlacedShape filled by hand); queries make them.
  bool one_sphere = true;  ///< One end's sphere holds the other: the hull is the larger sphere.
  Vec3 u = Vec3::UnitY();  ///< The unit axis, bottom → top.
  Real sin_phi = 0, cos_phi = 1;  ///< The side's outward normal in the (axial, radial) half-plane.
  Real side_length = 0;    ///< Length of the side along its tangent line: |top − bottom|·cos φ.
};
}  // namespace detail

/// A round shape placed in the world: what the closed-form queries need, computed once per
/// (sub)step from the shape and its transform (rigid, or uniformly scaled) by place_shape.
struct PlacedShape {
  ShapeType type = ShapeType::kSphere;
  Vec3 bottom = Vec3::Zero();   ///< Sphere centre; the axis' bottom end; a plane's point.
  Vec3 top = Vec3::Zero();      ///< The axis' top end.
  Vec3 normal = Vec3::UnitY();  ///< Plane normal.
  Real radius = 0;              ///< At the bottom end (the only one but for a tapered capsule).
  Real radius_top = 0;          ///< At the top end.
  detail::TaperedCapsuleAxis tapered;  ///< A tapered capsule's axis terms (place_shape makes them).
};
PlacedShape place_shape(const ColliderShape& shape, const Transform& shape_to_world);

/// Closed-form signed distance to a placed shape with a closed form (ColliderShape::closed_form();
/// a contract: boxes and hulls assert, and give +infinity where asserts are off). The hot path.
inline SurfaceDistance distance_to(const PlacedShape& s, const Vec3& p);

/// How signed_distance answers.
enum class DistancePath {
  kClosedFormWhereAvailable,  ///< Closed form for round shapes and planes, FCL for boxes and hulls.
  kFcl,                       ///< FCL's narrowphase for every shape: the oracle the closed forms are tested against.
};

/// Signed distance of a world point to a shape placed by `shape_to_world` (rigid, or uniformly
/// scaled), every shape type. Errors: an invalid shape, a transform or point not finite or
/// beyond 1e15, FCL failing. Through FCL, tapered capsules are a fine convex polyhedron
/// inscribed in them (96 around × 50 profile points; the FCL-only collision path uses a coarse
/// 24 × 14 one), and inside a polytope the depth is MPR's penetration, not the minimal one.
Result<SurfaceDistance> signed_distance(const ColliderShape& shape, const Transform& shape_to_world, const Vec3& p,
                                        DistancePath path = DistancePath::kClosedFormWhereAvailable);

/// Every shape type, in enum order (for programs and tests that go through them all).
Span<const ShapeType> shape_types();

struct ProxyFitSettings {
  bool enabled = true;
  /// A body vertex belongs to the joint with its largest weight when that weight is at least this.
  Real min_weight = Real(0.5);
  int min_vertices = 12;            ///< Joints dominating fewer vertices get no proxy.
  Real radius_percentile = Real(0.95);  ///< Robust radius: this percentile of radial distances.
  Real axis_trim = Real(0.02);      ///< Fraction of the extent trimmed at each end (outliers).
  bool tapered = true;              ///< Tapered capsules (else plain capsules).
  bool joint_spheres = true;        ///< Spheres at joints between two fitted bones (the seed's knees).
  Real inflate = 0;                 ///< m added to every fitted radius (negative shrinks).
};

/// Fits proxies to the body's skin in its bind pose: per joint, the vertices it dominates give an
/// axis (PCA) and radii (a robust percentile); joints between fitted bones get spheres. Empty
/// when fitting is disabled; an error when the body has no skin or no joint dominates enough
/// vertices to fit (build_garment turns that into a warning: the garment then collides with the
/// hand-made proxies only).
Result<std::vector<ColliderProxy>> fit_proxies(const Body& body, const ProxyFitSettings& settings);

}  // namespace clothsim

#include "clothsim/detail/closed_form-inl.h"
