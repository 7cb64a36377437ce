// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "clothsim/clothsim.h"
#include "remesh.h"
#include "support/test_support.h"

using namespace clothsim;

TEST(Mesh, ValidationNamesTheProblem) {
  TriangleMesh m = test::make_square(3, 1, 0);
  EXPECT_TRUE(validate_mesh(m).ok());
  TriangleMesh empty;
  EXPECT_NE(validate_mesh(empty).message().find("no vertices"), std::string::npos);
  TriangleMesh nan = m;
  nan.positions[4].y() = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_NE(validate_mesh(nan).message().find("vertex 4"), std::string::npos);
  TriangleMesh inf = m;
  inf.positions[2].x() = std::numeric_limits<Real>::infinity();
  EXPECT_FALSE(validate_mesh(inf).ok());
  TriangleMesh range = m;
  range.triangles[1].v[2] = 99;
  EXPECT_NE(validate_mesh(range).message().find("triangle 1"), std::string::npos);
  TriangleMesh colors = m;
  colors.colors.resize(2);
  EXPECT_FALSE(validate_mesh(colors).ok());
}

TEST(Mesh, DropsDegenerateTriangles) {
  TriangleMesh m = test::make_square(3, 1, 0);
  const std::size_t before = m.triangles.size();
  m.triangles.push_back({{0, 0, 1}});  // repeated index
  m.positions.push_back(m.positions[0]);
  m.triangles.push_back({{0, static_cast<std::uint32_t>(m.positions.size() - 1), 1}});  // coincident vertices: zero area
  EXPECT_EQ(drop_degenerate_triangles(m), 2u);
  EXPECT_EQ(m.triangles.size(), before);
}

TEST(Mesh, NormalsOfAFlatSheetPointOneWay) {
  const TriangleMesh m = test::make_square(4, 1, 0);
  std::vector<Vec3> n;
  compute_vertex_normals(m.positions, m.triangles, n);
  for (const Vec3& v : n) EXPECT_NEAR(std::abs(v.y()), 1.0f, 1e-6f);
  for (const Vec3& v : n) EXPECT_NEAR(v.y(), n[0].y(), 1e-6f);
}

TEST(Mesh, UniqueEdgesOfAGrid) {
  const TriangleMesh m = test::make_square(3, 1, 0);  // 2×2 quads: 12 sides + 4 diagonals
  EXPECT_EQ(unique_edges(m.triangles).size(), 16u);
}

TEST(Mesh, VertexAdjacencyListsEachEdgeFromBothEnds) {
  const TriangleMesh m = test::make_square(3, 1, 0);
  const std::vector<Edge> edges = unique_edges(m.triangles);
  const VertexAdjacency adj = vertex_adjacency(edges, m.positions.size() + 1);  // one isolated vertex
  ASSERT_EQ(adj.begin.size(), m.positions.size() + 2);
  ASSERT_EQ(adj.neighbours.size(), 2 * edges.size());
  EXPECT_EQ(adj.begin.back() - adj.begin[m.positions.size()], 0u);
  std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
  for (std::uint32_t v = 0; v + 1 < adj.begin.size(); ++v)
    for (std::uint32_t k = adj.begin[v]; k < adj.begin[v + 1]; ++k) EXPECT_TRUE(seen.insert({v, adj.neighbours[k]}).second);
  for (const Edge& e : edges) {
    EXPECT_EQ(seen.count({e.a, e.b}), 1u);
    EXPECT_EQ(seen.count({e.b, e.a}), 1u);
  }
  EXPECT_EQ(adj.begin[5] - adj.begin[4], 6u);  // the centre of the 3×3 grid
}

TEST(SpatialIndex, ClosestPointMatchesBruteForce) {
  const Body body = test::make_cylinder_body(2, 0.2f);
  const TriangleBvh bvh(body.skin.mesh.positions, body.skin.mesh.triangles);
  std::srand(7);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p = Vec3::Random() * 0.6f + Vec3(0, 0.5f, 0);
    Real best = std::numeric_limits<Real>::infinity();
    for (const Triangle& t : body.skin.mesh.triangles) {
      Vec3 bary;
      const Vec3 q = closest_point_on_triangle(p, body.skin.mesh.positions[t.v[0]], body.skin.mesh.positions[t.v[1]],
                                               body.skin.mesh.positions[t.v[2]], bary);
      best = std::min(best, (q - p).norm());
    }
    const ClosestPoint cp = bvh.closest_point(p);
    ASSERT_TRUE(cp.found());
    EXPECT_NEAR(cp.distance, best, 1e-6f);
    EXPECT_NEAR(cp.barycentric.sum(), 1.0f, 1e-5f);
  }
  EXPECT_FALSE(bvh.closest_point(Vec3(0, 100, 0), 1.0f).found());
}

// The leaves bound four triangles at a time before the exact test: on a soup of big, tiny,
// sliver, collinear and zero-area triangles (leaves padded with repeats) it must still find the
// exact closest distance for points near, on and far from the triangles.
TEST(SpatialIndex, ClosestPointMatchesBruteForceOnDegenerateTriangleSoup) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<Real> u(-1, 1);
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;
  for (int i = 0; i < 301; ++i) {
    const Vec3 a(u(rng), u(rng), u(rng));
    const Real size = i % 3 == 0 ? Real(0.5) : (i % 3 == 1 ? Real(0.02) : Real(1e-4));
    Vec3 b = a + size * Vec3(u(rng), u(rng), u(rng)), c = a + size * Vec3(u(rng), u(rng), u(rng));
    if (i % 7 == 0) c = a + Real(0.5) * (b - a);                // collinear
    if (i % 11 == 0) b = c = a;                                 // a point
    if (i % 13 == 0) c = b + Real(1e-4) * Vec3(u(rng), 0, 0);   // sliver
    const auto base = static_cast<std::uint32_t>(positions.size());
    positions.insert(positions.end(), {a, b, c});
    triangles.push_back(Triangle{{base, base + 1, base + 2}});
  }
  const TriangleBvh bvh(positions, triangles);
  for (int i = 0; i < 2000; ++i) {
    Vec3 p(u(rng), u(rng), u(rng));
    if (i % 4 == 0) p *= 5;                                              // far
    if (i % 4 == 1) p = positions[static_cast<std::size_t>(i) % positions.size()];  // on a vertex
    Real best = std::numeric_limits<Real>::infinity();
    for (const Triangle& t : triangles) {
      Vec3 bary;
      best = std::min(best, (closest_point_on_triangle(p, positions[t.v[0]], positions[t.v[1]], positions[t.v[2]], bary) - p).norm());
    }
    const ClosestPoint cp = bvh.closest_point(p, std::numeric_limits<Real>::infinity(),
                                              static_cast<std::uint32_t>(i) % static_cast<std::uint32_t>(triangles.size()));
    ASSERT_TRUE(cp.found());
    ASSERT_NEAR(cp.distance, best, 1e-6f * (1 + best)) << "query " << i;
    ASSERT_NEAR((cp.point - p).norm(), cp.distance, 1e-5f);
  }
}

namespace {

// What the remeshing passes must keep: every edge on at most two triangles, the Euler
// characteristic, and the sheet's facing (the square faces ±y one way throughout).
struct SheetShape {
  std::size_t short_edges = 0, boundary_edges = 0;
  int most_faces_on_an_edge = 0;
  long euler = 0;
  bool one_facing = true;
  Real shortest = std::numeric_limits<Real>::infinity();
};

SheetShape shape_of(const TriangleMesh& m, Real min_length) {
  SheetShape out;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> faces;
  std::set<std::uint32_t> used;
  Real facing = 0;
  for (const Triangle& t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t.v[k], b = t.v[(k + 1) % 3];
      ++faces[{std::min(a, b), std::max(a, b)}];
      used.insert(a);
    }
    const Real ny = (m.positions[t.v[1]] - m.positions[t.v[0]]).cross(m.positions[t.v[2]] - m.positions[t.v[0]]).y();
    if (facing == 0) facing = ny;
    out.one_facing &= ny * facing > 0;
  }
  for (const auto& [e, n] : faces) {
    const Real len = (m.positions[e.first] - m.positions[e.second]).norm();
    out.shortest = std::min(out.shortest, len);
    out.short_edges += len < min_length;
    out.boundary_edges += n == 1;
    out.most_faces_on_an_edge = std::max(out.most_faces_on_an_edge, n);
  }
  out.euler = long(used.size()) - long(faces.size()) + long(m.triangles.size());
  return out;
}

}  // namespace

TEST(Remesh, ShortEdgesCollapseAndTheSheetStaysOneManifoldPiece) {
  TriangleMesh m = test::make_square(11, 1, 0);  // 10 cm cells
  // An interior vertex 2 mm from its neighbour, a boundary vertex 3 mm from the next one along
  // the edge, and an interior vertex 1 mm from a boundary one.
  m.positions[3 * 11 + 3] = m.positions[3 * 11 + 4] + Vec3(Real(-0.002), 0, 0);
  m.positions[5] = m.positions[6] + Vec3(Real(-0.003), 0, 0);
  m.positions[1 * 11 + 8] = m.positions[8] + Vec3(0, 0, Real(0.001));
  const Real min_length = Real(0.045);
  const SheetShape before = shape_of(m, min_length);
  ASSERT_EQ(before.short_edges, 3u);
  EXPECT_EQ(detail::collapse_short_edges(m, min_length), 3u);
  const SheetShape after = shape_of(m, min_length);
  EXPECT_EQ(after.short_edges, 0u);
  EXPECT_EQ(after.euler, 1);  // still a disc
  EXPECT_EQ(after.most_faces_on_an_edge, 2);
  EXPECT_TRUE(after.one_facing);
  EXPECT_EQ(m.positions.size(), 121u - 3u);  // the unused vertices are gone
  // The boundary stays on the square's sides.
  for (const Vec3& p : m.positions) EXPECT_LE(std::max(std::abs(p.x()), std::abs(p.z())), Real(0.5) + Real(1e-6));
}

TEST(Remesh, ATriangularHoleFromACollapseIsClosedAndThenCollapses) {
  TriangleMesh m = test::make_square(6, 1, 0);
  // A hole of three tiny edges: the triangle (7, 14, 8) removed and its corners drawn together.
  const auto removed = std::find_if(m.triangles.begin(), m.triangles.end(), [](const Triangle& t) {
    return t.v[0] == 7 && t.v[1] == 14 && t.v[2] == 8;
  });
  ASSERT_NE(removed, m.triangles.end());
  m.triangles.erase(removed);
  const Vec3 c = (m.positions[7] + m.positions[13] + m.positions[8]) / Real(3);
  for (std::uint32_t v : {7u, 14u, 8u}) m.positions[v] = c + Real(0.01) * (m.positions[v] - c);
  EXPECT_EQ(detail::fill_small_holes(m, Real(0.01)), 1u);
  const SheetShape closed = shape_of(m, 0);
  EXPECT_EQ(closed.euler, 1);
  EXPECT_EQ(closed.boundary_edges, 20u);  // the square's outline only
  EXPECT_GT(detail::collapse_short_edges(m, Real(0.05)), 0u);
  const SheetShape after = shape_of(m, Real(0.05));
  EXPECT_EQ(after.short_edges, 0u);
  EXPECT_EQ(after.euler, 1);
  EXPECT_TRUE(after.one_facing);
}

TEST(Remesh, AFlipTurnsTwoNeedlesIntoTwoFatTriangles) {
  TriangleMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 0, Real(-0.2)), Vec3(1, 0, Real(0.2))};
  m.triangles = {{{0, 1, 2}}, {{1, 0, 3}}};  // the long diagonal 0–1 shared
  const Real facing = (m.positions[1] - m.positions[0]).cross(m.positions[2] - m.positions[0]).y();
  EXPECT_EQ(detail::flip_to_delaunay(m), 1u);
  for (const Triangle& t : m.triangles) {
    EXPECT_TRUE(std::count(t.v, t.v + 3, 2u) == 1 && std::count(t.v, t.v + 3, 3u) == 1);  // both on 2–3
    EXPECT_GT((m.positions[t.v[1]] - m.positions[t.v[0]]).cross(m.positions[t.v[2]] - m.positions[t.v[0]]).y() * facing, 0);
  }
  EXPECT_EQ(detail::flip_to_delaunay(m), 0u);  // already Delaunay
}

TEST(Remesh, RelaxingEvensTheEdgesAndKeepsPointsOnTheSurfaceAndTheOutline) {
  TriangleMesh m = test::make_square(9, 1, 0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.04f, 0.04f);
  for (int r = 1; r < 8; ++r)
    for (int c = 1; c < 8; ++c) m.positions[std::size_t(r * 9 + c)] += Vec3(jitter(rng), 0, jitter(rng));
  const auto spread = [&] {
    std::vector<Real> len;
    for (const Edge& e : unique_edges(m.triangles)) len.push_back((m.positions[e.a] - m.positions[e.b]).norm());
    const auto [lo, hi] = std::minmax_element(len.begin(), len.end());
    return *hi / *lo;
  };
  const Real before = spread();
  // A bent surface to project onto: the points are lifted off it by the relaxing and put back.
  const auto project = [](Vec3& p) { p.y() = Real(0.1) * p.x() * p.x(); };
  for (Vec3& p : m.positions) project(p);
  detail::relax_tangentially(m, 6, project);
  EXPECT_LT(spread(), Real(0.8) * before);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const Vec3& p = m.positions[v];
    const bool outline = v < 9 || v >= 72 || v % 9 == 0 || v % 9 == 8;
    if (outline) {  // slides along its side (corners stay)
      EXPECT_NEAR(std::max(std::abs(p.x()), std::abs(p.z())), Real(0.5), 1e-6f) << v;
    } else {
      EXPECT_NEAR(p.y(), Real(0.1) * p.x() * p.x(), 1e-6f) << v;
    }
  }
}
