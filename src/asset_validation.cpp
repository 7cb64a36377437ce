// SPDX-License-Identifier: MIT
//
// validate_asset: everything the per-frame side indexes, checked, so that an asset edited by
// hand or read from a hostile file is refused with a reason instead of reaching a solver.
#include <cmath>
#include <limits>
#include <string>

#include "clothsim/asset.h"

namespace clothsim {

namespace {

Status bad(const std::string& what) { return make_error(ErrorCode::kInvalidArgument, "asset: " + what); }
bool finite_ge0(Real x) { return std::isfinite(x) && x >= 0; }

// Strands (build_strands) have vertices and no triangles.
Status validate_mesh_part(const TriangleMesh& m) {
  if (m.positions.empty() || m.positions.size() >= std::numeric_limits<std::uint32_t>::max()) return bad("no vertices, or too many");
  for (const Vec3& p : m.positions)
    if (!all_finite_below(p, kMaxMeshCoordinate)) return bad("a vertex is not finite or beyond 1e9");
  for (const Triangle& t : m.triangles)
    for (std::uint32_t v : t.v)
      if (v >= m.positions.size()) return bad("a triangle names a vertex out of range");
  if (!m.colors.empty() && m.colors.size() != m.positions.size()) return bad("colours do not match the vertices");
  return {};
}

Status validate_skeleton_part(const GarmentAsset& a) {
  const std::size_t nj = a.joint_count;
  if (nj > 65534) return bad("more than 65534 joints");
  if (a.inverse_bind.size() != nj || a.joint_parents.size() != nj) return bad("joint arrays do not match joint_count");
  for (std::size_t j = 0; j < nj; ++j) {
    if (a.joint_parents[j] < -1 || a.joint_parents[j] >= static_cast<std::int32_t>(j))
      return bad("joint " + std::to_string(j) + " has parent " + std::to_string(a.joint_parents[j]) + " (parents come first)");
    if (!all_finite_below(a.inverse_bind[j].matrix(), kMaxMagnitude)) return bad("joint " + std::to_string(j) + " has a bad inverse bind");
  }
  if (a.skin.size() != a.vertex_count() || a.bind_body_normals.size() != a.vertex_count())
    return bad("skin arrays do not match the mesh");
  for (std::size_t v = 0; v < a.skin.size(); ++v) {
    const SkinWeights& w = a.skin[v];
    for (int k = 0; k < kMaxInfluences; ++k)
      if (w.joints[k] > nj || !finite_ge0(w.weights[k])) return bad("vertex " + std::to_string(v) + " has a bad skin weight");
    if (std::abs(w.sum() - 1) > kWeightSumTolerance) return bad("vertex " + std::to_string(v) + "'s skin weights do not sum to 1");
    if (!a.bind_body_normals[v].allFinite()) return bad("vertex " + std::to_string(v) + " has a non-finite body normal");
  }
  return {};
}

Status validate_regions_part(const GarmentAsset& a) {
  const RegionMap& r = a.regions;
  const std::size_t nv = a.vertex_count();
  for (std::size_t size : {r.vertex_class.size(), r.sleeve_joint.size(), r.body_distance.size(), r.body_point.size(),
                           r.control_distance.size(), r.nearest_control.size(), r.max_distance.size(), r.backstop.size()})
    if (size != nv) return bad("region arrays do not match the mesh");
  if (r.triangle_tight.size() != a.mesh.triangles.size()) return bad("region triangles do not match the mesh");
  for (std::size_t v = 0; v < nv; ++v) {
    if (r.vertex_class[v] > VertexClass::kLoose) return bad("vertex " + std::to_string(v) + " has no region class");
    if (r.sleeve_joint[v] < -1 || r.sleeve_joint[v] >= static_cast<std::int32_t>(a.joint_count) ||
        r.nearest_control[v] < -1 || r.nearest_control[v] >= static_cast<std::int32_t>(nv))
      return bad("vertex " + std::to_string(v) + " names a joint or control point out of range");
    if (!(r.max_distance[v] >= 0) || !finite_ge0(r.backstop[v].radius) || !std::isfinite(r.backstop[v].offset))
      return bad("vertex " + std::to_string(v) + " has a bad max distance or backstop");
  }
  return {};
}

Status validate_particles(const SpringNetwork& n, std::size_t nv) {
  const std::size_t np = n.particle_count();
  if (n.dynamic_count > np) return bad("more dynamic particles than particles");
  if (n.vertex_particle.size() != nv || n.rest_positions.size() != np || n.mass.size() != np || n.inv_mass.size() != np)
    return bad("particle arrays do not match");
  for (std::size_t p = 0; p < np; ++p) {
    const std::uint32_t v = n.particle_vertex[p];
    if (v >= nv || n.vertex_particle[v] != static_cast<std::int32_t>(p)) return bad("particle " + std::to_string(p) + " maps to no vertex of its own");
    if (!all_finite_below(n.rest_positions[p], kMaxMeshCoordinate) || !finite_ge0(n.mass[p]))
      return bad("particle " + std::to_string(p) + " has a bad rest position or mass");
    const bool dynamic = p < n.dynamic_count;
    if (dynamic ? !(std::isfinite(n.inv_mass[p]) && n.inv_mass[p] > 0) : n.inv_mass[p] != 0)
      return bad("particle " + std::to_string(p) + " has a bad inverse mass");
  }
  for (std::size_t v = 0; v < nv; ++v)
    if (n.vertex_particle[v] < -1 || n.vertex_particle[v] >= static_cast<std::int32_t>(np) ||
        (n.vertex_particle[v] >= 0 && n.particle_vertex[static_cast<std::size_t>(n.vertex_particle[v])] != v))
      return bad("vertex " + std::to_string(v) + " maps to a particle not its own");
  if (n.solver_parts < 1 || n.solver_parts > 64) return bad("solver_parts is not in 1..64");
  if (n.cluster_begin.empty() || n.cluster_begin.front() != 0 || n.cluster_begin.back() != n.dynamic_count)
    return bad("particle clusters do not cover the dynamic particles");
  for (std::size_t c = 0; c + 1 < n.cluster_begin.size(); ++c)
    if (n.cluster_begin[c] > n.cluster_begin[c + 1]) return bad("particle clusters are out of order");
  return {};
}

Status validate_constraints(const SpringNetwork& n) {
  const std::size_t np = n.particle_count();
  for (const std::vector<Spring>* kind : {&n.structural, &n.shear, &n.bend})
    for (const Spring& s : *kind)
      if (s.a >= np || s.b >= np || s.a == s.b || (s.a >= n.dynamic_count && s.b >= n.dynamic_count) ||
          !finite_ge0(s.rest_length) || !(std::isfinite(s.stiffness) && s.stiffness > 0))
        return bad("a spring joins particles out of range, two kinematic ones, or has a bad length or stiffness");
  for (const Tether& t : n.tethers)
    if (t.particle >= n.dynamic_count || t.anchor >= np || !finite_ge0(t.max_length)) return bad("a tether is out of range");
  for (const DihedralBend& d : n.dihedral)
    if (d.a >= np || d.b >= np || d.c >= np || d.d >= np || !(std::abs(d.rest_angle) <= Real(3.1416)) || !finite_ge0(d.stiffness))
      return bad("a dihedral hinge is out of range (particles, or a rest angle outside [-pi, pi])");
  for (const Triangle& t : n.triangles)
    for (std::uint32_t p : t.v)
      if (p >= np) return bad("a loose triangle names a particle out of range");
  return {};
}

}  // namespace

Status validate_asset(const GarmentAsset& a) {
  if (Status s = validate_mesh_part(a.mesh); !s) return s;
  if (Status s = validate_skeleton_part(a); !s) return s;
  if (Status s = validate_regions_part(a); !s) return s;
  if (Status s = validate_particles(a.network, a.vertex_count()); !s) return s;
  if (Status s = validate_constraints(a.network); !s) return s;
  for (std::size_t i = 0; i < a.proxies.size(); ++i) {
    const ColliderProxy& p = a.proxies[i];
    if (Status s = validate_shape(p.shape); !s) return bad("proxy " + std::to_string(i) + ": " + s.message());
    if (p.joint < kWorldJoint || p.joint >= static_cast<std::int32_t>(a.joint_count) ||
        !all_finite_below(p.local.matrix(), kMaxMagnitude))
      return bad("proxy " + std::to_string(i) + " has a bad joint or placement");
  }
  return {};
}

}  // namespace clothsim
