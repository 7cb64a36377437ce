// SPDX-License-Identifier: MIT
#include "remesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <utility>
#include <vector>

namespace clothsim::detail {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

Vec3 face_normal(const std::vector<Vec3>& x, const Triangle& t) {
  return (x[t.v[1]] - x[t.v[0]]).cross(x[t.v[2]] - x[t.v[0]]);
}

bool has(const Triangle& t, std::uint32_t v) { return t.v[0] == v || t.v[1] == v || t.v[2] == v; }

// The triangles around each vertex, and how many triangles share each edge.
struct Topology {
  std::vector<std::vector<std::uint32_t>> faces;
  std::unordered_map<std::uint64_t, int> edge_faces;
  std::vector<std::uint8_t> boundary;

  explicit Topology(const TriangleMesh& m) : faces(m.positions.size()), boundary(m.positions.size(), 0) {
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        faces[m.triangles[t].v[k]].push_back(static_cast<std::uint32_t>(t));
        ++edge_faces[edge_key(m.triangles[t].v[k], m.triangles[t].v[(k + 1) % 3])];
      }
    for (const auto& [key, count] : edge_faces)
      if (count == 1) boundary[key >> 32] = boundary[key & 0xffffffffu] = 1;
  }
};

// Removes vertices no triangle uses.
void drop_unused_vertices(TriangleMesh& m) {
  std::vector<std::uint32_t> remap(m.positions.size(), kNone);
  std::vector<Vec3> positions;
  std::vector<Vec4> colors;
  for (Triangle& t : m.triangles)
    for (std::uint32_t& v : t.v) {
      if (remap[v] == kNone) {
        remap[v] = static_cast<std::uint32_t>(positions.size());
        positions.push_back(m.positions[v]);
        if (!m.colors.empty()) colors.push_back(m.colors[v]);
      }
      v = remap[v];
    }
  m.positions = std::move(positions);
  m.colors = std::move(colors);
}

// Triangles that share no edge hang on the rest by a corner (the cuts and collapses along a strip
// one triangle wide leave a few).
void drop_edge_isolated_triangles(TriangleMesh& m) {
  const Topology topo(m);
  std::vector<Triangle> kept;
  kept.reserve(m.triangles.size());
  for (const Triangle& t : m.triangles) {
    int shared = 0;
    for (int k = 0; k < 3; ++k) shared += topo.edge_faces.at(edge_key(t.v[k], t.v[(k + 1) % 3])) > 1;
    if (shared > 0) kept.push_back(t);
  }
  m.triangles = std::move(kept);
}

// Collapsing a→b onto `target` keeps the surface a manifold when the vertices next to both a and
// b are exactly the corners opposite the edge (the link condition), and flips no triangle.
bool can_collapse(const TriangleMesh& m, const Topology& topo, std::uint32_t a, std::uint32_t b, const Vec3& target) {
  std::vector<std::uint32_t> around_a, around_b, opposite;
  for (std::uint32_t t : topo.faces[a])
    for (std::uint32_t v : m.triangles[t].v)
      if (v != a) around_a.push_back(v);
  for (std::uint32_t t : topo.faces[b]) {
    const Triangle& tri = m.triangles[t];
    for (std::uint32_t v : tri.v)
      if (v != b) around_b.push_back(v);
    if (has(tri, a))
      for (std::uint32_t v : tri.v)
        if (v != a && v != b) opposite.push_back(v);
  }
  for (std::vector<std::uint32_t>* s : {&around_a, &around_b}) {
    std::sort(s->begin(), s->end());
    s->erase(std::unique(s->begin(), s->end()), s->end());
  }
  std::size_t common = 0;
  for (std::uint32_t v : around_a)
    if (v != b && std::binary_search(around_b.begin(), around_b.end(), v)) ++common;
  if (common != opposite.size()) return false;
  for (std::uint32_t moved : {a, b})
    for (std::uint32_t t : topo.faces[moved]) {
      const Triangle& tri = m.triangles[t];
      if (has(tri, a) && has(tri, b)) continue;
      const Vec3 before = face_normal(m.positions, tri);
      Vec3 x[3];
      for (int k = 0; k < 3; ++k) x[k] = tri.v[k] == moved ? target : m.positions[tri.v[k]];
      const Vec3 after = (x[1] - x[0]).cross(x[2] - x[0]);
      if (!(after.dot(before) > Real(0.2) * before.norm() * after.norm())) return false;
    }
  return true;
}

}  // namespace

std::size_t collapse_short_edges(TriangleMesh& m, Real min_length) {
  std::size_t total = 0;
  for (int sweep = 0; sweep < 16; ++sweep) {
    // Collapses along a hole's rim shrink it to a triangle that the link condition then keeps.
    drop_edge_isolated_triangles(m);
    fill_small_holes(m, 4 * min_length);
    const Topology topo(m);
    std::vector<std::pair<Real, std::uint64_t>> short_edges;
    for (const auto& [key, count] : topo.edge_faces) {
      const Real len = (m.positions[key >> 32] - m.positions[key & 0xffffffffu]).norm();
      if (len < min_length) short_edges.push_back({len, key});
    }
    if (short_edges.empty()) break;
    std::sort(short_edges.begin(), short_edges.end());
    std::vector<std::uint8_t> locked(m.positions.size(), 0), dead(m.triangles.size(), 0);
    std::size_t done = 0;
    for (const auto& [len, key] : short_edges) {
      std::uint32_t a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key & 0xffffffffu);
      if (locked[a] || locked[b]) continue;
      // A boundary vertex stays on the boundary: the edge goes to it, or along the boundary.
      if (topo.boundary[a] && topo.boundary[b] && topo.edge_faces.at(key) != 1) continue;
      if (topo.boundary[a] && !topo.boundary[b]) std::swap(a, b);
      const Vec3 target = topo.boundary[b] && !topo.boundary[a] ? m.positions[b] : Vec3(Real(0.5) * (m.positions[a] + m.positions[b]));
      if (!can_collapse(m, topo, a, b, target)) continue;
      for (std::uint32_t moved : {a, b})
        for (std::uint32_t t : topo.faces[moved])
          for (std::uint32_t v : m.triangles[t].v) locked[v] = 1;
      for (std::uint32_t t : topo.faces[a]) {
        Triangle& tri = m.triangles[t];
        if (has(tri, b)) {
          dead[t] = 1;
          continue;
        }
        for (std::uint32_t& v : tri.v)
          if (v == a) v = b;
      }
      m.positions[b] = target;
      ++done;
    }
    std::vector<Triangle> kept;
    kept.reserve(m.triangles.size());
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      if (!dead[t]) kept.push_back(m.triangles[t]);
    m.triangles = std::move(kept);
    total += done;
    if (done == 0) break;
  }
  drop_unused_vertices(m);
  return total;
}

std::size_t fill_small_holes(TriangleMesh& m, Real max_perimeter) {
  // Boundary half-edges a→b (the triangle's winding); a hole is a loop of them.
  const Topology topo(m);
  std::vector<std::uint32_t> next(m.positions.size(), kNone);
  std::vector<std::uint8_t> ambiguous(m.positions.size(), 0);
  for (const Triangle& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t.v[k], b = t.v[(k + 1) % 3];
      if (topo.edge_faces.at(edge_key(a, b)) != 1) continue;
      if (next[a] != kNone) ambiguous[a] = 1;  // a non-manifold corner: leave its loops alone
      next[a] = b;
    }
  std::vector<std::uint8_t> seen(m.positions.size(), 0);
  std::size_t filled = 0;
  for (std::uint32_t start = 0; start < m.positions.size(); ++start) {
    if (next[start] == kNone || seen[start]) continue;
    std::vector<std::uint32_t> loop;
    Real perimeter = 0;
    bool usable = true;
    for (std::uint32_t v = start; !seen[v]; v = next[v]) {
      seen[v] = 1;
      usable &= !ambiguous[v] && next[v] != kNone;
      if (!usable) break;
      loop.push_back(v);
      perimeter += (m.positions[next[v]] - m.positions[v]).norm();
    }
    if (!usable || loop.size() < 3 || loop.size() > 8 || next[loop.back()] != start || !(perimeter < max_perimeter)) continue;
    // The fill runs against the loop's direction, as its neighbours' triangles do.
    for (std::size_t i = 1; i + 1 < loop.size(); ++i) m.triangles.push_back({{loop[0], loop[i + 1], loop[i]}});
    ++filled;
  }
  return filled;
}

std::size_t flip_to_delaunay(TriangleMesh& m) {
  std::size_t total = 0;
  const auto angle_at = [&](std::uint32_t apex, std::uint32_t p, std::uint32_t q) {
    const Vec3 u = m.positions[p] - m.positions[apex], w = m.positions[q] - m.positions[apex];
    return std::atan2(u.cross(w).norm(), u.dot(w));
  };
  for (int sweep = 0; sweep < 8; ++sweep) {
    // Per interior edge its two triangles; the corner opposite the edge in each.
    std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> sides;
    std::unordered_map<std::uint64_t, int> count;
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const std::uint64_t key = edge_key(m.triangles[t].v[k], m.triangles[t].v[(k + 1) % 3]);
        auto& s = sides.try_emplace(key, kNone, kNone).first->second;
        (s.first == kNone ? s.first : s.second) = static_cast<std::uint32_t>(t);
        ++count[key];
      }
    std::vector<std::uint8_t> touched(m.triangles.size(), 0);
    std::size_t done = 0;
    for (const auto& [key, s] : sides) {
      if (count[key] != 2 || touched[s.first] || touched[s.second]) continue;
      const std::uint32_t a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key & 0xffffffffu);
      Triangle& t0 = m.triangles[s.first];
      Triangle& t1 = m.triangles[s.second];
      std::uint32_t c = kNone, d = kNone;
      for (std::uint32_t v : t0.v)
        if (v != a && v != b) c = v;
      for (std::uint32_t v : t1.v)
        if (v != a && v != b) d = v;
      if (c == kNone || d == kNone || c == d || count.count(edge_key(c, d)) > 0) continue;
      if (!(angle_at(c, a, b) + angle_at(d, a, b) > Real(kPi) + Real(1e-3))) continue;
      const Vec3 n0 = face_normal(m.positions, t0).normalized(), n1 = face_normal(m.positions, t1).normalized();
      if (!(n0.dot(n1) > Real(0.9))) continue;  // a crease: flipping would move the surface
      // Keep the winding: t0 runs a→b (or b→a); the new pair shares c–d.
      int k = 0;
      while (!(t0.v[k] == c)) ++k;
      const std::uint32_t next = t0.v[(k + 1) % 3], prev = t0.v[(k + 2) % 3];  // c → next → prev
      const Triangle f0{{c, next, d}}, f1{{c, d, prev}};
      if (!(face_normal(m.positions, f0).dot(n0) > 0 && face_normal(m.positions, f1).dot(n0) > 0)) continue;
      t0 = f0;
      t1 = f1;
      touched[s.first] = touched[s.second] = 1;
      count[edge_key(c, d)] = 2;
      ++done;
    }
    total += done;
    if (done == 0) break;
  }
  return total;
}

void relax_tangentially(TriangleMesh& m, int iterations, const std::function<void(Vec3&)>& project) {
  const Topology topo(m);
  const std::size_t n = m.positions.size();
  // Neighbours: all of them inside, the two along the boundary on it.
  std::vector<std::vector<std::uint32_t>> neighbours(n);
  for (const auto& [key, count] : topo.edge_faces) {
    const std::uint32_t a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key & 0xffffffffu);
    const bool along_boundary = count == 1;
    if (!topo.boundary[a] || along_boundary) neighbours[a].push_back(b);
    if (!topo.boundary[b] || along_boundary) neighbours[b].push_back(a);
  }
  std::vector<Vec3> normals, next(n);
  for (int it = 0; it < iterations; ++it) {
    compute_vertex_normals(m.positions, m.triangles, normals);
    for (std::size_t v = 0; v < n; ++v) {
      next[v] = m.positions[v];
      if (neighbours[v].empty() || (topo.boundary[v] && neighbours[v].size() != 2)) continue;
      Vec3 centroid = Vec3::Zero();
      for (std::uint32_t u : neighbours[v]) centroid += m.positions[u];
      Vec3 d = centroid / Real(neighbours[v].size()) - m.positions[v];
      if (topo.boundary[v]) {
        // Along the boundary only, and not at a corner: the outline keeps its shape.
        const Vec3 e0 = (m.positions[v] - m.positions[neighbours[v][0]]).normalized();
        const Vec3 e1 = (m.positions[neighbours[v][1]] - m.positions[v]).normalized();
        if (!(e0.dot(e1) > Real(0.85))) continue;
        const Vec3 t = (m.positions[neighbours[v][1]] - m.positions[neighbours[v][0]]).normalized();
        d = d.dot(t) * t;
      } else {
        d -= d.dot(normals[v]) * normals[v];
      }
      next[v] += Real(0.5) * d;
    }
    std::swap(m.positions, next);
    if (project)
      for (std::size_t v = 0; v < n; ++v)
        if (!topo.boundary[v]) project(m.positions[v]);
  }
}

}  // namespace clothsim::detail
