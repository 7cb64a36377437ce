// SPDX-License-Identifier: MIT
#include "simulation_state.h"

#include "simulation_asset.h"

namespace clothsim::detail {

void allocate(const GarmentAsset& a, const SimulationAsset& cooked, SimulationState& state, StepScratch& scratch) {
  const SpringNetwork& net = a.network;
  const std::size_t nv = a.vertex_count(), np = net.particle_count(), nd = net.dynamic_count;
  // Particles, targets and output are placed by the first step's (or the caller's) reset: sized
  // here, not filled twice. Until then the Garment shows the asset's rest pose.
  state.x.resize(np);
  state.v.resize(np);
  for (std::vector<Vec3>* buf : {&state.skinned, &state.skinned_prev, &state.positions, &state.normals, &state.velocities, &state.skinned_normals})
    buf->resize(nv);
  const std::size_t contacts = a.proxies.empty() ? 0 : nd;  // nothing collides without proxies
  state.contact_normals.assign(contacts, Vec3::Zero());
  state.proxy_world.assign(a.proxies.size(), Transform::Identity());
  state.world_proxies.resize(a.proxies.size());
  for (std::size_t i = 0; i < a.proxies.size(); ++i) state.world_proxies[i] = a.proxies[i].local;

  // Scratch is written before it is read: sized, not filled (its pages are first touched by a step).
  scratch.x_start.resize(np);
  scratch.self_start.resize(np);
  scratch.acceleration.resize(nd);
  scratch.kinematic_end.resize(np - nd);
  scratch.kinematic_velocity.resize(np - nd);
  scratch.skin.assign(a.joint_count + 1, Transform::Identity());
  scratch.dual_quats.assign(a.joint_count + 1, DualQuat{});
  scratch.face_normals.assign(a.mesh.triangles.size() + 1, FaceNormal{});
  scratch.held.depth.assign(contacts, Real(0));
  scratch.held.particles.clear();
  scratch.held.particles.reserve(contacts);
  if (const std::size_t nj = cooked.bind_local.size(); nj > 0) {
    scratch.ease_target.resize(nj);
    scratch.ease_local.resize(nj);
    scratch.ease_pose.joints.resize(nj);
  }
}

}  // namespace clothsim::detail
