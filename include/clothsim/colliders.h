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

/// A shape in its own frame. Round shapes have their axis along local +Y, centred at the origin.
struct ColliderShape {
  ShapeType type = ShapeType::kSphere;
  Real radius = Real(0.1);      ///< Sphere, capsule, cylinder; tapered capsule: radius at y = −half_height.
  Real radius_top = Real(0.1);  ///< Tapered capsule: radius at y = +half_height.
  Real half_height = 0;         ///< Half the axis segment (capsules, cylinder).
  Vec3 half_extents = Vec3::Constant(Real(0.1));  ///< Box.
  std::vector<Vec3> points;     ///< Convex hull points.

  static ColliderShape sphere(Real radius);
  static ColliderShape capsule(Real radius, Real half_height);
  static ColliderShape tapered_capsule(Real radius_bottom, Real radius_top, Real half_height);
  static ColliderShape cylinder(Real radius, Real half_height);
  static ColliderShape plane();
  static ColliderShape box(const Vec3& half_extents);
  static ColliderShape convex(std::vector<Vec3> points);

  /// True for the shapes with a closed-form particle query.
  bool closed_form() const { return type != ShapeType::kBox && type != ShapeType::kConvex; }
};

/// Checks that sizes are positive where they must be and at most 1e6 m (a larger one is a unit error).
Status validate_shape(const ColliderShape& shape);

/// A collider bound to a joint (moves with it) or to the world (`joint` = -1, `local` is its world
/// placement; move it with Garment::set_world_collider).
struct ColliderProxy {
  std::string name;
  ColliderShape shape;
  std::int32_t joint = -1;
  Transform local = Transform::Identity();  ///< Shape frame → joint frame (or world).
  bool fitted = false;                      ///< Made by fit_proxies.
};

/// Signed distance to a surface (negative inside) and the outward unit normal at the closest point.
struct SurfaceDistance {
  Real distance = 0;
  Vec3 normal = Vec3::UnitY();
};

// Closed-form queries in world space, about 2 ns each (inline, detail/closed_form-inl.h). A point
// exactly on an axis (or at a centre) gets a fixed push-out direction: any_perpendicular(axis)
// (+Y for a sphere's centre).
inline SurfaceDistance distance_to_sphere(const Vec3& p, const Vec3& centre, Real radius);
inline SurfaceDistance distance_to_capsule(const Vec3& p, const Vec3& a, const Vec3& b, Real radius);
/// Convex hull of the spheres (a, ra) and (b, rb): exact signed distance.
inline SurfaceDistance distance_to_tapered_capsule(const Vec3& p, const Vec3& a, const Vec3& b, Real ra, Real rb);
/// Finite cylinder with axis a → b and flat caps.
inline SurfaceDistance distance_to_cylinder(const Vec3& p, const Vec3& a, const Vec3& b, Real radius);
inline SurfaceDistance distance_to_plane(const Vec3& p, const Vec3& point, const Vec3& unit_normal);

/// A unit vector perpendicular to `axis` (deterministic).
inline Vec3 any_perpendicular(const Vec3& axis);

/// A round shape placed in the world: what the closed-form queries need, computed once per
/// (sub)step from the shape and its transform (rigid, or uniformly scaled).
struct PlacedShape {
  ShapeType type = ShapeType::kSphere;
  Vec3 a = Vec3::Zero();  ///< Sphere centre; axis start (local −Y end); plane point.
  Vec3 b = Vec3::Zero();  ///< Axis end (local +Y end).
  Vec3 n = Vec3::UnitY(); ///< Plane normal.
  Real ra = 0, rb = 0;    ///< Radii at a and b.
};
PlacedShape place_shape(const ColliderShape& shape, const Transform& shape_to_world);

/// Closed-form signed distance to a placed round shape (box and convex return +infinity).
inline SurfaceDistance distance_to(const PlacedShape& s, const Vec3& p);

/// Closed-form signed distance of a world point to a shape placed by `shape_to_world`
/// (rigid, or uniformly scaled). Errors for box and convex shapes (use signed_distance_fcl).
Result<SurfaceDistance> signed_distance(const ColliderShape& shape, const Transform& shape_to_world, const Vec3& p);

/// The same through FCL's narrowphase (GJK/EPA or FCL's own closed forms); the oracle the
/// closed-form routines are tested against, and the path for boxes and convex hulls. Tapered
/// capsules go to FCL as a fine convex polyhedron inscribed in them (96 around × 50 profile
/// points; the FCL-only collision path uses a coarse 24 × 14 one). Inside a polytope FCL's depth
/// is MPR's penetration, not the minimal one.
Result<SurfaceDistance> signed_distance_fcl(const ColliderShape& shape, const Transform& shape_to_world,
                                            const Vec3& p);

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
  /// build_garment shrinks fitted proxies until every loose garment particle starts at least this
  /// far (m) outside them in the bind pose, and drops a proxy that would lose most of its radius.
  Real garment_clearance = Real(0.01);
  /// build_garment drops fitted proxies farther than this (m) from every loose particle in the bind
  /// pose (a T-posed hand is no collider for a skirt). Infinity keeps them all.
  Real garment_reach = Real(0.1);
};

/// Fits proxies to the body's skin in its bind pose: per joint, the vertices it dominates give an
/// axis (PCA) and radii (a robust percentile); joints between fitted bones get spheres.
std::vector<ColliderProxy> fit_proxies(const Body& body, const ProxyFitSettings& settings);

}  // namespace clothsim

#include "clothsim/detail/closed_form-inl.h"
