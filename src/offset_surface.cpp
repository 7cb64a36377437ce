// SPDX-License-Identifier: MIT
#include "offset_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "clothsim/winding_number.h"
#include "detail/union_find.h"
#include "remesh.h"

namespace clothsim::detail {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

std::uint8_t dominant_arm(const Body& body, const OffsetSurfaceSpec& spec, std::uint32_t vertex) {
  const SkinWeights& w = body.skin.weights[vertex];
  const std::size_t d = static_cast<std::size_t>(std::max_element(w.weights.begin(), w.weights.end()) - w.weights.begin());
  return w.joints[d] < spec.arm_side.size() ? spec.arm_side[w.joints[d]] : 0;
}

// The skin the garment is offset from (without the arms when the spec ignores them).
struct SkinField {
  std::vector<Triangle> triangles;
  TriangleBvh bvh;

  SkinField(const Body& body, const OffsetSurfaceSpec& spec) {
    const TriangleMesh& mesh = body.skin.mesh;
    for (const Triangle& t : mesh.triangles)
      if (!spec.ignore_arms || !dominant_arm(body, spec, t.v[0]) || !dominant_arm(body, spec, t.v[1]) || !dominant_arm(body, spec, t.v[2]))
        triangles.push_back(t);
    bvh = TriangleBvh(mesh.positions, triangles);
  }
};

struct Grid {
  int n[3] = {0, 0, 0};
  Vec3 origin = Vec3::Zero();
  Real h = 0;
  std::size_t node(int i, int j, int k) const { return (std::size_t(k) * std::size_t(n[1]) + std::size_t(j)) * std::size_t(n[0]) + std::size_t(i); }
  std::size_t cell(int i, int j, int k) const {
    return (std::size_t(k) * std::size_t(n[1] - 1) + std::size_t(j)) * std::size_t(n[0] - 1) + std::size_t(i);
  }
  Vec3 at(int i, int j, int k) const { return origin + h * Vec3(Real(i), Real(j), Real(k)); }
  std::size_t nodes() const { return std::size_t(n[0]) * std::size_t(n[1]) * std::size_t(n[2]); }
};

// f = signed distance to the skin − wanted offset at every node (the search stops a few cells
// out), signed: with an unsigned distance a tight offset thinner than a cell would let the
// outside leak into the body between nodes. The sign is the skin's winding number, not the
// smooth normal at the closest point: on a body of overlapping parts the closest point inside
// one part is often a buried face of another, whose normal says "outside" and grew an inner
// sheet (on the mannequin, 289 of the t-shirt's 1430 vertices inside the body, 97 mm deep; 13
// and 9 mm with the winding number, at about twice the t-shirt's bind time).
std::vector<Real> sample(const Grid& g, const SkinField& skin, const OffsetSurfaceSpec& spec) {
  const Real far = spec.max_offset + 3 * g.h;
  std::vector<Real> f(g.nodes(), far);
  const WindingNumber winding(skin.bvh.positions(), skin.triangles);
  std::uint32_t hint = kNone;
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const Vec3 p = g.at(i, j, k);
        const ClosestPoint cp = skin.bvh.closest_point(p, far, hint);
        const bool inside = winding.at(p) > Real(0.5);
        if (!cp.found()) {
          if (inside) f[g.node(i, j, k)] = -far;
          continue;
        }
        hint = cp.triangle;
        f[g.node(i, j, k)] = inside ? -cp.distance - spec.offset(p) : cp.distance - spec.offset(p);
      }
  return f;
}

// Outside is what the grid's boundary reaches through nodes with f > 0; any other node with
// f > 0 is a pocket inside the body (between overlapping parts) and becomes inside.
void fill_pockets(const Grid& g, std::vector<Real>& f) {
  std::vector<std::uint8_t> outside(f.size(), 0);
  std::vector<std::size_t> stack;
  const auto visit = [&](int i, int j, int k) {
    if (i < 0 || j < 0 || k < 0 || i >= g.n[0] || j >= g.n[1] || k >= g.n[2]) return;
    const std::size_t id = g.node(i, j, k);
    if (outside[id] || !(f[id] > 0)) return;
    outside[id] = 1;
    stack.push_back(id);
  };
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i)
        if (i == 0 || j == 0 || k == 0 || i == g.n[0] - 1 || j == g.n[1] - 1 || k == g.n[2] - 1) visit(i, j, k);
  while (!stack.empty()) {
    const std::size_t id = stack.back();
    stack.pop_back();
    const int i = static_cast<int>(id % std::size_t(g.n[0]));
    const int j = static_cast<int>((id / std::size_t(g.n[0])) % std::size_t(g.n[1]));
    const int k = static_cast<int>(id / (std::size_t(g.n[0]) * std::size_t(g.n[1])));
    visit(i - 1, j, k), visit(i + 1, j, k), visit(i, j - 1, k), visit(i, j + 1, k), visit(i, j, k - 1), visit(i, j, k + 1);
  }
  for (std::size_t id = 0; id < f.size(); ++id)
    if (f[id] > 0 && !outside[id]) f[id] = -g.h;
}

// Surface nets: one vertex per crossed cell at the mean of its edges' crossings, one quad per
// crossed grid edge joining the four cells around it, facing the outside.
TriangleMesh surface_nets(const Grid& g, const std::vector<Real>& f) {
  TriangleMesh m;
  std::vector<std::uint32_t> vertex((std::size_t(g.n[0]) - 1) * (std::size_t(g.n[1]) - 1) * (std::size_t(g.n[2]) - 1), kNone);
  for (int k = 0; k + 1 < g.n[2]; ++k)
    for (int j = 0; j + 1 < g.n[1]; ++j)
      for (int i = 0; i + 1 < g.n[0]; ++i) {
        Real v[8];
        int inside = 0;
        for (int c = 0; c < 8; ++c) {
          v[c] = f[g.node(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))];
          inside += v[c] <= 0;
        }
        if (inside == 0 || inside == 8) continue;
        Vec3 sum = Vec3::Zero();
        int count = 0;
        for (int c = 0; c < 8; ++c)
          for (int bit = 1; bit < 8; bit <<= 1) {
            const int d = c | bit;
            if (d == c || (v[c] <= 0) == (v[d] <= 0)) continue;
            const Real t = v[c] / (v[c] - v[d]);
            const Vec3 a(Real(c & 1), Real((c >> 1) & 1), Real((c >> 2) & 1)), b(Real(d & 1), Real((d >> 1) & 1), Real((d >> 2) & 1));
            sum += a + t * (b - a);
            ++count;
          }
        vertex[g.cell(i, j, k)] = static_cast<std::uint32_t>(m.positions.size());
        m.positions.push_back(g.at(i, j, k) + g.h * (sum / Real(count)));
      }
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    int at[3];
    for (at[2] = 0; at[2] < g.n[2]; ++at[2])
      for (at[1] = 0; at[1] < g.n[1]; ++at[1])
        for (at[0] = 0; at[0] < g.n[0]; ++at[0]) {
          if (at[axis] + 1 >= g.n[axis] || at[u] < 1 || at[w] < 1 || at[u] + 1 >= g.n[u] || at[w] + 1 >= g.n[w]) continue;
          int next[3] = {at[0], at[1], at[2]};
          ++next[axis];
          const bool in0 = f[g.node(at[0], at[1], at[2])] <= 0, in1 = f[g.node(next[0], next[1], next[2])] <= 0;
          if (in0 == in1) continue;
          std::uint32_t q[4];
          const int du[4] = {-1, 0, 0, -1}, dw[4] = {-1, -1, 0, 0};
          for (int c = 0; c < 4; ++c) {
            int cell[3] = {at[0], at[1], at[2]};
            cell[u] += du[c];
            cell[w] += dw[c];
            q[c] = vertex[g.cell(cell[0], cell[1], cell[2])];
          }
          if (!in0) std::swap(q[1], q[3]);  // face the outside: +axis when the inside is behind
          m.triangles.push_back({{q[0], q[1], q[2]}});
          m.triangles.push_back({{q[0], q[2], q[3]}});
        }
  }
  return m;
}

// Moves p onto the wanted offset along its direction from the skin, when that is a small move
// (the grid's estimate is good except at creases, which projection would pinch). Returns the
// closest skin point (not found: p is far from the skin and stays).
ClosestPoint onto_offset(Vec3& p, const SkinField& skin, const OffsetSurfaceSpec& spec) {
  const ClosestPoint cp = skin.bvh.closest_point(p, spec.max_offset + 4 * spec.spacing);
  if (!cp.found()) return cp;
  const Vec3 d = p - cp.point;
  const Real len = d.norm();
  const Vec3 target = cp.point + spec.offset(p) * (len > 0 ? Vec3(d / len) : Vec3::UnitY());
  if ((target - p).norm() < Real(0.5) * spec.spacing) p = target;
  return cp;
}

// Per vertex: moved onto the wanted offset, and the arm (1 + side) or 0 its closest skin belongs to.
std::vector<std::uint8_t> project(TriangleMesh& m, const Body& body, const SkinField& skin, const OffsetSurfaceSpec& spec) {
  std::vector<std::uint8_t> arm(m.positions.size(), 0);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const ClosestPoint cp = onto_offset(m.positions[v], skin, spec);
    if (!cp.found()) continue;
    const Triangle& t = skin.triangles[cp.triangle];
    const int corner = static_cast<int>(std::max_element(cp.barycentric.data(), cp.barycentric.data() + 3) - cp.barycentric.data());
    arm[v] = dominant_arm(body, spec, t.v[corner]);
  }
  return arm;
}

// Clips the mesh by a plane (keeps (p − point)·n <= 0 where the plane applies), splitting the
// triangles it crosses. Vertices within a third of a cell of it are first moved onto it, so that
// the cut leaves no slivers.
void cut(TriangleMesh& m, std::vector<std::uint8_t>& arm, const CutPlane& plane, Real spacing) {
  const auto applies = [&](std::uint32_t v) { return plane.side < 0 || arm[v] == 1 + plane.side; };
  std::vector<Real> s(m.positions.size());
  for (std::size_t v = 0; v < s.size(); ++v) {
    s[v] = (m.positions[v] - plane.point).dot(plane.normal);
    if (applies(static_cast<std::uint32_t>(v)) && std::abs(s[v]) < spacing / 3) {
      m.positions[v] -= s[v] * plane.normal;
      s[v] = 0;
    }
  }
  std::unordered_map<std::uint64_t, std::uint32_t> split;
  const auto crossing = [&](std::uint32_t a, std::uint32_t b) {
    const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
    auto it = split.find(key);
    if (it != split.end()) return it->second;
    const Real t = s[a] / (s[a] - s[b]);
    const std::uint32_t id = static_cast<std::uint32_t>(m.positions.size());
    m.positions.push_back(m.positions[a] + t * (m.positions[b] - m.positions[a]));
    arm.push_back(arm[a]);
    s.push_back(0);
    split.emplace(key, id);
    return id;
  };
  std::vector<Triangle> kept;
  kept.reserve(m.triangles.size());
  for (const Triangle& t : m.triangles) {
    if (!applies(t.v[0]) && !applies(t.v[1]) && !applies(t.v[2])) {
      kept.push_back(t);
      continue;
    }
    std::uint32_t poly[4];
    int count = 0;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t.v[k], b = t.v[(k + 1) % 3];
      if (s[a] <= 0) poly[count++] = a;
      if ((s[a] < 0 && s[b] > 0) || (s[a] > 0 && s[b] < 0)) poly[count++] = crossing(a, b);
    }
    for (int k = 1; k + 1 < count; ++k) kept.push_back({{poly[0], poly[k], poly[k + 1]}});
  }
  m.triangles = std::move(kept);
}

// Keeps the piece nearest `seed` (without slivers), and only its vertices.
void keep_piece(TriangleMesh& m, const Vec3& seed, Real min_area) {
  std::vector<Triangle> tris;
  for (const Triangle& t : m.triangles) {
    const Vec3 e1 = m.positions[t.v[1]] - m.positions[t.v[0]], e2 = m.positions[t.v[2]] - m.positions[t.v[0]];
    if (Real(0.5) * e1.cross(e2).norm() < min_area) continue;
    tris.push_back(t);
  }
  UnionFind pieces(m.positions.size());
  for (const Triangle& t : tris) pieces.join(t);
  std::uint32_t best = kNone;
  Real best_d = std::numeric_limits<Real>::infinity();
  for (const Triangle& t : tris)
    for (std::uint32_t v : t.v)
      if ((m.positions[v] - seed).squaredNorm() < best_d) {
        best_d = (m.positions[v] - seed).squaredNorm();
        best = v;
      }
  TriangleMesh out;
  if (best == kNone) {
    m = out;
    return;
  }
  const std::uint32_t root = pieces.root(best);
  std::vector<std::uint32_t> remap(m.positions.size(), kNone);
  for (const Triangle& t : tris) {
    if (pieces.root(t.v[0]) != root) continue;
    Triangle nt;
    for (int k = 0; k < 3; ++k) {
      if (remap[t.v[k]] == kNone) {
        remap[t.v[k]] = static_cast<std::uint32_t>(out.positions.size());
        out.positions.push_back(m.positions[t.v[k]]);
      }
      nt.v[k] = remap[t.v[k]];
    }
    out.triangles.push_back(nt);
  }
  m = std::move(out);
}

}  // namespace

Result<TriangleMesh> offset_surface(const Body& body, const OffsetSurfaceSpec& spec) {
  if (!(spec.spacing > 0) || !spec.offset || !(spec.max_offset > 0) || spec.box.empty())
    return make_error(ErrorCode::kInvalidArgument, "offset surface: needs a box, a spacing and an offset");
  Grid g;
  g.h = spec.spacing;
  const Real margin = spec.max_offset + 3 * g.h;
  g.origin = spec.box.min - Vec3::Constant(margin);
  const Vec3 extent = spec.box.extent() + Vec3::Constant(2 * margin);
  for (int a = 0; a < 3; ++a) g.n[a] = 2 + static_cast<int>(std::ceil(extent[a] / g.h));
  if (double(g.n[0]) * g.n[1] * g.n[2] > 2e7)
    return make_error(ErrorCode::kInvalidArgument, "offset surface: the grid would have over 2e7 nodes (spacing too fine for the body)");
  const SkinField skin(body, spec);
  std::vector<Real> f = sample(g, skin, spec);
  fill_pockets(g, f);
  TriangleMesh m = surface_nets(g, f);
  std::vector<std::uint8_t> arm = project(m, body, skin, spec);
  for (const CutPlane& plane : spec.cuts) cut(m, arm, plane, spec.spacing);
  keep_piece(m, spec.seed, Real(0.01) * spec.spacing * spec.spacing);
  // Even edges: the cuts and the grid leave some far shorter than the spacing.
  collapse_short_edges(m, Real(0.45) * spec.spacing);
  flip_to_delaunay(m);
  relax_tangentially(m, 4, [&](Vec3& p) { onto_offset(p, skin, spec); });
  collapse_short_edges(m, Real(0.45) * spec.spacing);
  flip_to_delaunay(m);
  if (m.triangles.empty()) return make_error(ErrorCode::kInvalidArgument, "offset surface: nothing of the skin is inside the garment's cuts");
  return m;
}

}  // namespace clothsim::detail
