// SPDX-License-Identifier: MIT
#include "collision/self_collision.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "detail/closest_point.h"
#include "detail/median_split_tree.h"

namespace clothsim::detail {

// A triangle at the substep's start (t0) and now (t1), with unit normals (n0 = n1 when the
// start is degenerate); `valid` is false for a zero-area triangle now.
struct SelfCollision::Face {
  SVec3 t0[3], t1[3], n0, n1;
  bool valid = false;
  Face(const Triangle& t, const SVec3* x, const SVec3* x_start) {
    for (int k = 0; k < 3; ++k) {
      t0[k] = x_start[t.v[k]];
      t1[k] = x[t.v[k]];
    }
    n1 = (t1[1] - t1[0]).cross(t1[2] - t1[0]);
    n0 = (t0[1] - t0[0]).cross(t0[2] - t0[0]);
    const SReal l1 = n1.norm(), l0 = n0.norm();
    valid = l1 > SReal(1e-20);
    if (!valid) return;
    n1 /= l1;
    n0 = l0 > SReal(1e-20) ? SVec3(n0 / l0) : n1;
  }
};

namespace {

constexpr std::uint32_t kLeafSize = 4;
// A patch whose normals all lie within 60° of one axis is a height field over the plane across
// it, which cannot come within the thickness of itself (Volino and Magnenat-Thalmann 1994;
// their contour test is left out, as Provot's normal cones do, and a patch must be one piece of
// the mesh): a particle skips the patch it lies in. Stricter than their 90° so that a steep
// fold inside one patch still counts. Cones are kept as the cosine of their half-angle.
constexpr SReal kFlatCos = SReal(0.5);

// The cosine of the half-angle of the cone around `axis` (an unnormalised sum, normalised here)
// that holds `count` unit normals; -1 when they do not fit in one.
SReal cone_cos(SVec3& axis, const SVec3* normals, std::uint32_t count) {
  const SReal length = axis.norm();
  if (!(length > SReal(1e-12))) return -1;
  axis /= length;
  SReal lowest = 1;
  for (std::uint32_t k = 0; k < count; ++k) lowest = std::min(lowest, normals[k].isZero() ? SReal(-1) : axis.dot(normals[k]));
  return lowest;
}

// Whether a cone (cosine `cone` of its half-angle) around an axis at cosine `c` from `axis`
// lies within kFlatCos of `axis`: angle + half-angle < 60°, i.e. c·cone − sin·sin > 1/2, squared
// so that no square root is taken (both sides are then non-negative).
bool within_flat(SReal c, SReal cone) {
  const SReal lhs = c * cone - kFlatCos;
  return cone > kFlatCos && lhs > 0 && lhs * lhs > (1 - c * c) * (1 - cone * cone);
}

// cos(angle(axis, child axis) + child half-angle), or -1 past a half-turn.
SReal widened_cos(const SVec3& axis, const SVec3& child_axis, SReal child_cos) {
  const SReal c = std::clamp(axis.dot(child_axis), SReal(-1), SReal(1));
  if (child_cos <= -1 || c < -child_cos) return -1;
  return c * child_cos - std::sqrt(1 - c * c) * std::sqrt(std::max(SReal(0), 1 - child_cos * child_cos));
}
// Candidate pairs held before they are resolved; more in one substep are resolved in batches.
constexpr std::size_t kPairsPerParticle = 16;
// Edges shorter than 1e-10 m are points, and two within about 1e-6 rad of parallel (on 1 cm
// edges) are parallel: closest_points_on_segments' threshold, in m⁴.
constexpr SReal kSegmentEps = SReal(1e-20);
constexpr int kMaxDepth = 64;

}  // namespace

void SelfCollision::init(const SpringNetwork& net, const SelfCollisionSettings& settings) {
  const std::size_t n = net.triangles.size();
  m_order.resize(n);
  m_triangle_box.resize(n);
  m_triangle_normal.resize(n);
  m_slot_begin.assign(n + 1, 0);
  m_path.resize(net.particle_count());
  m_pairs.resize(kPairsPerParticle * std::size_t(net.dynamic_count) + 64);
  m_sorted_pairs.resize(m_pairs.size());
  m_exclusion = exclusion_of(settings);
  m_initialized = true;
  build_tree(net);
  mark_pieces(net);
  build_exclusions(net);
  // The edge pairs' store only for the edge test: without it, it costs nothing.
  m_edge_pairs.assign(settings.edges ? kPairsPerParticle * m_edges.size() + 64 : 0, EdgePair{});
}

// Top-down median splits of the rest triangles' centres along their box's longest axis.
void SelfCollision::build_tree(const SpringNetwork& net) {
  const std::size_t n = net.triangles.size();
  std::vector<Vec3> centre(n);
  for (std::size_t t = 0; t < n; ++t) {
    const Triangle& tri = net.triangles[t];
    centre[t] = (net.rest_positions[tri.v[0]] + net.rest_positions[tri.v[1]] + net.rest_positions[tri.v[2]]) / 3;
  }
  build_median_split_tree(centre, kLeafSize, m_order, m_nodes, [](Node& node, std::uint32_t first, std::uint32_t count) {
    node.slot_begin = first;
    node.slot_end = first + count;
  });
}

// Per dynamic particle, the slots of the triangles it is never tested against: those around it
// and around its neighbours (two rings: cloth bends there, it does not collide), and those
// within the rest exclusion of it in the rest shape (cloth authored touching itself, or a mesh
// finer than the thickness). Listing them once keeps the common pair, a particle and the cloth
// around it, out of every substep.
void SelfCollision::build_exclusions(const SpringNetwork& net) {
  const std::uint32_t n = net.dynamic_count;
  const std::size_t particles = net.particle_count();
  std::vector<std::uint32_t> slot(m_order.size());
  for (std::size_t k = 0; k < m_order.size(); ++k) slot[m_order[k]] = static_cast<std::uint32_t>(k);
  std::vector<std::vector<std::uint32_t>> around(particles);  // slots of the triangles at each particle
  for (std::size_t t = 0; t < net.triangles.size(); ++t)
    for (std::uint32_t c : net.triangles[t].v) around[c].push_back(slot[t]);
  // The rest shape's tree, every box grown by the exclusion distance.
  std::vector<SVec3> rest(particles);
  for (std::size_t p = 0; p < particles; ++p) rest[p] = net.rest_positions[p].cast<SReal>();
  if (!m_nodes.empty()) refit(net, rest.data(), rest.data(), m_exclusion);
  m_excluded_begin.assign(n + 1, 0);
  m_excluded.clear();
  assign_owners(net, around);
  std::vector<std::uint32_t> list, stack;
  for (std::uint32_t p = 0; p < n; ++p) {
    list.clear();
    for (std::uint32_t k : around[p])
      for (std::uint32_t c : net.triangles[m_order[k]].v) list.insert(list.end(), around[c].begin(), around[c].end());
    const Box at{rest[p], rest[p]};
    stack.assign(1, 0);
    while (!stack.empty() && !m_nodes.empty()) {
      const Node& node = m_nodes[stack.back()];
      stack.pop_back();
      if (!node.box.overlaps(at)) continue;
      if (node.count == 0) {
        stack.push_back(node.right);
        stack.push_back(node.first);
        continue;
      }
      for (std::uint32_t k = node.first; k < node.first + node.count; ++k) {
        const Triangle& t = net.triangles[m_order[k]];
        SVec3 bary;
        const SVec3 q = closest_point_on_triangle(rest[p], rest[t.v[0]], rest[t.v[1]], rest[t.v[2]], bary);
        if ((rest[p] - q).squaredNorm() < m_exclusion * m_exclusion) list.push_back(k);
      }
    }
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    m_excluded.insert(m_excluded.end(), list.begin(), list.end());
    m_excluded_begin[p + 1] = static_cast<std::uint32_t>(m_excluded.size());
  }
}

// Each dynamic particle is owned by the leaf that holds its first triangle (the pair walk
// tests a leaf's particles against the triangles of the leaves near it), and each leaf lists
// the leaves that share a corner with it (whether two nodes are connected), leaves ranked in
// slot order so that a node's leaves are one run of ranks.
void SelfCollision::assign_owners(const SpringNetwork& net, const std::vector<std::vector<std::uint32_t>>& around) {
  std::vector<std::uint32_t> leaf_of(m_order.size(), 0);
  for (std::size_t i = 0; i < m_nodes.size(); ++i)
    for (std::uint32_t k = m_nodes[i].first; m_nodes[i].count > 0 && k < m_nodes[i].first + m_nodes[i].count; ++k)
      leaf_of[k] = static_cast<std::uint32_t>(i);
  std::vector<std::uint32_t> owners(m_nodes.size() + 1, 0);
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p)
    if (!around[p].empty()) ++owners[leaf_of[around[p][0]] + 1];
  for (std::size_t i = 1; i < owners.size(); ++i) owners[i] += owners[i - 1];
  m_owned.assign(owners.back(), 0);
  assign_edges(net, leaf_of);
  for (std::size_t i = 0; i < m_nodes.size(); ++i) {
    m_nodes[i].owned_begin = owners[i];
    m_nodes[i].owned_end = owners[i];
  }
  for (std::uint32_t p = 0; p < net.dynamic_count; ++p)
    if (!around[p].empty()) m_owned[m_nodes[leaf_of[around[p][0]]].owned_end++] = p;
  std::vector<std::uint32_t> rank_of_slot(m_order.size(), 0);
  std::uint32_t leaves = 0;
  std::vector<std::uint32_t> by_slot;
  for (std::size_t i = 0; i < m_nodes.size(); ++i)
    if (m_nodes[i].count > 0) by_slot.push_back(static_cast<std::uint32_t>(i));
  std::sort(by_slot.begin(), by_slot.end(), [&](std::uint32_t l, std::uint32_t r) { return m_nodes[l].first < m_nodes[r].first; });
  for (std::uint32_t i : by_slot) {
    for (std::uint32_t k = m_nodes[i].first; k < m_nodes[i].first + m_nodes[i].count; ++k) rank_of_slot[k] = leaves;
    ++leaves;
  }
  for (Node& node : m_nodes) {
    node.leaf_begin = rank_of_slot[node.slot_begin];
    node.leaf_end = rank_of_slot[node.slot_end - 1] + 1;
  }
  m_touching_begin.assign(leaves + 1, 0);
  m_touching.clear();
  std::vector<std::uint32_t> list;
  for (std::uint32_t r = 0; r < leaves; ++r) {
    const Node& leaf = m_nodes[by_slot[r]];
    list.clear();
    for (std::uint32_t k = leaf.first; k < leaf.first + leaf.count; ++k)
      for (std::uint32_t c : net.triangles[m_order[k]].v)
        for (std::uint32_t j : around[c]) list.push_back(rank_of_slot[j]);
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    m_touching.insert(m_touching.end(), list.begin(), list.end());
    m_touching_begin[r + 1] = static_cast<std::uint32_t>(m_touching.size());
  }
}

// Each edge of the triangles is owned by the leaf of the first slot that has it.
void SelfCollision::assign_edges(const SpringNetwork& net, const std::vector<std::uint32_t>& leaf_of) {
  struct Owned {
    std::uint32_t a, b, slot;
  };
  std::vector<Owned> all;
  all.reserve(3 * m_order.size());
  for (std::uint32_t k = 0; k < m_order.size(); ++k) {
    const Triangle& t = net.triangles[m_order[k]];
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = t.v[c], b = t.v[(c + 1) % 3];
      all.push_back({std::min(a, b), std::max(a, b), k});
    }
  }
  std::sort(all.begin(), all.end(), [](const Owned& l, const Owned& r) {
    return l.a != r.a ? l.a < r.a : l.b != r.b ? l.b < r.b : l.slot < r.slot;
  });
  all.erase(std::unique(all.begin(), all.end(), [](const Owned& l, const Owned& r) { return l.a == r.a && l.b == r.b; }), all.end());
  std::stable_sort(all.begin(), all.end(), [&](const Owned& l, const Owned& r) { return leaf_of[l.slot] < leaf_of[r.slot]; });
  m_edges.resize(all.size());
  m_edge_box.resize(all.size());
  for (Node& node : m_nodes) node.edges_begin = node.edges_end = 0;
  for (std::uint32_t i = 0; i < all.size(); ++i) {
    m_edges[i] = Edge{{all[i].a, all[i].b}};
    Node& leaf = m_nodes[leaf_of[all[i].slot]];
    if (leaf.edges_end == 0) leaf.edges_begin = i;
    leaf.edges_end = i + 1;
  }
}

bool SelfCollision::Edge::rest_close(const Edge& o, const SpringNetwork& net, SReal distance) const {
  const SVec3 p0 = net.rest_positions[v[0]].cast<SReal>(), p1 = net.rest_positions[v[1]].cast<SReal>();
  const SVec3 q0 = net.rest_positions[o.v[0]].cast<SReal>(), q1 = net.rest_positions[o.v[1]].cast<SReal>();
  SReal s = 0, t = 0;
  closest_points_on_segments(p0, p1, q0, q1, kSegmentEps, s, t);
  return (lerp(p0, p1, s) - lerp(q0, q1, t)).squaredNorm() < distance * distance;
}

// A node is one piece when its children are and share a corner (leaves: when their
// triangles chain together). Two separate sheets lying flat on each other share a normal
// cone; only a connected patch may skip itself.
void SelfCollision::mark_pieces(const SpringNetwork& net) {
  std::vector<std::uint32_t> seen(net.particle_count(), std::numeric_limits<std::uint32_t>::max());
  const auto touches = [&](std::uint32_t mark, std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t k = begin; k < end; ++k)
      for (std::uint32_t c : net.triangles[m_order[k]].v)
        if (seen[c] == mark) return true;
    return false;
  };
  const auto mark = [&](std::uint32_t id, std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t k = begin; k < end; ++k)
      for (std::uint32_t c : net.triangles[m_order[k]].v) seen[c] = id;
  };
  for (std::size_t i = m_nodes.size(); i-- > 0;) {
    Node& node = m_nodes[i];
    const auto id = static_cast<std::uint32_t>(i);
    if (node.count > 0) {  // each triangle after the first must touch the ones before it
      node.one_piece = true;
      mark(id, node.first, node.first + 1);
      for (std::uint32_t k = node.first + 1; k < node.first + node.count; ++k) {
        node.one_piece = node.one_piece && touches(id, k, k + 1);
        mark(id, k, k + 1);
      }
      continue;
    }
    const Node& l = m_nodes[node.first];
    const Node& r = m_nodes[node.right];
    mark(id, l.slot_begin, l.slot_end);
    node.one_piece = l.one_piece && r.one_piece && touches(id, r.slot_begin, r.slot_end);
  }
}

// Each particle's path (its box between the substep's start and now), each triangle's box over
// its corners' paths grown by `margin`; the nodes' boxes from their children's, children first
// (they come after their parent).
void SelfCollision::refit(const SpringNetwork& net, const SVec3* x, const SVec3* x_start, SReal margin) {
  for (std::size_t p = 0; p < m_path.size(); ++p) m_path[p] = Box{x[p].cwiseMin(x_start[p]), x[p].cwiseMax(x_start[p])};
  for (std::size_t k = 0; k < m_order.size(); ++k) {
    const Triangle& t = net.triangles[m_order[k]];
    const Box& a = m_path[t.v[0]];
    const Box& b = m_path[t.v[1]];
    const Box& c = m_path[t.v[2]];
    m_triangle_box[k] = Box{a.lo.cwiseMin(b.lo).cwiseMin(c.lo).array() - margin, a.hi.cwiseMax(b.hi).cwiseMax(c.hi).array() + margin};
    const SVec3 normal = (x[t.v[1]] - x[t.v[0]]).cross(x[t.v[2]] - x[t.v[0]]);
    const SReal length = normal.norm();
    m_triangle_normal[k] = length > SReal(1e-20) ? SVec3(normal * (1 / length)) : SVec3::Zero();
  }
  for (std::size_t i = m_nodes.size(); i-- > 0;) {
    Node& node = m_nodes[i];
    if (node.count > 0) {
      node.box = m_triangle_box[node.first];
      node.axis = SVec3::Zero();
      for (std::uint32_t k = node.first; k < node.first + node.count; ++k) {
        node.box.lo = node.box.lo.cwiseMin(m_triangle_box[k].lo);
        node.box.hi = node.box.hi.cwiseMax(m_triangle_box[k].hi);
        node.axis += m_triangle_normal[k];
      }
      node.cone_cos = cone_cos(node.axis, m_triangle_normal.data() + node.first, node.count);
    } else {
      const Node& l = m_nodes[node.first];
      const Node& r = m_nodes[node.right];
      node.box = Box{l.box.lo.cwiseMin(r.box.lo), l.box.hi.cwiseMax(r.box.hi)};
      node.cone_cos = -1;
      // Cones only ever decide flatness: a node over a child that is not flat is not flat.
      if (l.cone_cos <= kFlatCos || r.cone_cos <= kFlatCos) continue;
      node.axis = l.axis + r.axis;
      const SReal length = node.axis.norm();
      if (length > SReal(1e-12)) {
        node.axis /= length;
        node.cone_cos = std::min(widened_cos(node.axis, l.axis, l.cone_cos), widened_cos(node.axis, r.axis, r.cone_cos));
      }
    }
  }
}

// Whether the union of two nodes' triangles has its normals within the flat cone around one
// axis: each node's own, or the bisector of the two.
bool SelfCollision::flat_union(const Node& a, const Node& b) {
  if (a.cone_cos <= kFlatCos || b.cone_cos <= kFlatCos) return false;
  const SReal c = a.axis.dot(b.axis);
  if (within_flat(c, b.cone_cos) || within_flat(c, a.cone_cos)) return true;  // around one node's axis
  // Around the bisector of the two axes, at cos(half their angle) from each.
  const SReal half = std::sqrt(std::max(SReal(0), (1 + c) / 2));
  return within_flat(half, a.cone_cos) && within_flat(half, b.cone_cos);
}

// Whether a triangle of one node shares a corner with a triangle of the other: the smaller
// node's leaves looked up in the sorted lists of the leaves they touch.
bool SelfCollision::connected(const Node& a, const Node& b) const {
  const bool a_smaller = a.leaf_end - a.leaf_begin <= b.leaf_end - b.leaf_begin;
  const Node& small = a_smaller ? a : b;
  const Node& large = a_smaller ? b : a;
  for (std::uint32_t r = small.leaf_begin; r < small.leaf_end; ++r) {
    const auto begin = m_touching.begin() + m_touching_begin[r], end = m_touching.begin() + m_touching_begin[r + 1];
    const auto at = std::lower_bound(begin, end, large.leaf_begin);
    if (at != end && *at < large.leaf_end) return true;
  }
  return false;
}

bool SelfCollision::excluded(std::uint32_t p, std::uint32_t slot) const {
  return std::binary_search(m_excluded.begin() + m_excluded_begin[p], m_excluded.begin() + m_excluded_begin[p + 1], slot);
}

std::uint32_t SelfCollision::collide(const SpringNetwork& net, SVec3* x, SVec3* v, const SVec3* x_start, SReal h,
                                     const SelfCollisionSettings& settings) {
  const std::uint32_t n = net.dynamic_count;
  if (n == 0 || m_nodes.empty()) return 0;
  const SReal thickness = settings.thickness;
  refit(net, x, x_start, thickness);
  // Every owned particle's path this substep and every owned edge's swept box (grown by half the
  // thickness: two edges within it overlap), and per node the box of each.
  const bool edges = settings.edges;
  const SReal half = thickness / 2;
  const Box empty{SVec3::Constant(std::numeric_limits<SReal>::infinity()), SVec3::Constant(-std::numeric_limits<SReal>::infinity())};
  for (std::size_t i = m_nodes.size(); i-- > 0;) {
    Node& node = m_nodes[i];
    if (node.count == 0) {
      const Node& l = m_nodes[node.first];
      const Node& r = m_nodes[node.right];
      node.owned_box = Box{l.owned_box.lo.cwiseMin(r.owned_box.lo), l.owned_box.hi.cwiseMax(r.owned_box.hi)};
      node.edge_box = Box{l.edge_box.lo.cwiseMin(r.edge_box.lo), l.edge_box.hi.cwiseMax(r.edge_box.hi)};
      continue;
    }
    node.owned_box = empty;
    for (std::uint32_t k = node.owned_begin; k < node.owned_end; ++k) {
      const Box& path = m_path[m_owned[k]];
      node.owned_box.lo = node.owned_box.lo.cwiseMin(path.lo);
      node.owned_box.hi = node.owned_box.hi.cwiseMax(path.hi);
    }
    node.edge_box = empty;
    for (std::uint32_t k = node.edges_begin; edges && k < node.edges_end; ++k) {
      const Box& a = m_path[m_edges[k].v[0]];
      const Box& b = m_path[m_edges[k].v[1]];
      Box& box = m_edge_box[k];
      box.lo = a.lo.cwiseMin(b.lo).array() - half;
      box.hi = a.hi.cwiseMax(b.hi).array() + half;
      node.edge_box.lo = node.edge_box.lo.cwiseMin(box.lo);
      node.edge_box.hi = node.edge_box.hi.cwiseMax(box.hi);
    }
  }
  const SReal inv_h = 1 / h;
  std::uint32_t contacts = 0;
  std::size_t pairs = 0;
  std::size_t edge_pairs = 0;
  const auto flush = [&] {
    contacts += resolve_pairs(net, pairs, x, v, x_start, inv_h, thickness, SReal(settings.friction));
    for (std::size_t i = 0; i < edge_pairs; ++i)
      if (resolve_edges(net, m_edges[m_edge_pairs[i].e], m_edges[m_edge_pairs[i].f], x, v, x_start, inv_h, thickness)) ++contacts;
    pairs = edge_pairs = 0;
  };
  // One leaf's owned edges against another's (or, a == b, against its own later ones): those
  // whose swept boxes overlap, that share no corner and that were not within the rest
  // exclusion of each other in the rest shape.
  const auto test_edges = [&](const Node& a, const Node& b) {
    if (!edges || !a.edge_box.overlaps(b.edge_box)) return;
    for (std::uint32_t i = a.edges_begin; i < a.edges_end; ++i) {
      if (!m_edge_box[i].overlaps(b.edge_box)) continue;
      for (std::uint32_t j = &a == &b ? i + 1 : b.edges_begin; j < b.edges_end; ++j) {
        if (!m_edge_box[i].overlaps(m_edge_box[j]) || m_edges[i].shares_corner(m_edges[j]) || m_edges[i].rest_close(m_edges[j], net, m_exclusion))
          continue;
        if (edge_pairs == m_edge_pairs.size()) flush();
        m_edge_pairs[edge_pairs++] = EdgePair{i, j};
      }
    }
  };
  // The particles a leaf owns (those whose home triangle it holds) against another leaf's
  // triangles, by the particle's path this substep and the triangle's grown swept box.
  const auto test = [&](const Node& owner, const Node& triangles) {
    if (!owner.owned_box.overlaps(triangles.box)) return;
    for (std::uint32_t i = owner.owned_begin; i < owner.owned_end; ++i) {
      const std::uint32_t p = m_owned[i];
      const Box& path = m_path[p];
      if (!triangles.box.overlaps(path)) continue;
      for (std::uint32_t k = triangles.first; k < triangles.first + triangles.count; ++k) {
        if (!m_triangle_box[k].overlaps(path) || excluded(p, k)) continue;
        if (pairs == m_pairs.size()) flush();
        m_pairs[pairs++] = Pair{k, p};
      }
    }
  };
  // The tree against itself, node pair by node pair (a == b: a node against itself). A pair is
  // left when its boxes are apart, or when together its triangles are one flat piece of cloth
  // (a height field cannot come within the thickness of itself); on a smooth garment the walk
  // ends high in the tree, where walking it once per particle went down to every leaf.
  struct NodePair {
    std::uint32_t a, b;
  };
  NodePair stack[3 * kMaxDepth];
  int top = 0;
  stack[top++] = {0, 0};
  while (top > 0) {
    const NodePair job = stack[--top];
    const Node& a = m_nodes[job.a];
    if (top + 3 > 3 * kMaxDepth) continue;  // deeper than a median split of 2^32 triangles can go
    if (job.a == job.b) {
      if (a.one_piece && a.cone_cos > kFlatCos) continue;
      if (a.count > 0) {
        test(a, a);
        test_edges(a, a);
        continue;
      }
      stack[top++] = {a.first, a.right};
      stack[top++] = {a.right, a.right};
      stack[top++] = {a.first, a.first};
      continue;
    }
    const Node& b = m_nodes[job.b];
    if (!a.owned_box.overlaps(b.box) && !b.owned_box.overlaps(a.box) && !(edges && a.edge_box.overlaps(b.edge_box)))
      continue;  // no particle or edge of one reaches the other
    if (a.one_piece && b.one_piece && a.cone_cos > kFlatCos && b.cone_cos > kFlatCos && flat_union(a, b) && connected(a, b)) continue;
    if (a.count > 0 && b.count > 0) {
      test(a, b);
      test(b, a);
      test_edges(a, b);
      continue;
    }
    if (b.count > 0 || (a.count == 0 && a.slot_end - a.slot_begin >= b.slot_end - b.slot_begin)) {
      stack[top++] = {a.right, job.b};
      stack[top++] = {a.first, job.b};
    } else {
      stack[top++] = {job.a, b.right};
      stack[top++] = {job.a, b.first};
    }
  }
  flush();
  return contacts;
}

// The pairs found, resolved triangle by triangle (a counting sort by slot, particles in order
// within one): each triangle settles the particles near it at once. Resolved particle by
// particle instead, a particle pushed clear of its triangles is then carried through them by
// its neighbours' later corrections, and the s4-pile ends with more crossings than without
// self-collision.
std::uint32_t SelfCollision::resolve_pairs(const SpringNetwork& net, std::size_t count, SVec3* x, SVec3* v, const SVec3* x_start,
                                           SReal inv_h, SReal thickness, SReal friction) {
  std::fill(m_slot_begin.begin(), m_slot_begin.end(), 0u);
  for (std::size_t i = 0; i < count; ++i) ++m_slot_begin[m_pairs[i].slot];
  const std::size_t slots = m_slot_begin.size() - 1;
  for (std::size_t k = 1; k < slots; ++k) m_slot_begin[k] += m_slot_begin[k - 1];  // each slot's end
  m_slot_begin[slots] = static_cast<std::uint32_t>(count);
  for (std::size_t i = count; i-- > 0;) m_sorted_pairs[--m_slot_begin[m_pairs[i].slot]] = m_pairs[i];  // now each one's start
  std::uint32_t contacts = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const Pair& pair = m_sorted_pairs[i];
    if (resolve(net, pair.particle, net.triangles[m_order[pair.slot]], x, v, x_start, inv_h, thickness, friction)) ++contacts;
  }
  return contacts;
}

// Particle p against triangle t: pushed to `thickness` on the side it started on, along the
// face normal over the face (or when it crossed it), away from the nearest edge or corner
// beside it; the correction shared by inverse mass with the triangle's corners, by their
// barycentric weights (the generalised inverse mass of a point–triangle constraint).
bool SelfCollision::resolve(const SpringNetwork& net, std::uint32_t p, const Triangle& t, SVec3* x, SVec3* v,
                            const SVec3* x_start, SReal inv_h, SReal thickness, SReal friction) const {
  const Face face(t, x, x_start);
  if (!face.valid) return false;
  // Signed distances to the plane now and at the start: clear of it and on the side it started
  // is the common case, settled without the closest point.
  const SReal s1 = (x[p] - face.t1[0]).dot(face.n1), s0 = (x_start[p] - face.t0[0]).dot(face.n0);
  if (std::abs(s1) >= thickness && s0 * s1 > 0) return false;
  const SVec3* t0 = face.t0;
  const SVec3* t1 = face.t1;
  SVec3 bary;
  const SVec3 q = closest_point_on_triangle(x[p], t1[0], t1[1], t1[2], bary);
  const SVec3 d = x[p] - q;
  const SReal dist2 = d.squaredNorm();
  const SReal side = s0 != 0 ? (s0 > 0 ? 1 : -1) : (s1 >= 0 ? 1 : -1);
  SVec3 push = side * face.n1;  // the direction the particle must be clear along
  SReal gap = 0;               // its distance along `push` from the triangle now (negative: through)
  if (s1 * side < 0 && crossed_face(x_start[p], x[p], t0, t1, s0, s1)) {
    gap = s1 * side;
  } else if (dist2 < thickness * thickness) {
    const SReal dist = std::sqrt(dist2);
    if (bary.minCoeff() <= 0 && dist > SReal(1e-12)) push = d / dist;  // beside the face: away from its edge
    gap = d.dot(push);
  } else {
    return false;
  }
  if (gap >= thickness) return false;
  const std::vector<Real>& w = net.inv_mass;
  const SReal wp = w[p];
  SReal weight = wp;
  for (int k = 0; k < 3; ++k) weight += bary[k] * bary[k] * SReal(w[t.v[k]]);
  if (!(weight > 0)) return false;
  const SReal depth = thickness - gap;
  SVec3 correction = depth * push;  // what the particle must move relative to the triangle's point
  // Friction: the sliding between the two this substep, removed up to friction × the push-out.
  SVec3 slide = x[p] - x_start[p];
  for (int k = 0; k < 3; ++k) slide -= bary[k] * (t1[k] - t0[k]);
  slide -= slide.dot(push) * push;
  const SReal slide_norm = slide.norm();
  if (slide_norm > 0) correction -= slide * std::min(SReal(1), friction * depth / slide_norm);
  const SVec3 dp = (wp / weight) * correction;
  x[p] += dp;
  v[p] += dp * inv_h;
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t c = t.v[k];
    if (c >= net.dynamic_count) continue;
    const SVec3 dc = -(SReal(w[c]) * bary[k] / weight) * correction;
    x[c] += dc;
    v[c] += dc * inv_h;
  }
  return true;
}

// Edge e against edge f: their closest points now pushed `thickness` apart, along the line
// between them, or, when the two passed through each other during the substep, back to the side
// they started on. Shared by inverse mass between the four corners by their weights on the points.
bool SelfCollision::resolve_edges(const SpringNetwork& net, const Edge& e, const Edge& f, SVec3* x, SVec3* v, const SVec3* x_start,
                                  SReal inv_h, SReal thickness) {
  const std::uint32_t c[4] = {e.v[0], e.v[1], f.v[0], f.v[1]};
  SReal s = 0, t = 0;
  closest_points_on_segments(x[c[0]], x[c[1]], x[c[2]], x[c[3]], kSegmentEps, s, t);
  const SVec3 now = lerp(x[c[0]], x[c[1]], s) - lerp(x[c[2]], x[c[3]], t);
  const SVec3 before = lerp(x_start[c[0]], x_start[c[1]], s) - lerp(x_start[c[2]], x_start[c[3]], t);
  const SReal dist2 = now.squaredNorm();
  // Through each other: the four corners were coplanar in between (their signed volume changed
  // sign), and the line between the points turned round with both inside their edges.
  const auto volume = [&](const SVec3* y) { return (y[c[1]] - y[c[0]]).cross(y[c[3]] - y[c[2]]).dot(y[c[2]] - y[c[0]]); };
  const bool crossed = now.dot(before) < 0 && s > 0 && s < 1 && t > 0 && t < 1 && volume(x) * volume(x_start) < 0;
  if (!crossed && dist2 >= thickness * thickness) return false;
  SVec3 push;   // the direction e's point must be clear of f's along
  SReal gap;    // its distance along `push` now (negative: through)
  if (crossed) {
    const SReal length = before.norm();
    if (!(length > SReal(1e-12))) return false;
    push = before / length;
    gap = now.dot(push);
  } else {
    const SReal dist = std::sqrt(dist2);
    if (!(dist > SReal(1e-12))) return false;
    push = now / dist;
    gap = dist;
  }
  const SReal k[4] = {1 - s, s, -(1 - t), -t};  // each corner's share of its point, f's negated
  const std::vector<Real>& w = net.inv_mass;
  SReal weight = 0;
  for (int i = 0; i < 4; ++i) weight += k[i] * k[i] * SReal(w[c[i]]);
  if (!(weight > 0)) return false;
  const SVec3 correction = (thickness - gap) * push;
  for (int i = 0; i < 4; ++i) {
    if (c[i] >= net.dynamic_count) continue;
    const SVec3 d = (SReal(w[c[i]]) * k[i] / weight) * correction;
    x[c[i]] += d;
    v[c[i]] += d * inv_h;
  }
  return true;
}

}  // namespace clothsim::detail
