// SPDX-License-Identifier: MIT
#include "clothsim/spatial_index.h"

#include "detail/closest_point.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace clothsim {

namespace {
constexpr std::uint32_t kLeafSize = 16;  // four packets: leaf tests are cheap next to node visits
}  // namespace

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3& bary) {
  return detail::closest_point_on_triangle(p, a, b, c, bary);
}

struct TriangleBvh::Data {
  void build();
  ClosestPoint closest_point(const Vec3& p, Real search_radius, std::uint32_t hint) const;
  struct Node {
    Aabb bounds;
    std::uint32_t first = 0;  ///< Leaf: its first packet in `packets`; inner node: left child.
    std::uint32_t count = 0;  ///< Leaf: triangle count; 0 for an inner node.
    std::uint32_t right = 0;  ///< Inner node: right child.
  };
  /// Four triangles of one leaf by coordinate, so that one pass of plain loops (vectorised by the
  /// compiler, no branches) bounds all four distances; only a triangle that may beat the best so
  /// far gets the exact (branchy) test. Short leaves repeat their last triangle.
  struct TrianglePacket {
    static constexpr int kWidth = 4;
    Real ax[kWidth], ay[kWidth], az[kWidth];  ///< Vertex a.
    Real ux[kWidth], uy[kWidth], uz[kWidth];  ///< b - a.
    Real vx[kWidth], vy[kWidth], vz[kWidth];  ///< c - a.
    Real uu[kWidth], uv[kWidth], vv[kWidth];  ///< Dot products of the edges.
    Real inv_det[kWidth];                     ///< 1 / (uu·vv - uv²).
    Real regular[kWidth];                     ///< 0 for a nearly degenerate triangle: bound 0.
    Real inv_uu[kWidth], inv_vv[kWidth], inv_ww[kWidth];  ///< 1 / squared lengths of ab, ac, bc.
    std::uint32_t triangle[kWidth];
  };
  std::uint32_t build_node(std::uint32_t first, std::uint32_t count, std::vector<std::uint32_t>& order,
                           const std::vector<Vec3>& centroids);
  void add_packets(Node& leaf, const std::uint32_t* leaf_triangles);
  /// Exact test of one triangle; it becomes `best` when closer (or the first within best_d2).
  void test_triangle(std::uint32_t id, const Vec3& p, Real& best_d2, ClosestPoint& best) const;
  void test_leaf(const Node& leaf, const Vec3& p, Real& best_d2, ClosestPoint& best) const;

  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;
  std::vector<Node> nodes;
  std::vector<TrianglePacket> packets;
};

TriangleBvh::TriangleBvh() : m_data(std::make_shared<const Data>()) {}

const std::vector<Vec3>& TriangleBvh::positions() const { return m_data->positions; }
const std::vector<Triangle>& TriangleBvh::triangles() const { return m_data->triangles; }

TriangleBvh::TriangleBvh(Span<const Vec3> positions, Span<const Triangle> triangles) {
  auto data = std::make_shared<Data>();
  data->positions.assign(positions.begin(), positions.end());
  data->triangles.assign(triangles.begin(), triangles.end());
  data->build();
  m_data = std::move(data);
}

void TriangleBvh::Data::build() {
  const std::size_t n = triangles.size();
  std::vector<std::uint32_t> order(n);
  std::vector<Vec3> centroids(n);
  for (std::size_t t = 0; t < n; ++t) {
    order[t] = static_cast<std::uint32_t>(t);
    const Triangle& tri = triangles[t];
    centroids[t] = (positions[tri.v[0]] + positions[tri.v[1]] + positions[tri.v[2]]) / Real(3);
  }
  if (n == 0) return;
  nodes.reserve(4 * n / kLeafSize + 1);  // leaves hold at least kLeafSize / 2
  packets.reserve(n / TrianglePacket::kWidth + 4 * n / kLeafSize + 1);
  build_node(0, static_cast<std::uint32_t>(n), order, centroids);
}

std::uint32_t TriangleBvh::Data::build_node(std::uint32_t first, std::uint32_t count, std::vector<std::uint32_t>& order,
                                      const std::vector<Vec3>& centroids) {
  const std::uint32_t index = static_cast<std::uint32_t>(nodes.size());
  nodes.emplace_back();
  Aabb bounds, centre_bounds;
  for (std::uint32_t i = first; i < first + count; ++i) {
    const Triangle& tri = triangles[order[i]];
    for (std::uint32_t v : tri.v) bounds.grow(positions[v]);
    centre_bounds.grow(centroids[order[i]]);
  }
  nodes[index].bounds = bounds;
  if (count <= kLeafSize) {
    nodes[index].count = count;
    add_packets(nodes[index], &order[first]);
    return index;
  }
  int axis = 0;
  const Vec3 ext = centre_bounds.extent();
  if (ext.y() > ext.x()) axis = 1;
  if (ext.z() > ext[axis]) axis = 2;
  const std::uint32_t mid = first + count / 2;
  std::nth_element(order.begin() + first, order.begin() + mid, order.begin() + first + count,
                   [&](std::uint32_t a, std::uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
  const std::uint32_t left = build_node(first, mid - first, order, centroids);
  const std::uint32_t right = build_node(mid, first + count - mid, order, centroids);
  nodes[index].first = left;
  nodes[index].right = right;
  nodes[index].count = 0;
  return index;
}

void TriangleBvh::Data::add_packets(Node& leaf, const std::uint32_t* leaf_triangles) {
  leaf.first = static_cast<std::uint32_t>(packets.size());
  const std::uint32_t count = std::max<std::uint32_t>(leaf.count, 1);
  for (std::uint32_t start = 0; start < count; start += TrianglePacket::kWidth) {
    TrianglePacket& k = packets.emplace_back();
    for (int lane = 0; lane < TrianglePacket::kWidth; ++lane) {
      const std::uint32_t t = leaf_triangles[std::min<std::uint32_t>(start + static_cast<std::uint32_t>(lane), count - 1)];
      const Triangle& tri = triangles[t];
      const Vec3 a = positions[tri.v[0]], u = positions[tri.v[1]] - a, v = positions[tri.v[2]] - a;
      const Real uu = u.dot(u), uv = u.dot(v), vv = v.dot(v), ww = (v - u).squaredNorm(), det = uu * vv - uv * uv;
      // Nearly collinear (or zero-area) triangles skip the bound: inv_det = 0 makes it 0 below.
      const bool regular = det > Real(1e-6) * uu * vv && uu > 0 && vv > 0 && ww > 0;
      k.ax[lane] = a.x(), k.ay[lane] = a.y(), k.az[lane] = a.z();
      k.ux[lane] = u.x(), k.uy[lane] = u.y(), k.uz[lane] = u.z();
      k.vx[lane] = v.x(), k.vy[lane] = v.y(), k.vz[lane] = v.z();
      k.uu[lane] = uu, k.uv[lane] = uv, k.vv[lane] = vv;
      k.regular[lane] = regular ? 1 : 0;
      k.inv_det[lane] = regular ? 1 / det : 0;
      k.inv_uu[lane] = regular ? 1 / uu : 0;
      k.inv_vv[lane] = regular ? 1 / vv : 0;
      k.inv_ww[lane] = regular ? 1 / ww : 0;
      k.triangle[lane] = t;
    }
  }
}

void TriangleBvh::Data::test_triangle(std::uint32_t id, const Vec3& p, Real& best_d2, ClosestPoint& best) const {
  const Triangle& tri = triangles[id];
  Vec3 bary;
  const Vec3 q = closest_point_on_triangle(p, positions[tri.v[0]], positions[tri.v[1]], positions[tri.v[2]], bary);
  const Real d2 = (q - p).squaredNorm();
  if (d2 < best_d2 || (!best.found() && d2 <= best_d2)) {  // the first one found may sit exactly at search_radius
    best_d2 = d2;
    best.triangle = id;
    best.barycentric = bary;
    best.point = q;
  }
}

void TriangleBvh::Data::test_leaf(const Node& leaf, const Vec3& p, Real& best_d2, ClosestPoint& best) const {
  constexpr int W = TrianglePacket::kWidth;
  // Four lanes as one value: GCC's and Clang's vector extension (SSE on x86-64, NEON on ARM).
  using Lanes = Real __attribute__((vector_size(W * sizeof(Real))));
  const auto load = [](const Real* x) {
    Lanes v;
    std::memcpy(&v, x, sizeof v);
    return v;
  };
  const Lanes zero = {}, one = zero + 1;
  const auto unit = [&](Lanes x) {
    x = x > zero ? x : zero;
    return x < one ? x : one;
  };
  const auto min = [](Lanes a, Lanes b) { return a < b ? a : b; };
  const std::uint32_t leaf_packets = (leaf.count + W - 1) / W;
  for (std::uint32_t i = 0; i < leaf_packets; ++i) {
    const TrianglePacket& k = packets[leaf.first + i];
    // Squared distance to each triangle: to its plane when the projection falls inside, else to
    // the nearest of its three edges, for four triangles at once and without a branch.
    const Lanes ux = load(k.ux), uy = load(k.uy), uz = load(k.uz), vx = load(k.vx), vy = load(k.vy), vz = load(k.vz);
    const Lanes px = p.x() - load(k.ax), py = p.y() - load(k.ay), pz = p.z() - load(k.az);
    const Lanes pu = px * ux + py * uy + pz * uz, pv = px * vx + py * vy + pz * vz;
    const Lanes uu = load(k.uu), uv = load(k.uv), vv = load(k.vv), inv_det = load(k.inv_det);
    const Lanes s = (vv * pu - uv * pv) * inv_det, t = (uu * pv - uv * pu) * inv_det;
    const Lanes fx = px - s * ux - t * vx, fy = py - s * uy - t * vy, fz = pz - s * uz - t * vz;
    const Lanes face = fx * fx + fy * fy + fz * fz;
    const Lanes ta = unit(pu * load(k.inv_uu));
    const Lanes ax = px - ta * ux, ay = py - ta * uy, az = pz - ta * uz;
    const Lanes tb = unit(pv * load(k.inv_vv));
    const Lanes bx = px - tb * vx, by = py - tb * vy, bz = pz - tb * vz;
    // Edge b → c: from b (p - b = p' - u) along w = v - u.
    const Lanes wx = vx - ux, wy = vy - uy, wz = vz - uz, qx = px - ux, qy = py - uy, qz = pz - uz;
    const Lanes tc = unit((qx * wx + qy * wy + qz * wz) * load(k.inv_ww));
    const Lanes cx = qx - tc * wx, cy = qy - tc * wy, cz = qz - tc * wz;
    const Lanes edge = min(min(ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz), cx * cx + cy * cy + cz * cz);
    const auto inside = (s >= zero) & (t >= zero) & (s + t <= one);
    const Lanes bound = load(k.regular) * (inside ? face : edge);
    Real d2[W];
    std::memcpy(d2, &bound, sizeof d2);
    for (int l = 0; l < W; ++l) {
      // The bound and the exact test round differently: keep a relative margin so that a
      // triangle which is really closer is never skipped.
      if (d2[l] * Real(0.999) <= best_d2) test_triangle(k.triangle[l], p, best_d2, best);
    }
  }
}

ClosestPoint TriangleBvh::closest_point(const Vec3& p, Real search_radius, std::uint32_t hint) const {
  return m_data->closest_point(p, search_radius, hint);
}

ClosestPoint TriangleBvh::Data::closest_point(const Vec3& p, Real search_radius, std::uint32_t hint) const {
  ClosestPoint best;
  if (nodes.empty() || !p.allFinite()) return best;
  Real best_d2 = std::isfinite(search_radius) ? search_radius * search_radius : std::numeric_limits<Real>::infinity();
  if (hint < triangles.size()) test_triangle(hint, p, best_d2, best);
  const auto box_d2 = [&](const Aabb& b) {
    const Vec3 d = (b.min - p).cwiseMax(p - b.max).cwiseMax(Vec3::Zero());
    return d.squaredNorm();
  };
  // Depth is O(log n) for median splits; 64 levels covers any mesh that fits in memory. Each
  // entry carries its box distance, computed once when its parent ordered its children.
  struct Entry {
    std::uint32_t node;
    Real d2;
  };
  Entry stack[64];
  int top = 0;
  stack[top++] = {0, box_d2(nodes[0].bounds)};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.d2 > best_d2) continue;
    const Node& node = nodes[e.node];
    if (node.count > 0) {
      test_leaf(node, p, best_d2, best);
      continue;
    }
    // Visit the nearer child first: push it last.
    const Real dl = box_d2(nodes[node.first].bounds);
    const Real dr = box_d2(nodes[node.right].bounds);
    if (dl <= dr) {
      if (dr <= best_d2) stack[top++] = {node.right, dr};
      if (dl <= best_d2) stack[top++] = {node.first, dl};
    } else {
      if (dl <= best_d2) stack[top++] = {node.first, dl};
      if (dr <= best_d2) stack[top++] = {node.right, dr};
    }
  }
  if (best.found()) best.distance = std::sqrt(best_d2);
  return best;
}

}  // namespace clothsim
