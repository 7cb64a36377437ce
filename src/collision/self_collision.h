// SPDX-License-Identifier: MIT
//
// Self-collision stage (internal): loose particles against the garment's own loose triangles.
// A bounding-volume hierarchy over the triangles is built once from the rest shape (cloth that
// folds keeps its neighbours on its surface, so the tree stays tight) and refitted each time the
// stage runs (every substep while the cloth touches itself; the pipeline decides) to the
// triangles' swept boxes and normal cones. Each particle is owned by one leaf; the tree is
// walked against itself, node pair by node pair, and a pair whose triangles are together one
// flat piece of cloth is left whole, so a smooth garment costs little. Contacts are position
// projections with friction, after the body's contacts.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/settings.h"
#include "clothsim/spring_network.h"
#include "detail/scalar.h"

namespace clothsim::detail {

class SelfCollision {
 public:
  /// Builds the tree over the network's triangles and, per particle, the triangles it is never
  /// tested against (its own, its neighbours', and those within the settings' rest exclusion in
  /// the rest shape), and the edge pairs' store when settings.edges: a step allocates nothing.
  void init(const SpringNetwork& net, const SelfCollisionSettings& settings);
  /// Whether init() has run for these settings' rest exclusion (and edge test).
  bool ready(const SelfCollisionSettings& settings) const {
    return m_initialized && m_exclusion == exclusion_of(settings) && (!settings.edges || !m_edge_pairs.empty());
  }

  /// Keeps every dynamic particle `settings.thickness` from the triangles that do not contain it
  /// (and, with settings.edges, every edge from the others), on the side of each it was on at
  /// `x_start` (the substep's start, or where the stage last ran), and changes its velocity by
  /// the correction / h, h the time since `x_start`, as the other projections do. Returns the
  /// contacts resolved.
  std::uint32_t collide(const SpringNetwork& net, SVec3* x, SVec3* v, const SVec3* x_start, SReal h,
                        const SelfCollisionSettings& settings);

 private:
  struct Box {
    SVec3 lo, hi;
    bool overlaps(const Box& o) const {  // written out: Eigen's array form costs twice the instructions here
      return lo.x() <= o.hi.x() && o.lo.x() <= hi.x() && lo.y() <= o.hi.y() && o.lo.y() <= hi.y() && lo.z() <= o.hi.z() &&
             o.lo.z() <= hi.z();
    }
  };
  struct Node {
    Box box;
    std::uint32_t first = 0;  // leaf: its first slot in m_order; inner node: its left child
    std::uint32_t count = 0;  // leaf: triangle count; 0 for an inner node
    std::uint32_t right = 0;  // inner node: its right child
    std::uint32_t slot_begin = 0, slot_end = 0;  // the slots of its whole subtree (contiguous)
    SVec3 axis = SVec3::Zero();  // its triangles' normal cone this substep: axis and cos(half-angle)
    SReal cone_cos = -1;
    bool one_piece = false;  // its triangles are connected in the mesh (a patch, not two layers)
    std::uint32_t owned_begin = 0, owned_end = 0;  // leaf: the particles it owns, in m_owned
    std::uint32_t leaf_begin = 0, leaf_end = 0;    // the ranks of its subtree's leaves (by slot)
    Box owned_box;  // the paths of its subtree's owned particles this substep
    std::uint32_t edges_begin = 0, edges_end = 0;  // leaf: the edges it owns, in m_edges
    Box edge_box;   // its subtree's owned edges' swept boxes this substep
  };
  struct Edge {
    std::uint32_t v[2];
    bool shares_corner(const Edge& o) const { return v[0] == o.v[0] || v[0] == o.v[1] || v[1] == o.v[0] || v[1] == o.v[1]; }
    bool rest_close(const Edge& o, const SpringNetwork& net, SReal distance) const;
  };
  struct Face;
  static SReal exclusion_of(const SelfCollisionSettings& s) { return s.rest_exclusion > 0 ? SReal(s.rest_exclusion) : 2 * SReal(s.thickness); }
  void build_tree(const SpringNetwork& net);
  void mark_pieces(const SpringNetwork& net);
  void assign_owners(const SpringNetwork& net, const std::vector<std::vector<std::uint32_t>>& around);
  void assign_edges(const SpringNetwork& net, const std::vector<std::uint32_t>& leaf_of);
  static bool flat_union(const Node& a, const Node& b);
  bool connected(const Node& a, const Node& b) const;
  bool excluded(std::uint32_t p, std::uint32_t slot) const;
  void build_exclusions(const SpringNetwork& net);
  void refit(const SpringNetwork& net, const SVec3* x, const SVec3* x_start, SReal margin);
  struct Pair {
    std::uint32_t slot, particle;
  };
  std::uint32_t resolve_pairs(const SpringNetwork& net, std::size_t count, SVec3* x, SVec3* v, const SVec3* x_start, SReal inv_h,
                              SReal thickness, SReal friction);
  bool resolve(const SpringNetwork& net, std::uint32_t p, const Triangle& t, SVec3* x, SVec3* v, const SVec3* x_start,
               SReal inv_h, SReal thickness, SReal friction) const;
  static bool resolve_edges(const SpringNetwork& net, const Edge& e, const Edge& f, SVec3* x, SVec3* v, const SVec3* x_start,
                            SReal inv_h, SReal thickness);

  bool m_initialized = false;
  SReal m_exclusion = 0;
  std::vector<std::uint32_t> m_excluded_begin, m_excluded;  // per dynamic particle: slots it is not tested against (sorted)
  std::vector<std::uint32_t> m_owned;  // dynamic particles, leaf by leaf (Node::owned_begin)
  std::vector<Box> m_path;             // per particle: its path this substep (refit)
  std::vector<Edge> m_edges;           // the triangles' edges, leaf by leaf (Node::edges_begin)
  std::vector<Box> m_edge_box;         // per edge, this substep
  struct EdgePair {
    std::uint32_t e, f;  // indices into m_edges
  };
  std::vector<EdgePair> m_edge_pairs;  // candidate edge pairs held before they are resolved
  std::vector<std::uint32_t> m_touching_begin, m_touching;  // per leaf rank: the ranks of the leaves sharing a corner with it
  std::vector<Node> m_nodes;           // depth first: every child after its parent
  std::vector<std::uint32_t> m_order;  // triangles, leaf by leaf
  std::vector<Box> m_triangle_box;     // per slot of m_order, this substep
  std::vector<SVec3> m_triangle_normal;  // per slot, unit (zero when degenerate), this substep
  std::vector<Pair> m_pairs, m_sorted_pairs;
  std::vector<std::uint32_t> m_slot_begin;
};

}  // namespace clothsim::detail
