// SPDX-License-Identifier: MIT
//
// Disjoint sets of vertices (internal): connected pieces of a mesh through its triangles.
#pragma once

#include <cstdint>
#include <vector>

#include "clothsim/types.h"

namespace clothsim::detail {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : m_parent(n) {
    for (std::size_t v = 0; v < n; ++v) m_parent[v] = static_cast<std::uint32_t>(v);
  }
  /// The representative of v's set (path halving).
  std::uint32_t root(std::uint32_t v) {
    while (m_parent[v] != v) v = m_parent[v] = m_parent[m_parent[v]];
    return v;
  }
  /// Puts a triangle's three vertices in one set.
  void join(const Triangle& t) {
    for (int k = 1; k < 3; ++k) m_parent[root(t.v[k])] = root(t.v[0]);
  }

 private:
  std::vector<std::uint32_t> m_parent;
};

}  // namespace clothsim::detail
