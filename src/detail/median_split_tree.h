// SPDX-License-Identifier: MIT
//
// The bounding-volume trees of the self-collision and moving-surface stages (internal): built
// once, top down, by median splits of the items' centres along the longest axis of their box;
// refitted by their owners. Nodes are stored depth first (every child after its parent).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "clothsim/types.h"

namespace clothsim::detail {

/// `order` becomes the items leaf by leaf; each Node gets `first`, `count` (a leaf: its first
/// slot in `order` and its item count; an inner node: its left child and 0) and `right` (its
/// right child), and `on_node(node, first_slot, slot_count)` sees every node's range of slots.
template <class Node, class OnNode>
void build_median_split_tree(const std::vector<Vec3>& centre, std::uint32_t leaf_size, std::vector<std::uint32_t>& order,
                             std::vector<Node>& nodes, OnNode&& on_node) {
  const auto n = static_cast<std::uint32_t>(centre.size());
  order.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) order[i] = i;
  nodes.clear();
  if (n == 0) return;
  nodes.reserve(2 * (n / leaf_size + 1));
  struct Pending {
    std::uint32_t node, first, count;
  };
  std::vector<Pending> pending{{0, 0, n}};
  nodes.emplace_back();
  while (!pending.empty()) {
    const Pending job = pending.back();
    pending.pop_back();
    on_node(nodes[job.node], job.first, job.count);
    if (job.count <= leaf_size) {
      nodes[job.node].first = job.first;
      nodes[job.node].count = job.count;
      continue;
    }
    Vec3 lo = centre[order[job.first]], hi = lo;
    for (std::uint32_t k = job.first; k < job.first + job.count; ++k) {
      lo = lo.cwiseMin(centre[order[k]]);
      hi = hi.cwiseMax(centre[order[k]]);
    }
    Eigen::Index axis = 0;
    (hi - lo).maxCoeff(&axis);
    const auto begin = order.begin() + job.first, middle = begin + job.count / 2, end = begin + job.count;
    std::nth_element(begin, middle, end, [&](std::uint32_t a, std::uint32_t b) {
      return centre[a][axis] != centre[b][axis] ? centre[a][axis] < centre[b][axis] : a < b;
    });
    const auto left = static_cast<std::uint32_t>(nodes.size());
    nodes.emplace_back();
    nodes.emplace_back();
    nodes[job.node].first = left;
    nodes[job.node].right = left + 1;
    pending.push_back({left + 1, job.first + job.count / 2, job.count - job.count / 2});
    pending.push_back({left, job.first, job.count / 2});
  }
}

}  // namespace clothsim::detail
