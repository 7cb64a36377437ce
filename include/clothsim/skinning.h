// SPDX-License-Identifier: MIT
//
// Linear blend skinning and dual-quaternion skinning of positions and normals.
#pragma once

#include "clothsim/pose.h"
#include "clothsim/skeleton.h"
#include "clothsim/skinned_mesh.h"
#include "clothsim/types.h"

namespace clothsim {

enum class SkinningMethod {
  kLinearBlend,     ///< Blend the joint matrices (fast; volume loss at twisted joints).
  kDualQuaternion,  ///< Blend rigid dual quaternions (no candy-wrapper; ignores joint scale).
};

/// A unit dual quaternion: rotation `real`, translation encoded in `dual`.
struct DualQuat {
  Quat real = Quat::Identity();
  Quat dual = Quat(0, 0, 0, 0);

  static DualQuat from_transform(const Transform& t);
  Vec3 transform_point(const Vec3& p) const;
  Vec3 rotate(const Vec3& v) const;
};

/// skin[j] = world * pose.joints[j] * inverse_bind[j]: bind-time model space → world space.
/// `skin` must have one entry per joint; `pose` must match the skeleton (validate_pose).
void compute_skin_matrices(Span<const Transform> inverse_bind, const Pose& pose, Span<Transform> skin);

/// Skins positions (and normals when both normal spans are non-empty) with the given joint
/// matrices. Output normals are unit length. Output spans must have the input's size.
void skin_linear_blend(Span<const Transform> skin, Span<const SkinWeights> weights, Span<const Vec3> positions,
                       Span<const Vec3> normals, Span<Vec3> out_positions, Span<Vec3> out_normals);

/// Dual-quaternion version; `dq[j]` = DualQuat::from_transform(skin[j]).
void skin_dual_quaternion(Span<const DualQuat> dq, Span<const SkinWeights> weights, Span<const Vec3> positions,
                          Span<const Vec3> normals, Span<Vec3> out_positions, Span<Vec3> out_normals);

/// Skins only the listed vertices: out_positions[i] (and out_normals[i] when both normal spans
/// are non-empty) for every i in `indices`; other entries are left as they are.
void skin_linear_blend_subset(Span<const Transform> skin, Span<const SkinWeights> weights, Span<const Vec3> positions,
                              Span<const Vec3> normals, Span<const std::uint32_t> indices, Span<Vec3> out_positions,
                              Span<Vec3> out_normals);
void skin_dual_quaternion_subset(Span<const DualQuat> dq, Span<const SkinWeights> weights, Span<const Vec3> positions,
                                 Span<const Vec3> normals, Span<const std::uint32_t> indices, Span<Vec3> out_positions,
                                 Span<Vec3> out_normals);

/// Convenience: skin a whole skinned mesh with a pose (allocates its outputs).
void skin_mesh(const SkinnedMesh& skinned, const Skeleton& skeleton, const Pose& pose, SkinningMethod method,
               std::vector<Vec3>& out_positions, std::vector<Vec3>* out_normals = nullptr);

}  // namespace clothsim
