// SPDX-License-Identifier: MIT
//
// A render mesh driven by the simulated one (render_mesh.h).
#include <gtest/gtest.h>

#include "clothsim/clothsim.h"
#include "scenes.h"

using namespace clothsim;

namespace {

// A vertical sheet in the x–y plane, `n` × `n` vertices over 1 m, hanging from its top row.
TriangleMesh vertical_sheet(int n) {
  return scenes::make_grid(n, n, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0));
}

std::shared_ptr<const GarmentAsset> hanging_sheet(int n) {
  std::vector<Pin> pins;
  for (int c = 0; c < n; ++c) pins.push_back({static_cast<std::uint32_t>(c), kWorldJoint});
  return build_cloth(vertical_sheet(n), pins).value();
}

Garment stepped(const std::shared_ptr<const GarmentAsset>& asset, int frames, const Vec3& gravity = Vec3(0, Real(-9.81), 0)) {
  GarmentSettings s;
  s.gravity = gravity;
  Garment g = Garment::create(asset, s).value();
  for (int f = 0; f < frames; ++f) EXPECT_TRUE(g.step(Pose{}, Real(1.0 / 60.0)).ok());
  return g;
}

}  // namespace

TEST(RenderMesh, AMeshIdenticalToTheSimulatedOneReproducesIt) {
  const auto asset = hanging_sheet(9);
  // Sideways gravity swings the sheet out of its plane: positions and normals both move.
  const Garment g = stepped(asset, 40, Vec3(0, Real(-9.81), Real(3)));
  RenderMesh render = RenderMesh::create(asset, asset->mesh).value();
  ASSERT_TRUE(render.update(g).ok());
  ASSERT_EQ(render.vertex_count(), g.positions().size());
  for (std::size_t v = 0; v < render.vertex_count(); ++v) {
    EXPECT_EQ(render.positions()[v], g.positions()[v]) << v;
    EXPECT_LT((render.normals()[v] - g.normals()[v]).norm(), 1e-6f) << v;
  }
}

TEST(RenderMesh, ASubdividedFlatClothEmbeddedInItsCoarseVersionStaysFlat) {
  const auto asset = hanging_sheet(9);  // gravity in the sheet's plane: it swings, and stays in it
  const Garment g = stepped(asset, 60, Vec3(Real(5), Real(-9.81), 0));
  const TriangleMesh fine = vertical_sheet(33);  // every fourth fine vertex is a coarse one
  RenderMesh render = RenderMesh::create(asset, fine).value();
  ASSERT_TRUE(render.update(g).ok());
  for (std::size_t v = 0; v < render.vertex_count(); ++v) {
    EXPECT_NEAR(render.positions()[v].z(), 0, 1e-6f) << v;
    EXPECT_NEAR(render.normals()[v].norm(), 1, 1e-6f) << v;
    EXPECT_GT(std::abs(render.normals()[v].z()), 1 - 1e-6f) << v;
  }
  // The fine vertices on coarse ones follow them; the bottom corner has swung sideways.
  const std::size_t fine_corner = 33 * 33 - 1, coarse_corner = 9 * 9 - 1;
  EXPECT_LT((render.positions()[fine_corner] - g.positions()[coarse_corner]).norm(), 1e-6f);
  EXPECT_GT(render.positions()[fine_corner].x(), fine.positions[fine_corner].x() + Real(0.001));
}

TEST(RenderMesh, AnOffsetAlongTheNormalIsKept) {
  const auto asset = hanging_sheet(9);
  const Garment g = stepped(asset, 40, Vec3(0, Real(-9.81), Real(3)));
  TriangleMesh shell = asset->mesh;
  std::vector<Vec3> n;
  compute_vertex_normals(shell.positions, shell.triangles, n);
  for (std::size_t v = 0; v < shell.positions.size(); ++v) shell.positions[v] += Real(0.01) * n[v];
  RenderMesh render = RenderMesh::create(asset, shell).value();
  ASSERT_TRUE(render.update(g).ok());
  for (std::size_t v = 0; v < render.vertex_count(); ++v)
    EXPECT_LT((render.positions()[v] - (g.positions()[v] + Real(0.01) * g.normals()[v])).norm(), 1e-6f) << v;
}

TEST(RenderMesh, BadInputIsAnErrorWithAReason) {
  const auto asset = hanging_sheet(5);
  TriangleMesh far = asset->mesh;
  for (Vec3& p : far.positions) p.z() += 5;
  const Result<RenderMesh> refused = RenderMesh::create(asset, far);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("vertex 0"), std::string::npos) << refused.message();
  EXPECT_FALSE(RenderMesh::create(asset, TriangleMesh{}).ok());
  EXPECT_FALSE(RenderMesh::create(nullptr, asset->mesh).ok());
  RenderMeshSettings negative;
  negative.max_distance = -1;
  EXPECT_FALSE(RenderMesh::create(asset, asset->mesh, negative).ok());
  RenderMesh render = RenderMesh::create(asset, asset->mesh).value();
  const Garment other = stepped(hanging_sheet(5), 1);
  EXPECT_FALSE(render.update(other).ok());
  float small[3];
  EXPECT_FALSE(render.copy_positions(small, 12, sizeof(small)).ok());
}

// simplify_mesh makes the coarse mesh a fine garment is simulated as (--sim-vertices).
TEST(Simplify, AFlatSheetBecomesAboutTheAskedVerticesStaysFlatAndKeepsItsOutline) {
  const TriangleMesh fine = vertical_sheet(41);
  SimplifySettings settings;
  settings.target_vertices = 300;
  const Result<TriangleMesh> coarse = simplify_mesh(fine, settings);
  ASSERT_TRUE(coarse) << coarse.message();
  EXPECT_NEAR(double(coarse->positions.size()), 300.0, 300.0 * 0.1);
  EXPECT_TRUE(validate_mesh(*coarse));
  for (const Vec3& p : coarse->positions) {
    EXPECT_NEAR(p.z(), 0, 1e-6f);  // on the input's surface
    EXPECT_GE(p.x(), -1e-3f);  // boundary relaxation slides along the outline, within a millimetre
    EXPECT_LE(p.x(), 1 + 1e-3f);
  }
  for (const Triangle& t : coarse->triangles) {  // no triangle flipped: all face the input's way
    const Vec3 n = (coarse->positions[t.v[1]] - coarse->positions[t.v[0]]).cross(coarse->positions[t.v[2]] - coarse->positions[t.v[0]]);
    EXPECT_LT(n.z(), 0) << "flipped";
  }
  const std::vector<std::vector<std::uint32_t>> loops = boundary_loops(*coarse);
  ASSERT_EQ(loops.size(), 1u);  // one outline, no hole opened
  // Corners are cut by at most about one coarse edge (measured 1.4–3.1 cm; edges about 6 cm).
  for (const Vec3& corner : {Vec3(0, 1, 0), Vec3(1, 1, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)}) {
    Real nearest = 1;
    for (const Vec3& p : coarse->positions) nearest = std::min(nearest, (p - corner).norm());
    EXPECT_LT(nearest, Real(0.05));
  }
  // A render mesh of the fine sheet embeds in it.
  EXPECT_TRUE(embed_render_mesh(*build_cloth(*coarse, {{0, kWorldJoint}}).value(), fine));
  SimplifySettings bad;
  bad.target_vertices = 3;
  EXPECT_FALSE(simplify_mesh(fine, bad));
  settings.target_vertices = 5000;
  EXPECT_EQ(simplify_mesh(fine, settings)->positions.size(), fine.positions.size());
}
