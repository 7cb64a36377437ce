// SPDX-License-Identifier: MIT
#include "clothsim/spring_network.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "detail/dihedral.h"
#include "detail/edge_faces.h"
#include "detail/grouping.h"

namespace clothsim {

namespace {

// Orders `ids` (in place) by a recursive median split of their positions into leaves of at most
// `leaf` entries, appending each leaf's end offset to `ends`.
void kd_order(std::vector<std::uint32_t>& ids, std::size_t first, std::size_t count, const std::vector<Vec3>& pos,
              std::size_t leaf, std::vector<std::uint32_t>& ends) {
  if (count <= leaf) {
    // Keep the mesh's own order inside a leaf (neighbours in the file are usually neighbours).
    std::sort(ids.begin() + static_cast<std::ptrdiff_t>(first), ids.begin() + static_cast<std::ptrdiff_t>(first + count));
    ends.push_back(static_cast<std::uint32_t>(first + count));
    return;
  }
  Aabb box;
  for (std::size_t i = first; i < first + count; ++i) box.grow(pos[ids[i]]);
  const Vec3 ext = box.extent();
  int axis = 0;
  if (ext.y() > ext.x()) axis = 1;
  if (ext.z() > ext[axis]) axis = 2;
  const std::size_t half = count / 2;
  const auto b = ids.begin() + static_cast<std::ptrdiff_t>(first);
  std::nth_element(b, b + static_cast<std::ptrdiff_t>(half), b + static_cast<std::ptrdiff_t>(count),
                   [&](std::uint32_t x, std::uint32_t y) {
                     return pos[x][axis] != pos[y][axis] ? pos[x][axis] < pos[y][axis] : x < y;
                   });
  kd_order(ids, first, half, pos, leaf, ends);
  kd_order(ids, first + half, count - half, pos, leaf, ends);
}

Real cos_angle_at(const Vec3& apex, const Vec3& p, const Vec3& q) {
  const Vec3 u = p - apex, v = q - apex;
  const Real d = u.norm() * v.norm();
  return d > 0 ? u.dot(v) / d : Real(1);
}

Status validate_network_settings(const SpringNetworkSettings& s, std::size_t nv) {
  const auto positive = [](Real x) { return std::isfinite(x) && x > 0; };
  if (!positive(s.density)) return make_error(ErrorCode::kInvalidArgument, "density must be finite and > 0 (kg/m²)");
  if (!(std::isfinite(s.total_mass) && s.total_mass >= 0))
    return make_error(ErrorCode::kInvalidArgument, "total_mass must be finite and >= 0 (0 = from density)");
  if (!positive(s.structural_stiffness) || !positive(s.shear_stiffness) || !(std::isfinite(s.bend_stiffness) && s.bend_stiffness >= 0) ||
      !(std::isfinite(s.dihedral_stiffness) && s.dihedral_stiffness >= 0))
    return make_error(ErrorCode::kInvalidArgument, "stiffness must be finite and > 0 (bend >= 0), in N/m");
  if (!(std::isfinite(s.tether_slack) && s.tether_slack >= 0))
    return make_error(ErrorCode::kInvalidArgument, "tether_slack must be finite and >= 0");
  if (s.cluster_size < 1) return make_error(ErrorCode::kInvalidArgument, "cluster_size must be >= 1");
  if (s.solver_parts < 1 || s.solver_parts > 64) return make_error(ErrorCode::kInvalidArgument, "solver_parts must be in 1..64");
  if (!s.vertex_mass_scale.empty()) {
    if (s.vertex_mass_scale.size() != nv)
      return make_error(ErrorCode::kInvalidArgument, "vertex_mass_scale needs one entry per garment vertex");
    for (Real m : s.vertex_mass_scale)
      if (!positive(m)) return make_error(ErrorCode::kInvalidArgument, "vertex_mass_scale entries must be finite and > 0");
  }
  if (!s.vertex_stiffness_scale.empty()) {
    if (s.vertex_stiffness_scale.size() != nv)
      return make_error(ErrorCode::kInvalidArgument, "vertex_stiffness_scale needs one entry per garment vertex");
    for (Real k : s.vertex_stiffness_scale)
      if (!positive(k)) return make_error(ErrorCode::kInvalidArgument, "vertex_stiffness_scale entries must be finite and > 0");
  }
  return {};
}

// Particles of the used vertices, dynamic first in spatial clusters, with their masses:
// density × area share, or total_mass spread evenly over the dynamic particles.
void make_particles(Span<const Vec3> positions, const std::vector<std::uint8_t>& used, const std::vector<Real>& area,
                    Span<const std::uint8_t> kinematic, const SpringNetworkSettings& s, SpringNetwork& net) {
  const std::size_t nv = positions.size();
  net.vertex_particle.assign(nv, -1);
  std::vector<std::uint32_t> dynamic_ids, kinematic_ids;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!used[v]) continue;
    (kinematic[v] ? kinematic_ids : dynamic_ids).push_back(static_cast<std::uint32_t>(v));
  }
  net.cluster_begin.push_back(0);
  const std::vector<Vec3> pos(positions.begin(), positions.end());
  if (!dynamic_ids.empty())
    kd_order(dynamic_ids, 0, dynamic_ids.size(), pos, static_cast<std::size_t>(s.cluster_size), net.cluster_begin);
  net.dynamic_count = static_cast<std::uint32_t>(dynamic_ids.size());
  net.solver_parts = static_cast<std::uint32_t>(s.solver_parts);
  net.particle_vertex = dynamic_ids;
  net.particle_vertex.insert(net.particle_vertex.end(), kinematic_ids.begin(), kinematic_ids.end());
  const std::size_t np = net.particle_vertex.size();
  for (std::size_t p = 0; p < np; ++p) net.vertex_particle[net.particle_vertex[p]] = static_cast<std::int32_t>(p);

  net.rest_positions.resize(np);
  net.mass.resize(np);
  net.inv_mass.resize(np);
  const auto scale_of = [&](std::uint32_t v) { return s.vertex_mass_scale.empty() ? Real(1) : s.vertex_mass_scale[v]; };
  for (std::size_t p = 0; p < np; ++p) {
    const std::uint32_t v = net.particle_vertex[p];
    net.rest_positions[p] = positions[v];
    net.mass[p] = s.density * area[v] * scale_of(v);
  }
  if (s.total_mass > 0 && net.dynamic_count > 0) {
    double scale_sum = 0;
    for (std::size_t p = 0; p < net.dynamic_count; ++p) scale_sum += double(scale_of(net.particle_vertex[p]));
    for (std::size_t p = 0; p < net.dynamic_count; ++p)
      net.mass[p] = static_cast<Real>(double(s.total_mass) * double(scale_of(net.particle_vertex[p])) / scale_sum);
  }
  for (std::size_t p = 0; p < np; ++p) net.inv_mass[p] = p < net.dynamic_count ? 1 / net.mass[p] : Real(0);
}

// Tethers: each dynamic particle to its nearest kinematic particle by geodesic distance.
void add_tethers(const std::vector<Edge>& particle_edges, const SpringNetworkSettings& s, SpringNetwork& net) {
  const std::size_t np = net.particle_count();
  if (!s.tethers || net.dynamic_count == 0 || net.dynamic_count == np) return;
  std::vector<std::uint8_t> is_anchor(np, 0);
  for (std::size_t p = net.dynamic_count; p < np; ++p) is_anchor[p] = 1;
  const Geodesics g = geodesic_distances(vertex_adjacency(particle_edges, np), net.rest_positions, is_anchor);
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p)
    if (g.nearest_source[p] >= 0)
      net.tethers.push_back(Tether{p, static_cast<std::uint32_t>(g.nearest_source[p]), (1 + s.tether_slack) * g.distance[p]});
}

}  // namespace

namespace detail {

// Each edge of the triangles once, with its one or two faces (particle indices): half-edges
// grouped by their smaller particle in face order, each short group then sorted by the other
// end (stable, so equal edges stay in face order), and equal neighbours merged. A third face of
// a non-manifold edge is ignored for shear and bending.
std::vector<EdgeFaces> edges_with_faces(const std::vector<Triangle>& tris, std::size_t particles) {
  const auto lo = [&](std::size_t h) { const Triangle& t = tris[h / 3]; return std::min(t.v[h % 3], t.v[(h + 1) % 3]); };
  const detail::Groups by_first = detail::group_by_key(3 * tris.size(), particles, [&](std::size_t h, auto emit) {
    emit(lo(h), static_cast<std::uint32_t>(h));
  });
  std::vector<EdgeFaces> edges;
  edges.reserve(by_first.values.size());
  for (std::uint32_t h : by_first.values) {
    const Triangle& tri = tris[h / 3];
    const std::uint32_t k = h % 3;
    EdgeFaces& e = edges.emplace_back();
    e.a = std::min(tri.v[k], tri.v[(k + 1) % 3]);
    e.b = std::max(tri.v[k], tri.v[(k + 1) % 3]);
    e.opposite[0] = tri.v[(k + 2) % 3];
    e.face[0] = h / 3;
  }
  for (std::size_t p = 0; p < particles; ++p) {
    const auto first = edges.begin() + by_first.begin[p], last = edges.begin() + by_first.begin[p + 1];
    if (last - first <= 16) {  // the usual handful: insertion sort (stable)
      for (auto i = first + 1; i < last; ++i)
        for (auto j = i; j > first && j->b < (j - 1)->b; --j) std::iter_swap(j, j - 1);
    } else {  // a fan's centre
      std::sort(first, last, [](const EdgeFaces& x, const EdgeFaces& y) { return x.b != y.b ? x.b < y.b : x.face[0] < y.face[0]; });
    }
  }
  std::vector<EdgeFaces> merged;
  merged.reserve(edges.size() / 2 + 1);
  for (const EdgeFaces& e : edges) {
    if (!merged.empty() && merged.back().a == e.a && merged.back().b == e.b) {
      if (merged.back().opposite[1] == kNoFace && e.opposite[0] != merged.back().opposite[0]) {
        merged.back().opposite[1] = e.opposite[0];
        merged.back().face[1] = e.face[0];
      }
      continue;
    }
    merged.push_back(e);
  }
  return merged;
}

}  // namespace detail

namespace {

using detail::EdgeFaces;

// A dihedral hinge across edge e, oriented as (x0, x1, the wing of the face that runs x0 → x1).
void add_dihedral(const EdgeFaces& e, const SpringNetworkSettings& s, SpringNetwork& net) {
  const std::vector<Vec3>& x = net.rest_positions;
  std::uint32_t a = e.a, b = e.b;
  const std::uint32_t c = e.opposite[0], d = e.opposite[1];
  const Triangle& f0 = net.triangles[e.face[0]];
  bool forward = false;
  for (int k = 0; k < 3; ++k)
    if (f0.v[k] == a && f0.v[(k + 1) % 3] == b) forward = true;
  if (!forward) std::swap(a, b);
  const detail::DihedralGradient g = detail::dihedral_gradient(x[a].cast<detail::SReal>(), x[b].cast<detail::SReal>(),
                                                              x[c].cast<detail::SReal>(), x[d].cast<detail::SReal>());
  if (!g.valid) return;
  const bool all_kinematic = a >= net.dynamic_count && b >= net.dynamic_count && c >= net.dynamic_count && d >= net.dynamic_count;
  if (!all_kinematic) net.dihedral.push_back(DihedralBend{a, b, c, d, static_cast<Real>(g.angle), s.dihedral_stiffness});
}

// Structural springs on the edges, shear springs on both diagonals of quads, and bending
// (distance springs across the edges that are not diagonals, or dihedral hinges).
void add_edge_springs(const std::vector<EdgeFaces>& edges, const SpringNetworkSettings& s, SpringNetwork& net) {
  net.structural.reserve(edges.size());
  net.shear.reserve(edges.size() / 2);
  net.bend.reserve(edges.size());
  const std::vector<Vec3>& x = net.rest_positions;
  const auto stiffness_of = [&](std::uint32_t a, std::uint32_t b, Real base) {
    if (s.vertex_stiffness_scale.empty()) return base;
    return base * Real(0.5) *
           (s.vertex_stiffness_scale[net.particle_vertex[a]] + s.vertex_stiffness_scale[net.particle_vertex[b]]);
  };
  const auto add = [&](std::vector<Spring>& out, std::uint32_t a, std::uint32_t b, Real base) {
    if (a == b || (a >= net.dynamic_count && b >= net.dynamic_count)) return;
    out.push_back(Spring{std::min(a, b), std::max(a, b), (x[a] - x[b]).norm(), stiffness_of(a, b, base)});
  };
  // A shared edge is a quad diagonal when it is the longest edge of both faces and the corners
  // opposite it are near right angles: then it and the other diagonal are shear springs.
  const auto is_diagonal = [&](const EdgeFaces& e) {
    if (e.opposite[1] == detail::kNoFace) return false;
    const Real l2 = (x[e.a] - x[e.b]).squaredNorm();
    for (int f = 0; f < 2; ++f) {
      const std::uint32_t c = e.opposite[f];
      if ((x[c] - x[e.a]).squaredNorm() >= l2 || (x[c] - x[e.b]).squaredNorm() >= l2) return false;
      if (std::abs(cos_angle_at(x[c], x[e.a], x[e.b])) > Real(0.26)) return false;
    }
    return true;
  };
  for (const EdgeFaces& e : edges) {
    const bool diagonal = is_diagonal(e);
    if (diagonal) {
      add(net.shear, e.a, e.b, s.shear_stiffness);
      add(net.shear, e.opposite[0], e.opposite[1], s.shear_stiffness);
    } else {
      add(net.structural, e.a, e.b, s.structural_stiffness);
    }
    if (e.opposite[1] == detail::kNoFace) continue;
    if (s.bend == BendModel::kDistance && !diagonal && s.bend_stiffness > 0)
      add(net.bend, e.opposite[0], e.opposite[1], s.bend_stiffness);
    else if (s.bend == BendModel::kDihedral && s.dihedral_stiffness > 0)
      add_dihedral(e, s, net);
  }
  const auto by_first = [](const Spring& p, const Spring& q) { return p.a != q.a ? p.a < q.a : p.b < q.b; };
  std::sort(net.structural.begin(), net.structural.end(), by_first);
  std::sort(net.shear.begin(), net.shear.end(), by_first);
  std::sort(net.bend.begin(), net.bend.end(), by_first);
  net.bend.erase(std::unique(net.bend.begin(), net.bend.end(),
                             [](const Spring& p, const Spring& q) { return p.a == q.a && p.b == q.b; }),
                 net.bend.end());
}

}  // namespace

Result<SpringNetwork> build_spring_network(const TriangleMesh& garment, Span<const std::uint8_t> include,
                                           Span<const std::uint8_t> kinematic, const SpringNetworkSettings& s) {
  const std::size_t nv = garment.positions.size();
  if (!include.empty() && include.size() != garment.triangles.size())
    return make_error(ErrorCode::kInvalidArgument, "triangle selection does not match the mesh");
  if (kinematic.size() != nv) return make_error(ErrorCode::kInvalidArgument, "kinematic flags do not match the mesh");
  if (Status st = validate_network_settings(s, nv); !st) return st.error();

  // Selected triangles and their vertices' area shares.
  std::vector<Triangle> tris;
  std::vector<Real> area(nv, 0);
  for (std::size_t t = 0; t < garment.triangles.size(); ++t) {
    if (!include.empty() && !include[t]) continue;
    const Triangle& tri = garment.triangles[t];
    tris.push_back(tri);
    const Real a = Real(0.5) * (garment.positions[tri.v[1]] - garment.positions[tri.v[0]])
                                   .cross(garment.positions[tri.v[2]] - garment.positions[tri.v[0]])
                                   .norm();
    for (std::uint32_t v : tri.v) area[v] += a / 3;
  }
  std::vector<std::uint8_t> used(nv, 0);
  for (const Triangle& tri : tris)
    for (std::uint32_t v : tri.v) used[v] = 1;

  SpringNetwork net;
  make_particles(garment.positions, used, area, kinematic, s, net);
  net.triangles.reserve(tris.size());  // in particle indices
  for (const Triangle& tri : tris)
    net.triangles.push_back(Triangle{{static_cast<std::uint32_t>(net.vertex_particle[tri.v[0]]),
                                      static_cast<std::uint32_t>(net.vertex_particle[tri.v[1]]),
                                      static_cast<std::uint32_t>(net.vertex_particle[tri.v[2]])}});
  const std::vector<EdgeFaces> edges = detail::edges_with_faces(net.triangles, net.particle_count());
  add_edge_springs(edges, s, net);
  std::vector<Edge> particle_edges;
  particle_edges.reserve(edges.size());
  for (const EdgeFaces& e : edges) particle_edges.push_back({e.a, e.b});
  add_tethers(particle_edges, s, net);
  return net;
}

Result<SpringNetwork> build_spring_network_from_edges(Span<const Vec3> positions, Span<const Edge> edges,
                                                      Span<const std::uint8_t> kinematic, const SpringNetworkSettings& s) {
  const std::size_t nv = positions.size();
  if (kinematic.size() != nv) return make_error(ErrorCode::kInvalidArgument, "kinematic flags do not match the vertices");
  if (Status st = validate_network_settings(s, nv); !st) return st.error();
  if (!(s.total_mass > 0)) return make_error(ErrorCode::kInvalidArgument, "strands need springs.total_mass > 0 (kg)");
  std::vector<std::uint8_t> used(nv, 0);
  for (const Edge& e : edges) {
    if (e.a >= nv || e.b >= nv)
      return make_error(ErrorCode::kInvalidArgument, "edge (" + std::to_string(e.a) + ", " + std::to_string(e.b) +
                                                         ") is out of range of " + std::to_string(nv) + " vertices");
    used[e.a] = used[e.b] = 1;
  }
  // A lone vertex without edges is still a particle (a free mass).
  if (edges.empty()) std::fill(used.begin(), used.end(), std::uint8_t{1});
  SpringNetwork net;
  make_particles(positions, used, std::vector<Real>(nv, 0), kinematic, s, net);
  std::vector<Edge> particle_edges;
  for (const Edge& e : edges) {
    const auto a = static_cast<std::uint32_t>(net.vertex_particle[e.a]);
    const auto b = static_cast<std::uint32_t>(net.vertex_particle[e.b]);
    if (a == b || (a >= net.dynamic_count && b >= net.dynamic_count)) continue;
    net.structural.push_back(Spring{std::min(a, b), std::max(a, b), (positions[e.a] - positions[e.b]).norm(),
                                    s.vertex_stiffness_scale.empty()
                                        ? s.structural_stiffness
                                        : s.structural_stiffness * Real(0.5) * (s.vertex_stiffness_scale[e.a] + s.vertex_stiffness_scale[e.b])});
    particle_edges.push_back({a, b});
  }
  add_tethers(particle_edges, s, net);
  return net;
}

Real explicit_stable_step(const SpringNetwork& net, Real stiffness_scale) {
  std::vector<Real> k_sum(net.particle_count(), 0);
  for (const std::vector<Spring>* springs : {&net.structural, &net.shear, &net.bend})
    for (const Spring& sp : *springs) {
      k_sum[sp.a] += sp.stiffness;
      k_sum[sp.b] += sp.stiffness;
    }
  Real omega2 = 0;
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p)
    omega2 = std::max(omega2, 2 * k_sum[p] * stiffness_scale * net.inv_mass[p]);
  return omega2 > 0 ? 2 / std::sqrt(omega2) : std::numeric_limits<Real>::infinity();
}

}  // namespace clothsim
