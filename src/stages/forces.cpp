// SPDX-License-Identifier: MIT
//
// Forces stage: gravity and the wind's drag and lift per loose triangle, as accelerations. Runs
// only when the wind blows; without wind the integrators read gravity directly.
#include "stages/stages.h"

namespace clothsim::detail {

void external_accelerations(const StageInput& in, const WindField& wind, Real t, IndexRange particles,
                            IndexRange triangles, const SimulationState& state, StepScratch& scratch) {
  const SpringNetwork& net = in.asset.network;
  const SVec3 g = in.settings.gravity.cast<SReal>();
  for (std::size_t p = particles.begin; p < particles.end; ++p) scratch.acceleration[p] = g;
  for (std::size_t k = triangles.begin; k < triangles.end; ++k) {
    const Triangle& tri = net.triangles[k];
    const Vec3 a = state.x[tri.v[0]].cast<Real>(), b = state.x[tri.v[1]].cast<Real>(), c = state.x[tri.v[2]].cast<Real>();
    const Vec3 centre = (a + b + c) / 3;
    const Vec3 tri_velocity = ((state.v[tri.v[0]] + state.v[tri.v[1]] + state.v[tri.v[2]]) / 3).cast<Real>();
    const SVec3 f =
        (triangle_aerodynamic_force(wind.settings(), wind.at(centre, t) - tri_velocity, (b - a).cross(c - a)) / 3).cast<SReal>();
    for (std::uint32_t q : tri.v)
      if (q < net.dynamic_count) scratch.acceleration[q] += SReal(net.inv_mass[q]) * f;
  }
}

}  // namespace clothsim::detail
