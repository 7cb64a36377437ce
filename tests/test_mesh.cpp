// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "clothsim/clothsim.h"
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
