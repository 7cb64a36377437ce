// SPDX-License-Identifier: MIT
//
// Learned fine detail for a render mesh (render_detail.h).
#include <gtest/gtest.h>

#include <cmath>

#include "clothsim/clothsim.h"
#include "detail/render_features.h"
#include "scenes.h"

using namespace clothsim;

namespace {

// A vertical sheet in the x–y plane, `n` × `n` vertices over 1 m, hanging from its top row.
TriangleMesh vertical_sheet(int n) { return scenes::make_grid(n, n, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0)); }

// Its top row pinned to joint 0.
std::shared_ptr<const GarmentAsset> hanging_sheet(int n) {
  std::vector<Pin> pins;
  for (int c = 0; c < n; ++c) pins.push_back({static_cast<std::uint32_t>(c), 0});
  return build_cloth(vertical_sheet(n), pins).value();
}

// Joint 0 carried back and forth along x and z at different rates and turned about y: the sheet
// swings and folds.
void swing(double t, Pose& pose) {
  pose.joints.resize(1);
  pose.joints[0] = Transform(Eigen::Translation<Real, 3>(Real(0.25 * std::sin(2 * kPi * 0.8 * t)), 0, Real(0.15 * std::sin(2 * kPi * 1.3 * t)))) *
                   Transform(Eigen::AngleAxis<Real>(Real(0.6 * std::sin(2 * kPi * 0.5 * t)), Vec3::UnitY()));
}

GarmentSettings sheet_settings() {
  GarmentSettings s;
  s.substeps = 4;
  return s;
}

}  // namespace

TEST(RenderDetail, LearnedOnASwingingSheetItDrawsTheFineClothCloserThanTheEmbedding) {
  const auto coarse = hanging_sheet(7), fine = hanging_sheet(19);  // every third fine vertex is a coarse one
  const GarmentSettings s = sheet_settings();
  RenderDetailSettings learn;
  learn.frames = 150;
  const auto detail = train_render_detail(coarse, fine, s, swing, learn);
  ASSERT_TRUE(detail.ok()) << detail.message();
  EXPECT_EQ((*detail)->frames, 150);
  RenderMesh linear = RenderMesh::create(coarse, fine->mesh).value(), detailed = RenderMesh::create(coarse, fine->mesh).value();
  ASSERT_TRUE(detailed.set_detail(detail.value()).ok());
  // The same motion again, measured over the frames after the learned ones only.
  Garment gc = Garment::create(coarse, s).value();
  TrackedFineGarment gf = TrackedFineGarment::create(coarse, fine, s).value();
  Pose pose;
  double linear2 = 0, detail2 = 0;
  const int first = learn.skip_frames + learn.frames;
  for (int f = 0; f < first + 60; ++f) {
    swing(double(f + 1) / 60, pose);
    ASSERT_TRUE(gc.step(pose, Real(1.0 / 60)).ok());
    ASSERT_TRUE(gf.step(gc, pose, Real(1.0 / 60)).ok());
    if (f < first) continue;
    ASSERT_TRUE(linear.update(gc).ok());
    ASSERT_TRUE(detailed.update(gc).ok());
    for (std::size_t v = 0; v < fine->vertex_count(); ++v) {
      linear2 += (linear.positions()[v] - gf.positions()[v]).squaredNorm();
      detail2 += (detailed.positions()[v] - gf.positions()[v]).squaredNorm();
      ASSERT_NEAR(detailed.normals()[v].norm(), 1, 1e-5) << v;
    }
  }
  const double rms_linear = std::sqrt(linear2 / (60.0 * double(fine->vertex_count())));
  const double rms_detail = std::sqrt(detail2 / (60.0 * double(fine->vertex_count())));
  EXPECT_GT(rms_linear, 1e-4) << "the fine sheet must fold where the coarse one cannot, or this tests nothing";
  EXPECT_LT(rms_detail, 0.8 * rms_linear) << "linear " << rms_linear << " m, with detail " << rms_detail << " m";
}

TEST(RenderDetail, WhereTheFineClothIsTheCoarseOneItLearnsNothingAndDrawsTheGarmentExactly) {
  const auto coarse = hanging_sheet(9);
  const GarmentSettings s = sheet_settings();
  RenderDetailSettings learn;
  learn.frames = 30;
  const auto detail = train_render_detail(coarse, coarse, s, swing, learn);
  ASSERT_TRUE(detail.ok()) << detail.message();
  for (float w : (*detail)->weights) ASSERT_EQ(w, 0.0f);
  RenderMesh render = RenderMesh::create(coarse, coarse->mesh).value();
  ASSERT_TRUE(render.set_detail(detail.value()).ok());
  Garment g = Garment::create(coarse, s).value();
  Pose pose;
  for (int f = 0; f < 40; ++f) {
    swing(double(f + 1) / 60, pose);
    ASSERT_TRUE(g.step(pose, Real(1.0 / 60)).ok());
  }
  ASSERT_TRUE(render.update(g).ok());
  std::vector<Vec3> rule;
  compute_vertex_normals(g.positions(), coarse->mesh.triangles, rule);
  for (std::size_t v = 0; v < g.positions().size(); ++v) {
    EXPECT_EQ(render.positions()[v], g.positions()[v]) << v;
    EXPECT_EQ(render.normals()[v], rule[v]) << v << ": the render mesh's normals are the one smooth-normal rule";
  }
}

TEST(RenderDetail, ATornCoarseMeshOrWildWeightsMoveNoVertexFartherThanAnEdge) {
  const auto coarse = hanging_sheet(9);
  const TriangleMesh fine = vertical_sheet(17);
  auto trainer = RenderDetailTrainer::create(coarse, fine);
  ASSERT_TRUE(trainer.ok()) << trainer.message();
  Garment g = Garment::create(coarse, sheet_settings()).value();
  Pose pose;
  swing(0.1, pose);
  ASSERT_TRUE(g.step(pose, Real(1.0 / 60)).ok());
  RenderMesh linear = RenderMesh::create(coarse, fine).value();
  ASSERT_TRUE(linear.update(g).ok());
  ASSERT_TRUE(trainer->add_frame(g, linear.positions()).ok());
  auto learned = trainer->finish();
  ASSERT_TRUE(learned.ok());
  RenderDetail wild = *learned.value();
  for (std::size_t k = 0; k < wild.weights.size(); ++k) wild.weights[k] = k % 7 == 0 ? NAN : 1e6f;
  RenderMesh render = RenderMesh::create(coarse, fine).value();
  ASSERT_TRUE(render.set_detail(std::make_shared<const RenderDetail>(wild)).ok());
  // Tear the sheet: every particle moved far and at random.
  std::vector<Vec3> torn(g.positions().begin(), g.positions().end());
  for (std::size_t p = 0; p < torn.size(); ++p) torn[p] += Vec3(Real(std::sin(3.1 * double(p))), Real(std::cos(1.7 * double(p))), 0);
  ASSERT_TRUE(g.set_positions(Span<const Vec3>(torn)).ok());
  ASSERT_TRUE(render.update(g).ok());
  ASSERT_TRUE(linear.update(g).ok());
  const Real edge = Real(1) / 8;  // the coarse sheet's longest rest edge is its diagonal: √2 / 8
  for (std::size_t v = 0; v < render.vertex_count(); ++v) {
    ASSERT_TRUE(render.positions()[v].allFinite()) << v;
    EXPECT_LE((render.positions()[v] - linear.positions()[v]).norm(), std::sqrt(Real(2)) * edge * Real(1.0001)) << v;
    ASSERT_TRUE(render.normals()[v].allFinite()) << v;
  }
}

TEST(RenderDetail, SmoothNormalsWithoutAllocationAreTheBindTimeRule) {
  TriangleMesh sheet = vertical_sheet(13);
  for (std::size_t v = 0; v < sheet.positions.size(); ++v) sheet.positions[v].z() = Real(0.05 * std::sin(1.3 * double(v)));
  std::vector<Vec3> rule, faces(sheet.triangles.size()), normals(sheet.positions.size());
  compute_vertex_normals(sheet.positions, sheet.triangles, rule);
  const detail::Groups around = detail::triangles_around_vertices(sheet.triangles, sheet.positions.size());
  detail::smooth_normals(sheet.positions, sheet.triangles, Span<const std::uint32_t>(around.begin), Span<const std::uint32_t>(around.values),
                         Span<Vec3>(faces), Span<Vec3>(normals));
  for (std::size_t v = 0; v < rule.size(); ++v) EXPECT_EQ(normals[v], rule[v]) << v;
}

TEST(RenderDetail, BadInputIsAnErrorWithAReason) {
  const auto coarse = hanging_sheet(9), other = hanging_sheet(5);
  const TriangleMesh fine = vertical_sheet(17);
  auto trainer = RenderDetailTrainer::create(coarse, fine);
  ASSERT_TRUE(trainer.ok());
  EXPECT_FALSE(trainer->finish().ok()) << "no frame";
  Garment g = Garment::create(coarse).value(), g_other = Garment::create(other).value();
  Pose pose;
  swing(0.1, pose);
  ASSERT_TRUE(g.step(pose, Real(1.0 / 60)).ok());
  ASSERT_TRUE(g_other.step(pose, Real(1.0 / 60)).ok());
  std::vector<Vec3> positions(fine.positions);
  EXPECT_FALSE(trainer->add_frame(g_other, positions).ok()) << "another asset";
  EXPECT_FALSE(trainer->add_frame(g, Span<const Vec3>(positions.data(), 3)).ok()) << "a wrong count";
  positions[5].x() = NAN;
  const Status nan = trainer->add_frame(g, positions);
  EXPECT_FALSE(nan.ok());
  EXPECT_NE(nan.message().find("not finite"), std::string::npos) << nan.message();
  positions[5].x() = 0;
  ASSERT_TRUE(trainer->add_frame(g, positions).ok());
  EXPECT_FALSE(trainer->finish(-1).ok());
  EXPECT_FALSE(trainer->finish(NAN).ok());
  const auto detail = trainer->finish();
  ASSERT_TRUE(detail.ok());

  // A detail for another render mesh, or for the other drawing.
  RenderMesh coarser = RenderMesh::create(coarse, vertical_sheet(9)).value();
  const Status wrong = coarser.set_detail(detail.value());
  EXPECT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("another embedding"), std::string::npos) << wrong.message();
  RenderMeshSettings curved;
  curved.curved = true;
  RenderMesh round = RenderMesh::create(coarse, fine, curved).value();
  EXPECT_FALSE(round.set_detail(detail.value()).ok());
  RenderMesh flat = RenderMesh::create(coarse, fine).value();
  EXPECT_TRUE(flat.set_detail(detail.value()).ok());
  EXPECT_TRUE(flat.set_detail(nullptr).ok()) << "null removes it";

  RenderDetailSettings none;
  none.frames = 0;
  EXPECT_FALSE(train_render_detail(coarse, coarse, {}, swing, none).ok());
  EXPECT_FALSE(train_render_detail(coarse, coarse, {}, nullptr).ok());
  EXPECT_FALSE(train_render_detail(nullptr, coarse, {}, swing).ok());
  EXPECT_FALSE(RenderDetailTrainer::create(nullptr, fine).ok());
  EXPECT_FALSE(TrackedFineGarment::create(coarse, nullptr, {}).ok());
}
