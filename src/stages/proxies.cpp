// SPDX-License-Identifier: MIT
//
// Proxies stage: proxies follow their joints (world proxies stay where the caller put them), and
// inertia scaling carries a share of the character's world motion without simulating it. The
// broadphase that follows is the collision stage's (collision/collision_stage.cpp).
#include "stages/stages.h"

namespace clothsim::detail {

void place_proxies(const StageInput& in, const Pose& pose, SimulationState& state) {
  const std::vector<ColliderProxy>& proxies = in.asset.proxies;
  for (std::size_t i = 0; i < proxies.size(); ++i)
    state.proxy_world[i] = proxies[i].joint < 0 ? state.world_proxies[i]
                                                : pose.world * pose.joints[static_cast<std::size_t>(proxies[i].joint)] * proxies[i].local;
}

void carry_world_motion(const StageInput& in, const Transform& carry, SimulationState& state) {
  const GarmentAsset& a = in.asset;
  const SpringNetwork& net = a.network;
  const Eigen::Transform<SReal, 3, Eigen::Affine> carry_sim = carry.cast<SReal>();
  const auto world_slot = static_cast<std::uint16_t>(a.joint_count);  // pinned in the world: stays
  for (std::size_t p = 0; p < net.particle_count(); ++p) {
    if (p >= net.dynamic_count && a.skin[net.particle_vertex[p]].joints[0] == world_slot) continue;
    state.x[p] = carry_sim * state.x[p];
    state.v[p] = carry_sim.linear() * state.v[p];
  }
  for (std::size_t v = 0; v < state.skinned_prev.size(); ++v)
    if (a.skin[v].joints[0] != world_slot) state.skinned_prev[v] = carry * state.skinned_prev[v];
}

}  // namespace clothsim::detail
