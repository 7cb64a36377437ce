// SPDX-License-Identifier: MIT
//
// The body-surface stage of a Garment's step (internal; body_collider.h). Once a frame the body
// is skinned with the step's joint matrices, a hierarchy built once over its bind-pose
// triangles is refitted to each triangle's box over the frame (where it was at the last frame
// and where it is now), and each dynamic particle collects the triangles its own reach over the
// frame overlaps. Each substep, after the proxies' contacts, a particle is tested against its
// triangles as they are at that instant (the body's motion over the frame taken as linear): put
// back in front of a face it went through, out of the skin when it is behind the nearest
// triangle, and collision.thickness off the surface, with the proxies' friction relative to the
// moving skin. Nothing runs for a garment without a body collider.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "clothsim/body_collider.h"
#include "clothsim/garment.h"
#include "detail/scalar.h"

namespace clothsim::detail {

class BodyContacts {
 public:
  /// Builds the hierarchy over the mesh's bind-pose triangles (null: the stage is off).
  void init(std::shared_ptr<const BodyColliderMesh> mesh);
  const std::shared_ptr<const BodyColliderMesh>& mesh() const { return m_mesh; }
  bool active() const { return m_mesh != nullptr; }

  /// The next frame starts from where the body is then (no sweep): after a reset, a teleport, a
  /// restored state or a moved origin, when where it was last is not where the cloth saw it.
  void forget_motion() { m_have_start = false; }
  /// Moves the body's start of frame with the cloth (inertia scaling's carried world motion).
  void carry_start(const Transform& carry);

  /// Once per frame: the body skinned with `skin` (one matrix per joint, bind → simulation
  /// frame) and each dynamic particle's candidates. False when no particle has any.
  bool begin_frame(Span<const Transform> skin, const SpringNetwork& net, const SVec3* x, const SVec3* v, Real dt,
                   const GarmentSettings& settings);

  /// One substep from fraction a0 to a1 of the frame. Returns the contacts resolved.
  std::uint32_t collide(const SpringNetwork& net, SVec3* x, SVec3* v, const SVec3* x_start, Real a0, Real a1, Real h,
                        const CollisionSettings& settings, StepStats& stats) const;

 private:
  struct Node {
    Aabb box;
    std::uint32_t first = 0;  // leaf: its first slot in m_order; inner node: its left child
    std::uint32_t count = 0;  // leaf: triangle count; 0 for an inner node
    std::uint32_t right = 0;  // inner node: its right child
  };
  void refit(Real margin);

  std::shared_ptr<const BodyColliderMesh> m_mesh;
  std::vector<Vec3> m_start, m_end;  // body vertices at the frame's start and end (simulation frame)
  bool m_have_start = false;
  std::vector<Node> m_nodes;           // depth first: every child after its parent
  std::vector<std::uint32_t> m_order;  // triangles, leaf by leaf
  std::vector<Aabb> m_triangle_box;    // per slot of m_order, over the frame
};

}  // namespace clothsim::detail
