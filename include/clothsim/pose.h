// SPDX-License-Identifier: MIT
//
// Pose: one instant of a character. Joint transforms are in the character's model space; the
// character's placement in the world is kept apart so that root motion (walking, teleports) is
// known separately from the skeleton's own motion. The solver uses that split for inertia
// scaling and teleports.
#pragma once

#include <vector>

#include "clothsim/result.h"
#include "clothsim/skeleton.h"
#include "clothsim/types.h"

namespace clothsim {

struct Pose {
  /// Model-space transform of each joint (joint space → model space), one per joint.
  std::vector<Transform> joints;
  /// Character model space → world space, relative to `origin`.
  Transform world = Transform::Identity();
  /// Where (in double) the frame that `world`, the garment's output positions and its world
  /// colliders are relative to sits in the world. Float has about 1 cm of precision at 10⁵ m and
  /// 1 m at 10⁷ m: a game with a large world keeps this near the character (its root each frame,
  /// say) and `world` small. When it moves between steps the garment shifts its state by the
  /// difference in double; Garment::origin() tells which origin the output is relative to.
  DVec3 origin = DVec3::Zero();
};

/// The skeleton's rest pose (from its local rest transforms), world = identity.
Pose rest_pose(const Skeleton& skeleton);

/// The bind pose: each joint at the inverse of its inverse bind matrix. Skinning with it
/// reproduces the bind-time mesh exactly.
Pose bind_pose(const Skeleton& skeleton);

/// Checks the joint count and that every transform is finite with entries below 1e15.
Status validate_pose(const Pose& pose, std::size_t joint_count);

}  // namespace clothsim
