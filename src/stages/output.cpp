// SPDX-License-Identifier: MIT
//
// Output stage: positions, velocities and smooth normals in the garment's own vertex order.
#include "stages/stages.h"

#include <cmath>
#include <limits>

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
    scratch.face_normals[t] = (x[tris[t].v[1]] - a).cross(x[tris[t].v[2]] - a);  // |n| = 2·area
  }
}

void vertex_normals(const StageInput& in, IndexRange vertices, const StepScratch& scratch, SimulationState& state) {
  const std::vector<std::uint32_t>& begin = in.cooked.vertex_face_begin;
  const std::vector<std::uint32_t>& faces = in.cooked.vertex_faces;
  for (std::size_t v = vertices.begin; v < vertices.end; ++v) {
    Vec3 n = Vec3::Zero();
    for (std::uint32_t k = begin[v]; k < begin[v + 1]; ++k) n += scratch.face_normals[faces[k]];
    const Real len2 = n.squaredNorm();
    if (len2 > Real(1e-30) && len2 <= std::numeric_limits<Real>::max())
      state.normals[v] = n / std::sqrt(len2);
    else if (n.allFinite() && len2 > 0)  // huge geometry: the square overflowed, rescale first
      state.normals[v] = (n / n.cwiseAbs().maxCoeff()).normalized();
    else  // degenerate, or a cross product that overflowed itself: no direction to give
      state.normals[v].setZero();
  }
}

}  // namespace clothsim::detail
