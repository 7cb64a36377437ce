// SPDX-License-Identifier: MIT
//
// World colliders that change while stepping: the floor, furniture and terrain a scene adds,
// moves and removes between steps, shared by any number of garments (a crowd on one floor).
// Analytic shapes (closed form, boxes included), triangle meshes (a BVH of our own, closed-form
// triangle queries) and height fields (a regular grid of heights: Debian's FCL 0.7 has none).
// Unlike the proxies of an asset, which are fixed at bind time and sweep with their joints,
// world colliders are where they are at each step: move one by placing it again (a jump, not a
// sweep), and use a world proxy (Garment::set_world_proxy) for something that carries cloth
// along as it moves.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "clothsim/colliders.h"
#include "clothsim/mesh.h"
#include "clothsim/result.h"
#include "clothsim/spatial_index.h"
#include "clothsim/types.h"

namespace clothsim {

/// A regular grid of heights, solid below. In its own frame sample (i, j) is at
/// x = i·spacing, z = j·spacing, y = heights[j·columns + i]; local +y is up.
struct HeightField {
  std::uint32_t columns = 0;  ///< Samples along local x (at least 2).
  std::uint32_t rows = 0;     ///< Samples along local z (at least 2).
  Real spacing = 1;           ///< m between neighbouring samples.
  std::vector<Real> heights;  ///< rows × columns, x fastest.

  /// Bilinear height and its slopes ∂h/∂x, ∂h/∂z at local (x, z); false outside the grid (or
  /// for a field validate_height_field refuses).
  bool sample(Real x, Real z, Real& height, Real& slope_x, Real& slope_z) const;
};

/// Checks sizes, spacing and heights (finite, below 1e6 m).
Status validate_height_field(const HeightField& field);

/// How a triangle mesh collider keeps particles out.
enum class MeshSides : std::uint8_t {
  kTwoSided,  ///< A thin surface (a table top, a sheet): a particle stays on the side it started its substep on.
  /// A closed mesh wound counter-clockwise seen from outside: particles are kept outside (one
  /// found deeper inside than the thickness plus its substep's travel is not seen).
  kOutside,
};

/// A triangle mesh collider in its own frame: the closest-point index and the face normals.
struct CollisionMesh {
  TriangleBvh bvh;
  std::vector<Vec3> face_normals;  ///< Unit, zero for a degenerate triangle.
  MeshSides sides = MeshSides::kTwoSided;
};

enum class WorldColliderKind : std::uint8_t { kShape, kMesh, kHeightField };

/// One collider as a WorldColliders holds it.
struct WorldCollider {
  std::uint32_t id = 0;
  WorldColliderKind kind = WorldColliderKind::kShape;
  ColliderShape shape;                         ///< kShape.
  std::shared_ptr<const CollisionMesh> mesh;   ///< kMesh (shared by copies of the set).
  std::shared_ptr<const HeightField> field;    ///< kHeightField.
  Transform placement = Transform::Identity(); ///< Own frame → world (relative to WorldColliders::origin()), rigid.
  Aabb local_bounds;                           ///< Bounds in its own frame (empty for a plane).
};

/// Signed distance of a point (in the frame of the placements) to the collider, negative inside, and the outward normal at
/// the closest point: shapes and height fields (measured along the local tangent plane's
/// normal) are signed; a two-sided mesh gives the unsigned distance, its normal towards the point.
/// Infinite distance off a height field's grid.
SurfaceDistance distance_to(const WorldCollider& collider, const Vec3& p);

/// The set the scene owns. Add, move and remove between steps, never while a garment that
/// reads it is stepping (reading it from many garments at once is safe). Garments read it
/// through Garment::set_world_colliders; a garment sizes its scratch for the most colliders it
/// has seen, so a step allocates only when the set grows past that.
class WorldColliders {
 public:
  using Id = std::uint32_t;

  /// Placements are relative to `origin` (double): put it near the colliders of a large world,
  /// as Pose::origin is put near a character; each garment sees them from its own pose origin.
  explicit WorldColliders(const DVec3& origin = DVec3::Zero()) : m_origin(origin) {}
  const DVec3& origin() const { return m_origin; }

  /// Spheres, capsules, tapered capsules, cylinders, planes and boxes (convex hulls: a proxy).
  Result<Id> add_shape(const ColliderShape& shape, const Transform& placement);
  /// A triangle mesh in its own frame (indexed once; degenerate triangles are skipped).
  Result<Id> add_mesh(const TriangleMesh& mesh, const Transform& placement, MeshSides sides = MeshSides::kTwoSided);
  Result<Id> add_height_field(HeightField field, const Transform& placement);
  /// Places a collider again: garments see it there at their next step.
  Status set_placement(Id id, const Transform& placement);
  Status remove(Id id);

  bool contains(Id id) const { return index_of(id) < size(); }
  std::size_t size() const { return m_colliders.size(); }
  bool empty() const { return m_colliders.empty(); }
  /// In the order added (removals keep the others' order).
  Span<const WorldCollider> colliders() const { return m_colliders; }

 private:
  std::size_t index_of(Id id) const;  // size() when absent
  Result<Id> insert(WorldCollider collider, const Transform& placement);

  std::vector<WorldCollider> m_colliders;
  DVec3 m_origin;
  Id m_next_id = 1;
};

}  // namespace clothsim
