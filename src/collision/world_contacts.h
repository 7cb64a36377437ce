// SPDX-License-Identifier: MIT
//
// The world colliders' stage of a Garment's step (internal): once a frame the scene's
// WorldColliders are placed in the simulation's frame (relative to the pose origin) and paired
// with the particle clusters their bounds reach; each substep, after the proxies' contacts, the
// clusters' particles are kept out of their candidates with the proxies' friction response.
// Nothing runs for a garment without world colliders, or for a collider no cluster can reach.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/garment.h"
#include "clothsim/world_colliders.h"
#include "detail/scalar.h"

namespace clothsim::detail {

// Local-frame geometry, shared with distance_to(WorldCollider) (world_colliders.cpp).
/// Signed distance to a box of half extents `h` centred at the origin (exact, outward normal).
SurfaceDistance distance_to_box(const Vec3& p, const Vec3& h);
/// Distance along the normal of the surface's tangent plane below or above p (negative below);
/// infinite off the grid.
SurfaceDistance distance_to_height_field(const HeightField& field, const Vec3& p);
/// A shape collider in its own frame (`placed` is place_shape(shape, identity)).
SurfaceDistance distance_to_local_shape(const ColliderShape& shape, const PlacedShape& placed, const Vec3& p);

class WorldContacts {
 public:
  /// Once per frame: `world` placed relative to `origin`, and per cluster the colliders within
  /// reach of its particles during dt. Returns false when no cluster can reach any collider (the
  /// substeps then skip the stage).
  bool begin_frame(const WorldColliders& world, const DVec3& origin, const SpringNetwork& net, const SVec3* x,
                   const SVec3* v, Real dt, const GarmentSettings& settings);

  /// One substep: the dynamic particles kept collision.thickness out of their candidates, x_start
  /// giving the side of a two-sided mesh and the path swept through thin shapes. Returns the
  /// contacts resolved.
  std::uint32_t collide(const SpringNetwork& net, SVec3* x, SVec3* v, const SVec3* x_start, Real h,
                        const CollisionSettings& settings, StepStats& stats) const;

 private:
  struct Placed {
    const WorldCollider* collider = nullptr;
    Transform to_local = Transform::Identity();  // simulation frame → the collider's own
    Mat3 to_sim_rotation = Mat3::Identity();
    Vec3 to_sim_translation = Vec3::Zero();
    PlacedShape shape;      // kShape: the shape in its own frame
    Real thin = 0;          // kShape: its thinnest half-size (a longer local path is swept; 0: never)
    Aabb box;               // bounds in the simulation frame
    bool unbounded = false;  // a plane: tested against each cluster's lowest corner instead
  };
  bool contact(const Placed& c, const Vec3& p0, const Vec3& p1, Real thickness, Vec3& target, Vec3& normal) const;

  std::vector<Placed> m_placed;
  std::vector<std::uint32_t> m_candidate_begin, m_candidates;  // per cluster, indices into m_placed
};

}  // namespace clothsim::detail
