// SPDX-License-Identifier: MIT
//
// Skin stage: targets of the tight vertices, control points, max distances and backstops.
#include "stages/stages.h"

namespace clothsim::detail {

void skin_matrices(const StageInput& in, const Pose& pose, StepScratch& scratch) {
  const std::size_t joints = in.asset.joint_count;
  compute_skin_matrices(in.asset.inverse_bind, pose, Span<Transform>(scratch.skin.data(), joints));
  // World-fixed vertices: where the world is seen from the pose's origin (the identity at 0).
  scratch.skin[joints] = Transform::Identity();
  scratch.skin[joints].translation() = (-pose.origin).cast<Real>();
  if (in.settings.skinning == SkinningMethod::kDualQuaternion)
    for (std::size_t j = 0; j < scratch.skin.size(); ++j) scratch.dual_quats[j] = DualQuat::from_transform(scratch.skin[j]);
}

void skin_targets(const StageInput& in, const StepScratch& scratch, IndexRange positions, IndexRange with_normals,
                  SimulationState& state) {
  const GarmentAsset& a = in.asset;
  const Span<const std::uint32_t> plain(in.cooked.skin_every_step.data() + positions.begin, positions.end - positions.begin);
  const Span<const std::uint32_t> normal(in.cooked.normal_every_step.data() + with_normals.begin,
                                         with_normals.end - with_normals.begin);
  if (in.settings.skinning == SkinningMethod::kDualQuaternion) {
    skin_dual_quaternion_subset(scratch.dual_quats, a.skin, a.mesh.positions, {}, plain, state.skinned, {});
    skin_dual_quaternion_subset(scratch.dual_quats, a.skin, a.mesh.positions, a.bind_body_normals, normal, state.skinned,
                                state.skinned_normals);
  } else {
    skin_linear_blend_subset(scratch.skin, a.skin, a.mesh.positions, {}, plain, state.skinned, {});
    skin_linear_blend_subset(scratch.skin, a.skin, a.mesh.positions, a.bind_body_normals, normal, state.skinned,
                             state.skinned_normals);
  }
}

void skin_all_targets(const StageInput& in, const StepScratch& scratch, SimulationState& state) {
  const GarmentAsset& a = in.asset;
  if (in.settings.skinning == SkinningMethod::kDualQuaternion)
    skin_dual_quaternion(scratch.dual_quats, a.skin, a.mesh.positions, a.bind_body_normals, state.skinned, state.skinned_normals);
  else
    skin_linear_blend(scratch.skin, a.skin, a.mesh.positions, a.bind_body_normals, state.skinned, state.skinned_normals);
}

void start_with_target_velocity(const StageInput& in, IndexRange particles, Real dt, SimulationState& state) {
  const SpringNetwork& net = in.asset.network;
  for (std::size_t p = particles.begin; p < particles.end; ++p) {
    const std::uint32_t vtx = net.particle_vertex[p];
    state.v[p] = ((state.skinned[vtx] - state.skinned_prev[vtx]) / dt).cast<SReal>();
  }
}

}  // namespace clothsim::detail
