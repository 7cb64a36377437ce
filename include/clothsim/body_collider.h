// SPDX-License-Identifier: MIT
//
// The body's own skinned surface as a collider, beside the proxies or instead of them: where
// capsules are coarse (hands, a belly, the hips under a skirt) the cloth is kept out of the skin
// itself. Made once from the body and shared by every garment dressed on it; each garment skins
// it with the pose of its step (linear blend skinning) and keeps its loose particles
// collision.thickness outside, with the body's motion over the frame swept so that a fast limb
// does not pass through the cloth between two substeps.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "clothsim/body.h"
#include "clothsim/result.h"

namespace clothsim {

/// A body's skin made ready to collide with. Immutable once made.
struct BodyColliderMesh {
  std::vector<Vec3> positions;       ///< Bind pose, the body's model space.
  /// Wound counter-clockwise seen from outside (a skin wound the other way is turned at creation);
  /// zero-area triangles left out.
  std::vector<Triangle> triangles;
  std::vector<SkinWeights> weights;  ///< One per position.
  std::size_t joint_count = 0;       ///< Of the skeleton it is skinned with.
};

/// From the body's skin and skeleton (validate_body's checks). The skin should be closed, as a
/// character's usually is: a particle is inside when it is behind the nearest triangle, and one
/// deeper than the thickness plus 2 mm and its substep's travel is not seen (the sweep keeps
/// particles from getting there).
Result<std::shared_ptr<const BodyColliderMesh>> make_body_collider(const Body& body);

/// Checks a mesh made by hand: one weight set per position, triangles and joints in range,
/// positions finite. Garment::set_body_collider runs it.
Status validate_body_collider(const BodyColliderMesh& mesh);

}  // namespace clothsim
