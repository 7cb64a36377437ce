// SPDX-License-Identifier: MIT
//
// Skeleton: joint names, parents, inverse bind matrices and the rest pose.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "clothsim/result.h"
#include "clothsim/types.h"

namespace clothsim {

/// The joint index that means "the world": pins and proxies fixed in the world, not to a joint.
constexpr std::int32_t kWorldJoint = -1;

/// Local joint transform as translation, rotation, scale (the form animation keys take).
struct JointTransform {
  Vec3 translation = Vec3::Zero();
  Quat rotation = Quat::Identity();
  Vec3 scale = Vec3::Ones();

  Transform to_transform() const {
    Transform t = Transform::Identity();
    t.translate(translation);
    t.rotate(rotation);
    t.scale(scale);
    return t;
  }
};

/// The rotation of a rigid or scaled transform: each column's length divided out.
Quat rotation_of(const Transform& t);
/// A transform as translation, rotation and per-axis scale (the column lengths); a mirror
/// becomes a negative x scale. Exact for rigid and axis-scaled transforms.
JointTransform decompose(const Transform& t);

/// A joint hierarchy. Joints are stored parents-first: parents[j] < j, or -1 for a root.
struct Skeleton {
  std::vector<std::string> names;
  std::vector<std::int32_t> parents;
  /// Model space (bind pose) → joint space, one per joint.
  std::vector<Transform> inverse_bind;
  /// Rest pose as local (parent-relative) transforms, one per joint.
  std::vector<JointTransform> rest_local;

  std::size_t joint_count() const { return names.size(); }
  /// Index of the joint with this name, or -1.
  std::int32_t find(std::string_view name) const;
  /// Appends a joint and returns its index. `parent` must be < the new index or -1.
  std::int32_t add_joint(std::string name, std::int32_t parent, const JointTransform& rest_local,
                         const Transform& inverse_bind);
};

/// Checks sizes, parent order, finite transforms and invertible bind matrices.
Status validate_skeleton(const Skeleton& skeleton);

/// Model-space joint transforms from local ones (parents first). `model` must have one entry per joint.
void local_to_model(const Skeleton& skeleton, Span<const JointTransform> local, Span<Transform> model);
/// The same over a bare hierarchy (parents[j] < j, or -1 for a root), e.g. an asset's joint_parents.
void local_to_model(Span<const std::int32_t> parents, Span<const JointTransform> local, Span<Transform> model);
/// Local (parent-relative) transforms of model-space ones: the inverse of local_to_model.
void model_to_local(Span<const std::int32_t> parents, Span<const Transform> model, Span<JointTransform> local);

/// Sets each joint's inverse bind matrix to the inverse of its rest-pose model transform.
void bind_at_rest_pose(Skeleton& skeleton);

}  // namespace clothsim
