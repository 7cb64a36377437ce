// SPDX-License-Identifier: MIT
#include "collision/world_contacts.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "collision/contact_response.h"

namespace clothsim::detail {

namespace {

Real sign_of(Real x) { return x < 0 ? Real(-1) : Real(1); }

// A particle moving farther than this (in the collider's frame) within a substep could pass
// through the shape between two tests: its path is swept. 0: never (a plane is a half-space).
Real thinnest_half_size(const ColliderShape& s) {
  switch (s.type) {
    case ShapeType::kSphere: return s.radius;
    case ShapeType::kCapsule:
    case ShapeType::kTaperedCapsule: return std::min(s.radius, s.radius_top);
    case ShapeType::kCylinder: return std::min(s.radius, s.half_height);
    case ShapeType::kBox: return s.half_extents.minCoeff();
    case ShapeType::kPlane:
    case ShapeType::kConvex: return 0;
  }
  return 0;
}

// Sphere tracing p0 → p1 against the shape grown by the thickness: the first point of the path
// within it, unless the path starts there (then the end test has decided: it moves away).
bool sweep_shape(const ColliderShape& shape, const PlacedShape& placed, const Vec3& p0, const Vec3& p1, Real thickness,
                 Vec3& target, Vec3& normal) {
  const Vec3 path = p1 - p0;
  const Real length = path.norm();
  Real s = 0;
  for (int i = 0; i < 32 && s <= length; ++i) {
    const Vec3 q = p0 + (s / length) * path;
    const SurfaceDistance d = distance_to_local_shape(shape, placed, q);
    if (d.distance < thickness + Real(1e-5)) {
      if (i == 0) return false;
      normal = d.normal;
      target = q + (thickness - d.distance) * d.normal;
      return true;
    }
    s += d.distance - thickness;
  }
  return false;
}

bool contact_mesh(const CollisionMesh& mesh, const Vec3& p0, const Vec3& p1, Real thickness, Vec3& target, Vec3& normal) {
  const ClosestPoint cp = mesh.bvh.closest_point(p1, thickness + (p1 - p0).norm());
  if (!cp.found()) return false;
  const Vec3& n = mesh.face_normals[cp.triangle];
  Real side = 1;
  bool crossed = false;
  if (mesh.sides == MeshSides::kOutside) {
    crossed = (p1 - cp.point).dot(n) < 0;  // behind the closest triangle: inside
  } else if (!n.isZero()) {
    // The side it started on; crossed when its path meets the triangle's plane on the triangle.
    const Triangle& t = mesh.bvh.triangles()[cp.triangle];
    const Vec3 &a = mesh.bvh.positions()[t.v[0]], &b = mesh.bvh.positions()[t.v[1]], &c = mesh.bvh.positions()[t.v[2]];
    const Real s0 = (p0 - a).dot(n), s1 = (p1 - a).dot(n);
    side = sign_of(s0);
    if (s0 * s1 < 0) {
      const Vec3 q = p0 + (s0 / (s0 - s1)) * (p1 - p0);
      Vec3 barycentric;
      crossed = (closest_point_on_triangle(q, a, b, c, barycentric) - q).squaredNorm() <= thickness * thickness;
    }
  }
  if (crossed) {
    normal = side * n;
  } else if (cp.distance < thickness) {
    // On its own side (or around an edge): straight away from the closest point.
    normal = cp.distance > Real(1e-7) ? Vec3((p1 - cp.point) / cp.distance) : Vec3(side * n);
    if (normal.isZero()) return false;  // on a degenerate triangle
  } else {
    return false;
  }
  target = cp.point + thickness * normal;
  return true;
}

}  // namespace

SurfaceDistance distance_to_box(const Vec3& p, const Vec3& h) {
  const Vec3 q = p.cwiseAbs() - h;
  const Vec3 sign(sign_of(p.x()), sign_of(p.y()), sign_of(p.z()));
  SurfaceDistance d;
  if ((q.array() > 0).any()) {
    const Vec3 out = q.cwiseMax(Vec3::Zero());
    d.distance = out.norm();
    d.normal = out.cwiseProduct(sign) / d.distance;
  } else {
    int axis = 0;
    d.distance = q.maxCoeff(&axis);
    d.normal = Vec3::Zero();
    d.normal[axis] = sign[axis];
  }
  return d;
}

SurfaceDistance distance_to_height_field(const HeightField& field, const Vec3& p) {
  SurfaceDistance d;
  Real height = 0, slope_x = 0, slope_z = 0;
  if (!field.sample(p.x(), p.z(), height, slope_x, slope_z)) {
    d.distance = std::numeric_limits<Real>::infinity();
    return d;
  }
  const Vec3 up(-slope_x, 1, -slope_z);
  const Real length = up.norm();
  d.normal = up / length;
  d.distance = (p.y() - height) / length;
  return d;
}

SurfaceDistance distance_to_local_shape(const ColliderShape& shape, const PlacedShape& placed, const Vec3& p) {
  return shape.type == ShapeType::kBox ? distance_to_box(p, shape.half_extents) : distance_to(placed, p);
}

bool WorldContacts::begin_frame(const WorldColliders& world, const DVec3& origin, const SpringNetwork& net, const SVec3* x,
                                const SVec3* v, Real dt, const GarmentSettings& settings) {
  const Span<const WorldCollider> colliders = world.colliders();
  const std::size_t n = colliders.size();
  const std::size_t nc = net.cluster_begin.empty() ? 0 : net.cluster_begin.size() - 1;
  const Real thickness = settings.collision.thickness;
  // Sized for the most colliders seen: a step allocates only when the set grows past that.
  m_placed.resize(n);
  m_candidate_begin.resize(nc + 1);
  if (m_candidates.capacity() < n * nc) m_candidates.reserve(n * nc);
  m_candidates.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const WorldCollider& w = colliders[i];
    Placed& c = m_placed[i];
    c.collider = &w;
    // The set's frame → the simulation's, in double: either origin may be far out.
    Transform to_sim = w.placement;
    to_sim.translation() = (w.placement.translation().cast<double>() + (world.origin() - origin)).cast<Real>();
    c.to_sim_rotation = to_sim.linear();
    c.to_sim_translation = to_sim.translation();
    c.to_local = to_sim.inverse(Eigen::Isometry);
    c.unbounded = w.kind == WorldColliderKind::kShape && w.shape.type == ShapeType::kPlane;
    if (w.kind == WorldColliderKind::kShape) {
      c.shape = place_shape(w.shape, Transform::Identity());
      c.thin = thinnest_half_size(w.shape);
    }
    if (!c.unbounded) {  // from its own bounds: world coordinates far out are too coarse for them
      const Aabb& local = w.local_bounds;
      c.box = Aabb{};
      for (int corner = 0; corner < 8; ++corner)
        c.box.grow(to_sim * Vec3((corner & 1) ? local.max.x() : local.min.x(), (corner & 2) ? local.max.y() : local.min.y(),
                                 (corner & 4) ? local.max.z() : local.min.z()));
      c.box.min.array() -= thickness;
      c.box.max.array() += thickness;
    }
  }
  // Per cluster, the colliders its bounds over the frame reach.
  const Real g = settings.gravity.norm();
  for (std::size_t k = 0; k < nc; ++k) {
    const Aabb box = cluster_bounds(net, k, x, v, dt, g, 0);  // the colliders' boxes carry the thickness
    m_candidate_begin[k] = static_cast<std::uint32_t>(m_candidates.size());
    for (std::size_t i = 0; i < n; ++i) {
      const Placed& c = m_placed[i];
      bool reach = false;
      if (c.unbounded) {  // the box's corner deepest along the plane's normal
        const Vec3 up = c.to_sim_rotation.col(1);
        const Vec3 deepest(up.x() > 0 ? box.min.x() : box.max.x(), up.y() > 0 ? box.min.y() : box.max.y(),
                           up.z() > 0 ? box.min.z() : box.max.z());
        reach = (deepest - c.to_sim_translation).dot(up) < thickness;
      } else {
        reach = box.overlaps(c.box);
      }
      if (reach) m_candidates.push_back(static_cast<std::uint32_t>(i));
    }
  }
  m_candidate_begin[nc] = static_cast<std::uint32_t>(m_candidates.size());
  return !m_candidates.empty();
}

bool WorldContacts::contact(const Placed& c, const Vec3& p0, const Vec3& p1, Real thickness, Vec3& target,
                            Vec3& normal) const {
  const WorldCollider& w = *c.collider;
  if (w.kind == WorldColliderKind::kMesh) return contact_mesh(*w.mesh, p0, p1, thickness, target, normal);
  const SurfaceDistance d = w.kind == WorldColliderKind::kShape ? distance_to_local_shape(w.shape, c.shape, p1)
                                                                : distance_to_height_field(*w.field, p1);
  if (d.distance < thickness) {
    normal = d.normal;
    target = p1 + (thickness - d.distance) * d.normal;
    return true;
  }
  // A height field is solid below: nothing passes it between two tests.
  return w.kind == WorldColliderKind::kShape && c.thin > 0 && (p1 - p0).squaredNorm() > c.thin * c.thin &&
         sweep_shape(w.shape, c.shape, p0, p1, thickness, target, normal);
}

std::uint32_t WorldContacts::collide(const SpringNetwork& net, SVec3* x, SVec3* v, const SVec3* x_start, Real h,
                                     const CollisionSettings& settings, StepStats& stats) const {
  const Real thickness = settings.thickness, mu_s = settings.static_friction, mu_k = settings.kinetic_friction;
  const Real inv_h = 1 / h;
  std::uint32_t contacts = 0;
  const std::size_t nc = m_candidate_begin.size() - 1;  // begin_frame ran: at least one entry
  for (std::size_t k = 0; k < nc; ++k) {
    const std::uint32_t first = m_candidate_begin[k], last = m_candidate_begin[k + 1];
    if (first == last) continue;
    for (std::uint32_t p = net.cluster_begin[k]; p < net.cluster_begin[k + 1]; ++p) {
      const Vec3 x0 = x_start[p].cast<Real>();
      Vec3 x1 = x[p].cast<Real>();
      for (std::uint32_t ci = first; ci < last; ++ci) {
        const Placed& c = m_placed[m_candidates[ci]];
        ++stats.world_tests;
        if (!c.unbounded) {  // the path's bounds against the collider's
          const Vec3 lo = x0.cwiseMin(x1), hi = x0.cwiseMax(x1);
          if ((lo.array() > c.box.max.array()).any() || (hi.array() < c.box.min.array()).any()) continue;
        }
        Vec3 target, normal;
        if (!contact(c, c.to_local * x0, c.to_local * x1, thickness, target, normal)) continue;
        target = c.to_sim_rotation * target + c.to_sim_translation;
        normal = c.to_sim_rotation * normal;
        x1 = respond_to_contact(x[p], v[p], x0, x1, target, normal, Vec3::Zero(), 0, mu_s, mu_k, inv_h);
        ++contacts;
      }
    }
  }
  return contacts;
}

}  // namespace clothsim::detail
