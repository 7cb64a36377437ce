// SPDX-License-Identifier: MIT
//
// Output stage: positions, velocities and smooth normals in the garment's own vertex order.
#include "stages/stages.h"

#include "detail/normals.h"

namespace clothsim::detail {

void write_output(const StageInput& in, IndexRange vertices, Real dt, SimulationState& state) {
  const SpringNetwork& n = in.asset.network;
  const Real inv_dt = dt > 0 ? 1 / dt : Real(0);
  for (std::size_t vtx = vertices.begin; vtx < vertices.end; ++vtx) {
    const std::int32_t p = n.vertex_particle[vtx];
    if (p >= 0) {
      state.positions[vtx] = state.x[static_cast<std::size_t>(p)].cast<Real>();
      state.velocities[vtx] = state.v[static_cast<std::size_t>(p)].cast<Real>();
    } else {
      state.positions[vtx] = state.skinned[vtx];
      state.velocities[vtx] = (state.skinned[vtx] - state.skinned_prev[vtx]) * inv_dt;
    }
  }
}

void face_normals(const StageInput& in, IndexRange triangles, const SimulationState& state, StepScratch& scratch) {
  const std::vector<Triangle>& tris = in.asset.mesh.triangles;
  const std::vector<Vec3>& x = state.positions;
  for (std::size_t t = triangles.begin; t < triangles.end; ++t) {
    const Vec3& a = x[tris[t].v[0]];
    scratch.face_normals[t] = detail::face_normal(a, x[tris[t].v[1]], x[tris[t].v[2]]);
  }
}

void vertex_normals(const StageInput& in, IndexRange vertices, const StepScratch& scratch, SimulationState& state) {
  const std::vector<std::uint32_t>& begin = in.cooked.vertex_face_begin;
  const std::vector<std::uint32_t>& faces = in.cooked.vertex_faces;
  for (std::size_t v = vertices.begin; v < vertices.end; ++v) {
    Vec3 sum = Vec3::Zero();
    for (std::uint32_t k = begin[v]; k < begin[v + 1]; ++k) sum += scratch.face_normals[faces[k]];
    state.normals[v] = detail::unit_normal(sum);
  }
}

}  // namespace clothsim::detail
