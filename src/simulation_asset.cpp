// SPDX-License-Identifier: MIT
#include "simulation_asset.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "detail/grouping.h"

namespace clothsim::detail {

namespace {

void block_vertex_faces(const Groups& faces, std::uint32_t zero_face, SimulationAsset& out) {
  constexpr std::size_t kBlock = SimulationAsset::kNormalBlock;
  const std::size_t nv = faces.begin.size() - 1, blocks = (nv + kBlock - 1) / kBlock;
  out.normal_block_begin.assign(blocks + 1, 0);
  for (std::size_t b = 0; b < blocks; ++b) {
    std::uint32_t rows = 0;
    for (std::size_t v = b * kBlock; v < std::min(nv, (b + 1) * kBlock); ++v) rows = std::max(rows, faces.begin[v + 1] - faces.begin[v]);
    out.normal_block_begin[b + 1] = out.normal_block_begin[b] + rows * static_cast<std::uint32_t>(kBlock);
  }
  out.normal_block_faces.assign(out.normal_block_begin[blocks], zero_face);
  for (std::size_t v = 0; v < nv; ++v)
    for (std::uint32_t k = faces.begin[v]; k < faces.begin[v + 1]; ++k)
      out.normal_block_faces[out.normal_block_begin[v / kBlock] + kBlock * (k - faces.begin[v]) + v % kBlock] = faces.values[k];
}

// A spring belongs to the cluster of its first dynamic particle; both kinematic: to none.
void group_edges_by_cluster(const SpringNetwork& net, SimulationAsset& out) {
  const std::size_t nc = net.cluster_begin.empty() ? 0 : net.cluster_begin.size() - 1;
  const std::size_t edge_springs = out.bend_begin;  // structural and shear
  const auto cluster_of = [&](const Spring& sp) -> std::size_t {
    if (net.inv_mass[sp.a] + net.inv_mass[sp.b] <= 0) return nc;
    const std::uint32_t owner = net.inv_mass[sp.a] > 0 ? sp.a : sp.b;
    return static_cast<std::size_t>(std::upper_bound(net.cluster_begin.begin(), net.cluster_begin.end(), owner) -
                                    net.cluster_begin.begin() - 1);
  };
  Groups g = group_by_key(edge_springs, nc, [&](std::size_t s, auto emit) {
    const std::size_t c = cluster_of(out.springs[s]);
    if (c < nc) emit(c, static_cast<std::uint32_t>(s));
  });
  out.cluster_edge_begin = std::move(g.begin);
  out.cluster_edges.reserve(g.values.size());
  for (std::uint32_t s : g.values) out.cluster_edges.push_back(Edge{out.springs[s].a, out.springs[s].b});
}

// Whether the limits stage may project the tethers four at a time (SimulationAsset::tethers_independent).
bool tethers_independent(const SpringNetwork& net) {
  for (std::size_t k = 0; k < net.tethers.size(); ++k)
    if (net.tethers[k].anchor < net.dynamic_count || (k > 0 && net.tethers[k].particle <= net.tethers[k - 1].particle)) return false;
  return true;
}

void skin_subsets(const GarmentAsset& a, SimulationAsset& out) {
  const SpringNetwork& net = a.network;
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p) {
    const std::uint32_t vtx = net.particle_vertex[p];
    if (std::isfinite(a.regions.max_distance[vtx]) || a.regions.backstop[vtx].radius > 0) out.limited.push_back(p);
  }
  // Limited particles (with the body normal where a backstop needs it), then the kinematic
  // ones, then the tight vertices (no particle).
  for (std::uint32_t p : out.limited) {
    const std::uint32_t vtx = net.particle_vertex[p];
    (a.regions.backstop[vtx].radius > 0 ? out.normal_every_step : out.skin_every_step).push_back(vtx);
  }
  for (std::size_t p = net.dynamic_count; p < net.particle_count(); ++p) out.skin_every_step.push_back(net.particle_vertex[p]);
  for (std::uint32_t vtx = 0; vtx < a.vertex_count(); ++vtx)
    if (net.vertex_particle[vtx] < 0) out.skin_every_step.push_back(vtx);
}

// The bind pose's local transforms, unless no joint has a parent or a bind transform (a cloth's
// pin frames), where there is no pose to ease in from.
void cook_bind_local(const GarmentAsset& a, SimulationAsset& out) {
  bool skeleton = false;
  for (std::size_t j = 0; j < a.joint_count; ++j)
    skeleton = skeleton || a.joint_parents[j] >= 0 || !a.inverse_bind[j].matrix().isIdentity(Real(1e-6));
  if (!skeleton) return;
  out.bind_local.resize(a.joint_count);
  for (std::size_t j = 0; j < a.joint_count; ++j) {
    const std::int32_t p = a.joint_parents[j];
    const Transform model = a.inverse_bind[j].inverse();
    out.bind_local[j] = decompose(p < 0 ? model : Transform(a.inverse_bind[static_cast<std::size_t>(p)] * model));
  }
}

}  // namespace

std::shared_ptr<SimulationAsset> cook_simulation_asset(const GarmentAsset& a) {
  auto out = std::make_shared<SimulationAsset>();
  const SpringNetwork& net = a.network;
  out->springs.reserve(net.spring_count());
  out->springs.insert(out->springs.end(), net.structural.begin(), net.structural.end());
  out->shear_begin = static_cast<std::uint32_t>(out->springs.size());
  out->springs.insert(out->springs.end(), net.shear.begin(), net.shear.end());
  out->bend_begin = static_cast<std::uint32_t>(out->springs.size());
  out->springs.insert(out->springs.end(), net.bend.begin(), net.bend.end());
  if (!a.proxies.empty() && net.dynamic_count > 0) group_edges_by_cluster(net, *out);
  out->tethers_independent = tethers_independent(net);
  const std::vector<Triangle>& tris = a.mesh.triangles;
  Groups faces = group_by_key(tris.size(), a.vertex_count(), [&](std::size_t t, auto emit) {
    for (std::uint32_t v : tris[t].v) emit(v, static_cast<std::uint32_t>(t));
  });
  block_vertex_faces(faces, static_cast<std::uint32_t>(tris.size()), *out);
  compute_vertex_normals(a.mesh.positions, tris, out->rest_normals);
  out->rest_velocities.assign(a.vertex_count(), Vec3::Zero());
  skin_subsets(a, *out);
  out->stable_step = explicit_stable_step(net);
  cook_bind_local(a, *out);
  out->vertex_count = a.vertex_count();
  out->triangle_count = tris.size();
  out->particle_count = net.particle_count();
  out->proxy_count = a.proxies.size();
  return out;
}

bool matches(const SimulationAsset& c, const GarmentAsset& a) {
  return c.vertex_count == a.vertex_count() && c.triangle_count == a.mesh.triangles.size() &&
         c.particle_count == a.network.particle_count() && c.proxy_count == a.proxies.size() &&
         c.springs.size() == a.network.spring_count();
}

const XpbdLayout& SimulationAsset::xpbd(const SpringNetwork& net) const {
  return xpbd_part.get([&] {
    XpbdLayout layout = cook_xpbd_layout(net, springs);
    derive_xpbd_part_members(net, tethers_independent, layout);
    return layout;
  });
}

const LdltPattern& SimulationAsset::fast_mass_spring(const SpringNetwork& net) const {
  return fast_mass_spring_part.get([&] { return cook_ldlt_pattern(net, springs, saved_fast_mass_spring_permutation); });
}

}  // namespace clothsim::detail
