// SPDX-License-Identifier: MIT
//
// Every FCL call of clothsim lives in this file. FCL runs in double precision here; its
// exceptions never leave this file.
#include "collision/fcl_backend.h"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/halfspace.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/continuous_collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <exception>

namespace clothsim::detail {

namespace {

using S = double;
using FclTransform = fcl::Transform3<S>;

// A query point is a tiny sphere; its radius is added back to the distance.
constexpr S kPointRadius = 1e-6;

// FCL's round shapes have their axis along local Z; ours along local Y.
FclTransform to_fcl(const Transform& t, ShapeType type) {
  FclTransform out = FclTransform::Identity();
  out.matrix() = t.matrix().cast<S>();
  if (type == ShapeType::kCapsule || type == ShapeType::kCylinder || type == ShapeType::kTaperedCapsule)
    out = out * Eigen::AngleAxis<S>(-M_PI / 2, Eigen::Matrix<S, 3, 1>::UnitX());
  // Uniform scale is folded into the geometry; keep FCL's transform rigid.
  Eigen::Matrix<S, 3, 3> r = out.linear();
  for (int c = 0; c < 3; ++c) r.col(c).normalize();
  out.linear() = r;
  return out;
}

// A tapered capsule for FCL: a convex polyhedron whose vertices lie on its surface (inscribed),
// rings of revolution of the round cone's profile, axis along local Z. FCL searches its vertices
// linearly (no faces), so the runtime path uses a coarse one and the test oracle a fine one.
enum class HullDetail { kCoarse, kFine };
std::shared_ptr<fcl::Convex<S>> tapered_capsule_hull(S ra, S rb, S half_height, HullDetail detail) {
  const int kAround = detail == HullDetail::kFine ? 96 : 24, kCap = detail == HullDetail::kFine ? 24 : 6;
  const S d = 2 * half_height;
  const S sin_phi = d > std::abs(ra - rb) ? (ra - rb) / d : (ra > rb ? 1.0 : -1.0);
  const S phi = std::asin(std::clamp(sin_phi, -1.0, 1.0));
  // Profile in (z, r): bottom cap from the pole to the tangent ring, top cap from its ring to its pole.
  std::vector<std::pair<S, S>> profile;
  for (int i = 0; i <= kCap; ++i) {  // angle from −π/2 (pole) to φ on sphere a at z = −h
    const S a = -M_PI / 2 + (phi + M_PI / 2) * i / kCap;
    profile.push_back({-half_height + ra * std::sin(a), ra * std::cos(a)});
  }
  for (int i = 0; i <= kCap; ++i) {  // from φ to +π/2 on sphere b at z = +h
    const S a = phi + (M_PI / 2 - phi) * i / kCap;
    profile.push_back({half_height + rb * std::sin(a), rb * std::cos(a)});
  }
  auto vertices = std::make_shared<std::vector<fcl::Vector3<S>>>();
  for (const auto& [z, r] : profile) {
    if (r < 1e-12) {
      vertices->push_back({0, 0, z});
      continue;
    }
    for (int k = 0; k < kAround; ++k) {
      const S t = 2 * M_PI * k / kAround;
      vertices->push_back({r * std::cos(t), r * std::sin(t), z});
    }
  }
  // FCL's GJK/EPA only needs the support function (vertices); without faces it searches the
  // vertices linearly, which is what we want for a test oracle.
  auto faces = std::make_shared<std::vector<int>>();
  return std::make_shared<fcl::Convex<S>>(vertices, 0, faces, false);
}

std::shared_ptr<fcl::CollisionGeometry<S>> make_geometry(const ColliderShape& shape, S scale,
                                                         HullDetail detail = HullDetail::kCoarse) {
  switch (shape.type) {
    case ShapeType::kSphere:
      return std::make_shared<fcl::Sphere<S>>(shape.radius * scale);
    case ShapeType::kCapsule:
      return std::make_shared<fcl::Capsule<S>>(shape.radius * scale, 2 * shape.half_height * scale);
    case ShapeType::kCylinder:
      return std::make_shared<fcl::Cylinder<S>>(shape.radius * scale, 2 * shape.half_height * scale);
    case ShapeType::kTaperedCapsule:
      return tapered_capsule_hull(shape.radius * scale, shape.radius_top * scale, shape.half_height * scale, detail);
    case ShapeType::kPlane:
      return std::make_shared<fcl::Halfspace<S>>(fcl::Vector3<S>(0, 1, 0), 0);
    case ShapeType::kBox:
      return std::make_shared<fcl::Box<S>>((2 * shape.half_extents.cast<S>() * scale).eval());
    case ShapeType::kConvex: {
      auto vertices = std::make_shared<std::vector<fcl::Vector3<S>>>();
      for (const Vec3& p : shape.points) vertices->push_back(p.cast<S>() * scale);
      auto faces = std::make_shared<std::vector<int>>();
      return std::make_shared<fcl::Convex<S>>(vertices, 0, faces, false);
    }
  }
  return nullptr;
}

// Signed distance of a point (a tiny sphere) to a placed shape. Outside: FCL's distance (its
// closed forms, else GJK). Inside: FCL's collision with contacts (closed forms, else MPR) for the
// depth and normal. FCL's signed-distance EPA is not used: on fine polytopes it trips an assert
// inside FCL (abort, no exception to catch), and for half-spaces it dereferences a null libccd
// support function; FCL also has no half-space distance, so an outside point's distance to a
// plane is the plane equation.
bool signed_distance(fcl::CollisionObject<S>& point, fcl::CollisionObject<S>& shape, const Vec3& p,
                     const Vec3& shape_centre, SurfaceDistance& out) {
  const bool halfspace = shape.collisionGeometry()->getNodeType() == fcl::GEOM_HALFSPACE;
  fcl::CollisionRequest<S> contact_request(1, true);
  fcl::CollisionResult<S> contact;
  fcl::collide(&point, &shape, contact_request, contact);
  if (contact.numContacts() > 0) {
    const fcl::Contact<S>& c = contact.getContact(0);
    // The contact normal points from the point's sphere into the shape: outward is its opposite.
    out.distance = static_cast<Real>(kPointRadius - c.penetration_depth);
    out.normal = (-c.normal).normalized().cast<Real>();
    return std::isfinite(out.distance) && out.normal.allFinite();
  }
  if (halfspace) {
    const fcl::Transform3<S>& t = shape.getTransform();
    const fcl::Vector3<S> n = (t.linear() * fcl::Vector3<S>::UnitY()).normalized();
    out.distance = static_cast<Real>(n.dot(p.cast<S>() - t.translation()));
    out.normal = n.cast<Real>();
    return true;
  }
  fcl::DistanceRequest<S> request(/*nearest points*/ true, /*signed*/ false, 0, 0, /*tolerance*/ 1e-7, fcl::GST_INDEP);
  fcl::DistanceResult<S> result;
  fcl::distance(&point, &shape, request, result);
  const S d = result.min_distance + kPointRadius;
  // nearest_points[1] is on the shape (world frame in FCL 0.7).
  fcl::Vector3<S> dir = p.cast<S>() - result.nearest_points[1];
  const S len = dir.norm();
  if (len > 1e-9)
    dir /= len;
  else {
    dir = (p - shape_centre).cast<S>();
    if (dir.norm() < 1e-12) dir = fcl::Vector3<S>::UnitY();
    dir.normalize();
  }
  out.distance = static_cast<Real>(d);
  out.normal = dir.cast<Real>();
  return std::isfinite(d);
}

// FCL asserts (abort, nothing to catch) on non-finite queries, e.g. in its sphere–box test, and
// a diverging substep can hand us one before the step's reset catches it: such queries are
// refused here and reported as a backend warning.
bool queryable(const Vec3& p) { return all_finite_below(p, kMaxMagnitude); }
bool queryable(const Transform& t) { return all_finite_below(t.matrix(), kMaxMagnitude); }

// A collision object whose world AABB is set by us (swept bounds), not computed from its shape.
class BoundsObject : public fcl::CollisionObject<S> {
 public:
  using fcl::CollisionObject<S>::CollisionObject;
  void set_bounds(const Aabb& b) {
    aabb.min_ = b.min.cast<S>();
    aabb.max_ = b.max.cast<S>();
  }
};

struct PairCollector {
  std::vector<ClusterProxyPair>* pairs = nullptr;
};

bool collect_pair(fcl::CollisionObject<S>* o1, fcl::CollisionObject<S>* o2, void* data) {
  auto* c = static_cast<PairCollector*>(data);
  // user_data encodes (kind << 31 | index): kind 1 = cluster, 0 = proxy.
  auto tag1 = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(o1->getUserData()));
  auto tag2 = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(o2->getUserData()));
  if ((tag1 >> 31) == 0) std::swap(tag1, tag2);
  if ((tag1 >> 31) == 1 && (tag2 >> 31) == 0 && c->pairs->size() < c->pairs->capacity())
    c->pairs->push_back({tag1 & 0x7fffffffu, tag2});
  return false;  // keep going
}

}  // namespace

struct FclBackend::Impl {
  std::vector<ColliderShape> shapes;
  std::vector<std::shared_ptr<fcl::CollisionGeometry<S>>> geometry;  // narrowphase, unit scale
  std::vector<std::unique_ptr<fcl::CollisionObject<S>>> narrow;      // narrowphase objects
  std::shared_ptr<fcl::Box<S>> bounds_shape = std::make_shared<fcl::Box<S>>(1, 1, 1);
  std::vector<std::unique_ptr<BoundsObject>> proxy_bounds, cluster_bounds;
  fcl::DynamicAABBTreeCollisionManager<S> proxy_tree, cluster_tree;
  std::shared_ptr<fcl::Sphere<S>> point_shape = std::make_shared<fcl::Sphere<S>>(kPointRadius);
  std::unique_ptr<fcl::CollisionObject<S>> point;
  bool registered = false;
};

FclBackend::FclBackend() : m_impl(std::make_unique<Impl>()) {}
FclBackend::~FclBackend() = default;
FclBackend::FclBackend(FclBackend&&) noexcept = default;
FclBackend& FclBackend::operator=(FclBackend&&) noexcept = default;


Status FclBackend::init(const std::vector<ColliderProxy>& proxies, std::size_t cluster_count) {
  try {
    Impl& m = *m_impl;
    m.point = std::make_unique<fcl::CollisionObject<S>>(m.point_shape);
    for (std::size_t i = 0; i < proxies.size(); ++i) {
      m.shapes.push_back(proxies[i].shape);
      m.proxy_bounds.push_back(std::make_unique<BoundsObject>(m.bounds_shape));
      m.proxy_bounds.back()->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(i)));
    }
    for (std::size_t c = 0; c < cluster_count; ++c) {
      m.cluster_bounds.push_back(std::make_unique<BoundsObject>(m.bounds_shape));
      m.cluster_bounds.back()->setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(c | 0x80000000u)));
    }
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kUnsupported, std::string("FCL could not create a collider: ") + e.what());
  }
  return {};
}

Status FclBackend::enable_narrowphase() {
  Impl& m = *m_impl;
  if (!m.narrow.empty() || m.shapes.empty()) return {};
  try {
    for (const ColliderShape& shape : m.shapes) {
      m.geometry.push_back(make_geometry(shape, 1.0));
      m.narrow.push_back(std::make_unique<fcl::CollisionObject<S>>(m.geometry.back()));
    }
  } catch (const std::exception& e) {
    m.geometry.clear();
    m.narrow.clear();
    return make_error(ErrorCode::kUnsupported, std::string("FCL could not create a collider: ") + e.what());
  }
  return {};
}

bool FclBackend::narrowphase_enabled() const { return !m_impl->narrow.empty(); }

bool FclBackend::overlapping_pairs(Span<const Aabb> proxy_boxes, Span<const Aabb> cluster_boxes,
                                   std::vector<ClusterProxyPair>& pairs) {
  Impl& m = *m_impl;
  pairs.clear();
  try {
    for (std::size_t i = 0; i < m.proxy_bounds.size(); ++i) m.proxy_bounds[i]->set_bounds(proxy_boxes[i]);
    for (std::size_t c = 0; c < m.cluster_bounds.size(); ++c) m.cluster_bounds[c]->set_bounds(cluster_boxes[c]);
    if (!m.registered) {
      for (auto& o : m.proxy_bounds) m.proxy_tree.registerObject(o.get());
      for (auto& o : m.cluster_bounds) m.cluster_tree.registerObject(o.get());
      m.proxy_tree.setup();
      m.cluster_tree.setup();
      m.registered = true;
    } else {
      m.proxy_tree.update();
      m.cluster_tree.update();
    }
    PairCollector collector{&pairs};
    m.proxy_tree.collide(&m.cluster_tree, &collector, &collect_pair);
  } catch (const std::exception&) {
    pairs.clear();
    return false;
  }
  // The tree walk order depends on the tree's shape; sort for a deterministic contact order.
  std::sort(pairs.begin(), pairs.end(), [](const ClusterProxyPair& a, const ClusterProxyPair& b) {
    return a.cluster != b.cluster ? a.cluster < b.cluster : a.proxy < b.proxy;
  });
  return true;
}

bool FclBackend::point_distance(std::size_t proxy, const Transform& shape_to_world, const Vec3& p, SurfaceDistance& out) {
  Impl& m = *m_impl;
  if (m.narrow.empty() || !queryable(p) || !queryable(shape_to_world)) return false;
  try {
    const ColliderShape& shape = m.shapes[proxy];
    const S scale = shape_to_world.linear().col(0).norm();
    if (std::abs(scale - 1) > 1e-6) {
      // A scaled joint: FCL shapes are unscaled, so build this one at its scale (rare; allocates).
      auto g = make_geometry(shape, scale);
      fcl::CollisionObject<S> o(g, to_fcl(shape_to_world, shape.type));
      m.point->setTransform(FclTransform(Eigen::Translation<S, 3>(p.cast<S>())));
      return signed_distance(*m.point, o, p, shape_to_world.translation(), out);
    }
    fcl::CollisionObject<S>& o = *m.narrow[proxy];
    o.setTransform(to_fcl(shape_to_world, shape.type));
    o.computeAABB();
    m.point->setTransform(FclTransform(Eigen::Translation<S, 3>(p.cast<S>())));
    m.point->computeAABB();
    return signed_distance(*m.point, o, p, shape_to_world.translation(), out);
  } catch (const std::exception&) {
    return false;
  }
}

bool FclBackend::point_sweep(std::size_t proxy, const Transform& t0, const Transform& t1, const Vec3& p0,
                             const Vec3& p1, bool& hit, Real& time) {
  Impl& m = *m_impl;
  hit = false;
  time = 1;
  if (m.narrow.empty() || !queryable(p0) || !queryable(p1) || !queryable(t0) || !queryable(t1)) return false;
  try {
    const ColliderShape& shape = m.shapes[proxy];
    const FclTransform a0 = to_fcl(t0, shape.type), a1 = to_fcl(t1, shape.type);
    const FclTransform b0(Eigen::Translation<S, 3>(p0.cast<S>())), b1(Eigen::Translation<S, 3>(p1.cast<S>()));
    fcl::ContinuousCollisionRequest<S> request;
    request.ccd_motion_type = fcl::CCDM_LINEAR;
    request.gjk_solver_type = fcl::GST_LIBCCD;
    fcl::ContinuousCollisionResult<S> result;
    fcl::continuousCollide(m.geometry[proxy].get(), a0, a1, m.point_shape.get(), b0, b1, request, result);
    hit = result.is_collide;
    time = static_cast<Real>(result.time_of_contact);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

Result<SurfaceDistance> fcl_signed_distance_once(const ColliderShape& shape, const Transform& shape_to_world,
                                                 const Vec3& p) {
  try {
    const S scale = shape_to_world.linear().col(0).norm();
    auto g = make_geometry(shape, scale, HullDetail::kFine);
    fcl::CollisionObject<S> o(g, to_fcl(shape_to_world, shape.type));
    auto point_shape = std::make_shared<fcl::Sphere<S>>(kPointRadius);
    fcl::CollisionObject<S> point(point_shape, FclTransform(Eigen::Translation<S, 3>(p.cast<S>())));
    SurfaceDistance out;
    if (!signed_distance(point, o, p, shape_to_world.translation(), out))
      return make_error(ErrorCode::kUnsupported, "FCL returned a non-finite distance");
    return out;
  } catch (const std::exception& e) {
    return make_error(ErrorCode::kUnsupported, std::string("FCL failed: ") + e.what());
  }
}

}  // namespace clothsim::detail
