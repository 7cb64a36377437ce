// SPDX-License-Identifier: MIT
//
// The start of a substep: where the kinematic particles (control points, pins) must be at its
// end, the positions it starts from, and no held contacts yet.
#include "stages/stages.h"

#include <algorithm>

namespace clothsim::detail {

void prepare_substep(const StageInput& in, IndexRange kinematic, Real alpha, SReal h, const SimulationState& state,
                     StepScratch& scratch) {
  const SpringNetwork& net = in.asset.network;
  const std::size_t nd = net.dynamic_count;
  for (std::size_t q = nd + kinematic.begin; q < nd + kinematic.end; ++q) {
    const std::uint32_t vtx = net.particle_vertex[q];
    const SVec3 end = (state.skinned_prev[vtx] + alpha * (state.skinned[vtx] - state.skinned_prev[vtx])).cast<SReal>();
    scratch.kinematic_velocity[q - nd] = (end - state.x[q]) / h;
    scratch.kinematic_end[q - nd] = end;
  }
  std::copy(state.x.begin(), state.x.end(), scratch.x_start.begin());
  scratch.held.clear();
}

}  // namespace clothsim::detail
