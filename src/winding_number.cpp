// SPDX-License-Identifier: MIT
#include "clothsim/winding_number.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace clothsim {

namespace {
constexpr std::uint32_t kLeafSize = 8;
constexpr Real kInvFourPi = Real(1) / (4 * kPi);
}  // namespace

Real triangle_winding_number(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 x = a - p, y = b - p, z = c - p;
  const Real lx = x.norm(), ly = y.norm(), lz = z.norm();
  const Real numerator = x.dot(y.cross(z));
  const Real denominator = lx * ly * lz + x.dot(y) * lz + y.dot(z) * lx + z.dot(x) * ly;
  return std::atan2(numerator, denominator) * 2 * kInvFourPi;
}

WindingNumber::WindingNumber(Span<const Vec3> positions, Span<const Triangle> triangles, Real accuracy)
    : m_positions(positions.begin(), positions.end()),
      m_triangles(triangles.begin(), triangles.end()),
      m_accuracy2(accuracy * accuracy) {
  const std::size_t n = m_triangles.size();
  std::vector<Vec3> centroid(n);
  for (std::size_t t = 0; t < n; ++t) {
    const Triangle& tri = m_triangles[t];
    centroid[t] = (m_positions[tri.v[0]] + m_positions[tri.v[1]] + m_positions[tri.v[2]]) / 3;
  }
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  // Top-down median split on the widest axis; children are pushed after their parent.
  struct Range {
    std::uint32_t node, first, count;
  };
  m_nodes.reserve(2 * n / kLeafSize + 2);
  m_nodes.emplace_back();
  std::vector<Range> pending{{0, 0, static_cast<std::uint32_t>(n)}};
  while (!pending.empty()) {
    const Range r = pending.back();
    pending.pop_back();
    m_nodes[r.node].first = r.first;
    m_nodes[r.node].count = r.count;
    if (r.count <= kLeafSize) continue;
    Aabb box;
    for (std::uint32_t i = r.first; i < r.first + r.count; ++i) box.grow(centroid[order[i]]);
    int axis = 0;
    box.extent().maxCoeff(&axis);
    const auto begin = order.begin() + r.first, mid = begin + r.count / 2, end = begin + r.count;
    std::nth_element(begin, mid, end, [&](std::uint32_t a, std::uint32_t b) { return centroid[a][axis] < centroid[b][axis]; });
    const auto left = static_cast<std::uint32_t>(m_nodes.size());
    m_nodes.emplace_back();
    m_nodes.emplace_back();
    m_nodes[r.node].leaf = false;
    m_nodes[r.node].first = left;
    pending.push_back({left, r.first, r.count / 2});
    pending.push_back({left + 1, r.first + r.count / 2, r.count - r.count / 2});
  }
  std::vector<Triangle> sorted(n);
  for (std::size_t i = 0; i < n; ++i) sorted[i] = m_triangles[order[i]];
  m_triangles = std::move(sorted);
  // Dipoles bottom-up: children come after their parent in m_nodes.
  std::vector<Real> area(m_nodes.size(), 0);
  for (std::size_t k = m_nodes.size(); k-- > 0;) {
    Node& node = m_nodes[k];
    Vec3 weighted = Vec3::Zero();
    if (node.leaf) {
      for (std::uint32_t t = node.first; t < node.first + node.count; ++t) {
        const Triangle& tri = m_triangles[t];
        const Vec3& a = m_positions[tri.v[0]];
        const Vec3 an = Real(0.5) * (m_positions[tri.v[1]] - a).cross(m_positions[tri.v[2]] - a);
        const Real at = an.norm();
        node.area_normal += an;
        weighted += at * (a + m_positions[tri.v[1]] + m_positions[tri.v[2]]) / 3;
        area[k] += at;
      }
    } else {
      for (std::uint32_t c = node.first; c < node.first + 2; ++c) {
        node.area_normal += m_nodes[c].area_normal;
        weighted += area[c] * m_nodes[c].centre;
        area[k] += area[c];
      }
    }
    if (area[k] > 0) node.centre = weighted / area[k];
    // The radius bounds every corner below the node: from the leaves' corners.
    Real radius = 0;
    if (node.leaf) {
      for (std::uint32_t t = node.first; t < node.first + node.count; ++t)
        for (int i = 0; i < 3; ++i) radius = std::max(radius, (m_positions[m_triangles[t].v[i]] - node.centre).norm());
    } else {
      for (std::uint32_t c = node.first; c < node.first + 2; ++c)
        radius = std::max(radius, (m_nodes[c].centre - node.centre).norm() + m_nodes[c].radius);
    }
    node.radius = radius;
  }
}

Real WindingNumber::node_sum(std::uint32_t index, const Vec3& p) const {
  const Node& node = m_nodes[index];
  const Vec3 d = node.centre - p;
  const Real d2 = d.squaredNorm();
  if (d2 > m_accuracy2 * node.radius * node.radius) return kInvFourPi * d.dot(node.area_normal) / (d2 * std::sqrt(d2));
  if (!node.leaf) return node_sum(node.first, p) + node_sum(node.first + 1, p);
  Real w = 0;
  for (std::uint32_t t = node.first; t < node.first + node.count; ++t) {
    const Triangle& tri = m_triangles[t];
    w += triangle_winding_number(p, m_positions[tri.v[0]], m_positions[tri.v[1]], m_positions[tri.v[2]]);
  }
  return w;
}

Real WindingNumber::at(const Vec3& p) const { return m_triangles.empty() ? Real(0) : node_sum(0, p); }

Real WindingNumber::exact_at(const Vec3& p) const {
  Real w = 0;
  for (const Triangle& tri : m_triangles) w += triangle_winding_number(p, m_positions[tri.v[0]], m_positions[tri.v[1]], m_positions[tri.v[2]]);
  return w;
}

}  // namespace clothsim
