// SPDX-License-Identifier: MIT
#include "clothsim/world_colliders.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "collision/world_contacts.h"

namespace clothsim {

namespace {

constexpr double kMaxSize = 1e6;  // m: a larger collider is a unit error

// Rigid within float rounding: orthonormal columns, no mirror.
Status validate_placement(const Transform& t) {
  if (!all_finite_below(t.matrix(), kMaxMagnitude))
    return make_error(ErrorCode::kInvalidArgument, "world collider placement is not finite (or beyond 1e15)");
  const Mat3 r = t.linear();
  if ((r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff() > Real(1e-3) || r.determinant() < 0)
    return make_error(ErrorCode::kInvalidArgument, "world collider placement must be rigid (scale the shape, not its placement)");
  return {};
}

// The collider's bounds in its own frame (a plane has none).
Aabb local_bounds(const WorldCollider& c) {
  Aabb box;
  switch (c.kind) {
    case WorldColliderKind::kShape: {
      const ColliderShape& s = c.shape;
      if (s.type == ShapeType::kPlane) break;
      if (s.type == ShapeType::kBox) {
        box.grow(-s.half_extents);
        box.grow(s.half_extents);
      } else {
        const Real r = std::max(s.radius, s.radius_top);
        box.grow(Vec3(-r, -s.half_height - r, -r));
        box.grow(Vec3(r, s.half_height + r, r));
      }
      break;
    }
    case WorldColliderKind::kMesh:
      for (const Vec3& p : c.mesh->bvh.positions()) box.grow(p);
      break;
    case WorldColliderKind::kHeightField: {
      const HeightField& f = *c.field;
      const auto [lo, hi] = std::minmax_element(f.heights.begin(), f.heights.end());
      // Solid below: deep enough under the lowest sample for anything a substep can push there.
      const Real depth = std::max(Real(1), *hi - *lo);
      box.grow(Vec3(0, *lo - depth, 0));
      box.grow(Vec3(f.spacing * Real(f.columns - 1), *hi, f.spacing * Real(f.rows - 1)));
      break;
    }
  }
  return box;
}

}  // namespace

bool HeightField::sample(Real x, Real z, Real& height, Real& slope_x, Real& slope_z) const {
  if (columns < 2 || rows < 2 || heights.size() != std::size_t{columns} * rows) return false;  // not a valid field
  const Real u = x / spacing, w = z / spacing;
  if (!(u >= 0 && w >= 0 && u <= Real(columns - 1) && w <= Real(rows - 1))) return false;
  const std::uint32_t i = std::min(static_cast<std::uint32_t>(u), columns - 2);
  const std::uint32_t j = std::min(static_cast<std::uint32_t>(w), rows - 2);
  const Real fu = u - Real(i), fw = w - Real(j);
  const Real h00 = heights[j * columns + i], h10 = heights[j * columns + i + 1];
  const Real h01 = heights[(j + 1) * columns + i], h11 = heights[(j + 1) * columns + i + 1];
  height = (1 - fw) * ((1 - fu) * h00 + fu * h10) + fw * ((1 - fu) * h01 + fu * h11);
  slope_x = ((1 - fw) * (h10 - h00) + fw * (h11 - h01)) / spacing;
  slope_z = ((1 - fu) * (h01 - h00) + fu * (h11 - h10)) / spacing;
  return true;
}

Status validate_height_field(const HeightField& f) {
  if (f.columns < 2 || f.rows < 2)
    return make_error(ErrorCode::kInvalidArgument, "height field needs at least 2 x 2 samples");
  if (static_cast<std::size_t>(f.columns) * f.rows != f.heights.size())
    return make_error(ErrorCode::kInvalidArgument, "height field has " + std::to_string(f.heights.size()) + " heights for " +
                                                       std::to_string(f.columns) + " x " + std::to_string(f.rows) + " samples");
  if (!(f.spacing > 0 && f.spacing * Real(std::max(f.columns, f.rows)) < kMaxSize))
    return make_error(ErrorCode::kInvalidArgument, "height field spacing must be > 0 and the grid below 1e6 m");
  for (Real h : f.heights)
    if (!(std::isfinite(h) && std::abs(h) < kMaxSize))
      return make_error(ErrorCode::kInvalidArgument, "height field height not finite (or beyond 1e6 m)");
  return {};
}

SurfaceDistance distance_to(const WorldCollider& c, const Vec3& p) {
  const Vec3 local = c.placement.inverse(Eigen::Isometry) * p;
  SurfaceDistance d;
  switch (c.kind) {
    case WorldColliderKind::kShape:
      d = detail::distance_to_local_shape(c.shape, place_shape(c.shape, Transform::Identity()), local);
      break;
    case WorldColliderKind::kHeightField:
      d = detail::distance_to_height_field(*c.field, local);
      break;
    case WorldColliderKind::kMesh: {
      const ClosestPoint cp = c.mesh->bvh.closest_point(local);
      const Vec3& n = c.mesh->face_normals[cp.triangle];
      const Vec3 away = local - cp.point;
      d.distance = cp.distance;
      d.normal = cp.distance > Real(1e-7) ? Vec3(away / cp.distance) : n;
      if (c.mesh->sides == MeshSides::kOutside && away.dot(n) < 0) {
        d.distance = -cp.distance;
        d.normal = -d.normal;
      }
      break;
    }
  }
  d.normal = c.placement.linear() * d.normal;
  return d;
}

std::size_t WorldColliders::index_of(Id id) const {
  const auto it = std::find_if(m_colliders.begin(), m_colliders.end(), [id](const WorldCollider& c) { return c.id == id; });
  return static_cast<std::size_t>(it - m_colliders.begin());
}

Result<WorldColliders::Id> WorldColliders::insert(WorldCollider collider, const Transform& placement) {
  if (Status s = validate_placement(placement); !s) return s.error();
  if (m_next_id == std::numeric_limits<Id>::max()) return make_error(ErrorCode::kInvalidArgument, "world collider ids used up");
  collider.id = m_next_id++;
  collider.placement = placement;
  collider.local_bounds = local_bounds(collider);
  m_colliders.push_back(std::move(collider));
  return m_colliders.back().id;
}

Result<WorldColliders::Id> WorldColliders::add_shape(const ColliderShape& shape, const Transform& placement) {
  if (shape.type == ShapeType::kConvex)
    return make_error(ErrorCode::kInvalidArgument, "world colliders have no convex hulls: use a world proxy (FCL) for one");
  if (Status s = validate_shape(shape); !s) return s.error();
  WorldCollider c;
  c.kind = WorldColliderKind::kShape;
  c.shape = shape;
  return insert(std::move(c), placement);
}

Result<WorldColliders::Id> WorldColliders::add_mesh(const TriangleMesh& mesh, const Transform& placement, MeshSides sides) {
  if (Status s = validate_mesh(mesh); !s) return make_error(s.error().code, "world collider mesh: " + s.message());
  auto data = std::make_shared<CollisionMesh>();
  data->bvh = TriangleBvh(mesh.positions, mesh.triangles);
  data->sides = sides;
  data->face_normals.reserve(mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    const Vec3 n = (mesh.positions[t.v[1]] - mesh.positions[t.v[0]]).cross(mesh.positions[t.v[2]] - mesh.positions[t.v[0]]);
    const Real len = n.norm();
    data->face_normals.push_back(len > Real(1e-12) ? Vec3(n / len) : Vec3::Zero());
  }
  WorldCollider c;
  c.kind = WorldColliderKind::kMesh;
  c.mesh = std::move(data);
  return insert(std::move(c), placement);
}

Result<WorldColliders::Id> WorldColliders::add_height_field(HeightField field, const Transform& placement) {
  if (Status s = validate_height_field(field); !s) return s.error();
  WorldCollider c;
  c.kind = WorldColliderKind::kHeightField;
  c.field = std::make_shared<const HeightField>(std::move(field));
  return insert(std::move(c), placement);
}

Status WorldColliders::set_placement(Id id, const Transform& placement) {
  const std::size_t i = index_of(id);
  if (i == size()) return make_error(ErrorCode::kInvalidArgument, "no world collider " + std::to_string(id));
  if (Status s = validate_placement(placement); !s) return s;
  m_colliders[i].placement = placement;
  return {};
}

Status WorldColliders::remove(Id id) {
  const std::size_t i = index_of(id);
  if (i == size()) return make_error(ErrorCode::kInvalidArgument, "no world collider " + std::to_string(id));
  m_colliders.erase(m_colliders.begin() + static_cast<std::ptrdiff_t>(i));
  return {};
}

}  // namespace clothsim
