// SPDX-License-Identifier: MIT
//
// Self-collision: a sheet dropped onto another stays above it, the s4-pile crosses itself far
// less, a cloth that never touches itself is not changed by it, the intersection metric against
// hand-made cases, determinism and bad settings.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>

#include "clothsim/clothsim.h"
#include "scenes.h"

using namespace clothsim;

namespace {

// Two horizontal 0.4 m sheets of 12 x 12 vertices, the lower at y = 0 pinned along its border
// (a trampoline), the upper `gap` above it and free, so it falls onto the lower one.
std::shared_ptr<const GarmentAsset> two_sheets(Real gap) {
  const TriangleMesh lower = scenes::make_grid(12, 12, Vec3(-0.2f, 0, -0.2f), Vec3(0.4f, 0, 0), Vec3(0, 0, 0.4f));
  const TriangleMesh upper = scenes::make_grid(12, 12, Vec3(-0.18f, gap, -0.18f), Vec3(0.36f, 0, 0), Vec3(0, 0, 0.36f));
  TriangleMesh both = lower;
  const auto offset = static_cast<std::uint32_t>(lower.positions.size());
  both.positions.insert(both.positions.end(), upper.positions.begin(), upper.positions.end());
  for (Triangle t : upper.triangles) {
    for (std::uint32_t& v : t.v) v += offset;
    both.triangles.push_back(t);
  }
  std::vector<Pin> pins;
  for (std::uint32_t r = 0; r < 12; ++r)
    for (std::uint32_t c = 0; c < 12; ++c)
      if (r == 0 || c == 0 || r == 11 || c == 11) pins.push_back(Pin{r * 12 + c, kWorldJoint});
  BuildSettings b;
  b.springs.total_mass = 0.2f;
  Result<std::shared_ptr<const GarmentAsset>> asset = build_cloth(both, pins, b);
  EXPECT_TRUE(asset.ok()) << asset.message();
  return asset.value();
}

struct DropResult {
  std::size_t worst_intersections = 0;
  Real lowest_gap = std::numeric_limits<Real>::infinity();  // upper sheet's lowest vertex above the lower's highest below it
  std::uint64_t hash = 0;
  std::uint32_t runs = 0;  // substeps self-collision ran on
};

// Steps the sheets for `frames`; the gap is measured between the sheets' centres (the upper's
// lowest vertex near the middle minus the lower's height there).
DropResult drop(const std::shared_ptr<const GarmentAsset>& asset, bool self_collision, int frames, Integrator integrator,
                int interval = 1, int clear_interval = 4) {
  GarmentSettings s;
  s.integrator = integrator;
  s.substeps = 4;
  s.self_collision.enabled = self_collision;
  s.self_collision.substep_interval = interval;
  s.self_collision.clear_interval = clear_interval;
  Result<Garment> g = Garment::create(asset, s);
  EXPECT_TRUE(g.ok()) << g.message();
  Pose pose;
  DropResult out;
  for (int f = 0; f < frames; ++f) {
    EXPECT_TRUE(g->step(pose, Real(1) / 60).ok());
    out.runs += g->stats().self_runs;
    out.worst_intersections = std::max(out.worst_intersections, self_intersections(*g));
    const Span<const Vec3> x = g->positions();
    // Vertex (5, 5) of each sheet: a centre vertex of both grids.
    out.lowest_gap = std::min(out.lowest_gap, x[144 + 5 * 12 + 5].y() - x[5 * 12 + 5].y());
  }
  out.hash = hash_positions(g->positions());
  return out;
}

}  // namespace

TEST(SelfIntersections, CountsCrossingPairsOnly) {
  // Two triangles crossing like a plus sign, one touching at a corner, one sharing a vertex.
  const std::vector<Vec3> x = {{-1, 0, 0}, {1, 0, 0}, {0, 0, 1},    // 0: flat at y = 0
                               {0, -1, 0.5f}, {0, 1, 0.5f}, {0, 0, -1},  // 1: through 0's middle
                               {3, 0, 0}, {4, 0, 0}, {3, 0, 1},     // 2: far away
                               {1, 0, 0}, {1, 1, 0}, {1, 0, 1}};    // 3: touches 0 at (1, 0, 0)
  const std::vector<Triangle> crossing = {{{0, 1, 2}}, {{3, 4, 5}}};
  EXPECT_EQ(self_intersections(x, crossing), 1u);
  const std::vector<std::array<std::uint32_t, 2>> pairs = self_intersecting_pairs(x, crossing);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0], (std::array<std::uint32_t, 2>{0, 1}));
  const std::vector<Triangle> apart = {{{0, 1, 2}}, {{6, 7, 8}}};
  EXPECT_EQ(self_intersections(x, apart), 0u);
  const std::vector<Triangle> touching = {{{0, 1, 2}}, {{9, 10, 11}}};
  EXPECT_EQ(self_intersections(x, touching), 0u);
  const std::vector<Triangle> sharing = {{{0, 1, 2}}, {{3, 4, 0}}};  // shares vertex 0: never counted
  EXPECT_EQ(self_intersections(x, sharing), 0u);
  const std::vector<Vec3> bad = {{0, 0, 0}, {1, 0, 0}, {0, std::numeric_limits<Real>::quiet_NaN(), 0}};
  EXPECT_EQ(self_intersections(bad, std::vector<Triangle>{{{0, 1, 2}}}), 0u);
}

TEST(SelfCollision, ASheetDroppedOnAnotherStaysAboveItForEveryIntegrator) {
  const auto asset = two_sheets(0.03f);
  const DropResult off = drop(asset, false, 60, Integrator::kXpbd);
  EXPECT_LT(off.lowest_gap, 0) << "without self-collision the upper sheet should fall through the lower";
  EXPECT_GT(off.worst_intersections, 0u);
  for (Integrator i : {Integrator::kXpbd, Integrator::kImplicitEuler, Integrator::kSymplecticEuler}) {
    const DropResult on = drop(asset, true, 60, i);
    EXPECT_EQ(on.worst_intersections, 0u) << to_string(i);
    EXPECT_GT(on.lowest_gap, Real(0.5) * Real(0.004)) << to_string(i) << ": it should rest on the lower sheet, a thickness above";
  }
}

// Two 2 mm wide, 40 cm long strips of two triangles each, crossed: the lower one held at its
// corners, the upper one dropped from 3 cm onto it. No corner of one ever comes near the face of
// the other, so only the edge-edge test keeps them apart.
TEST(SelfCollision, TwoCrossedStripsMeetEdgeOnEdge) {
  TriangleMesh mesh;
  mesh.positions = {{-0.2f, 0, -0.001f}, {0.2f, 0, -0.001f}, {0.2f, 0, 0.001f}, {-0.2f, 0, 0.001f},
                    {-0.001f, 0.03f, -0.2f}, {0.001f, 0.03f, -0.2f}, {0.001f, 0.03f, 0.2f}, {-0.001f, 0.03f, 0.2f}};
  mesh.triangles = {{{0, 1, 2}}, {{0, 2, 3}}, {{4, 6, 5}}, {{4, 7, 6}}};
  BuildSettings b;
  b.springs.total_mass = 0.01f;
  Result<std::shared_ptr<const GarmentAsset>> asset =
      build_cloth(mesh, {Pin{0, kWorldJoint}, Pin{1, kWorldJoint}, Pin{2, kWorldJoint}, Pin{3, kWorldJoint}}, b);
  ASSERT_TRUE(asset.ok()) << asset.message();
  for (int run = 0; run < 3; ++run) {
    const bool edges = run > 0;
    GarmentSettings s;
    s.self_collision.enabled = true;
    s.self_collision.edges = edges && run == 1;
    Result<Garment> g = Garment::create(asset.value(), s);
    ASSERT_TRUE(g.ok()) << g.message();
    s.self_collision.edges = edges;
    ASSERT_TRUE(g->set_settings(s).ok());  // run 2: turned on after create()
    Pose pose;
    Real lowest = std::numeric_limits<Real>::infinity();
    for (int f = 0; f < 40; ++f) {
      ASSERT_TRUE(g->step(pose, Real(1) / 60).ok());
      const Span<const Vec3> x = g->positions();
      lowest = std::min(lowest, Real(0.5) * (x[4].y() + x[6].y()));  // the upper strip's middle, at the crossing
    }
    if (edges) {
      EXPECT_EQ(self_intersections(*g), 0u) << run;
      EXPECT_GT(lowest, Real(0.5) * s.self_collision.thickness) << run << ": it should rest a thickness above the lower strip";
    } else {
      EXPECT_LT(lowest, Real(-0.01)) << "without the edge test the strips pass through each other";
    }
  }
}

// Self-collision every 2nd or 3rd substep, or once a step, tests the paths since it last ran:
// the falling sheet (about 1 cm a step at the end of its fall, a few thicknesses) is still
// caught, and a state saved between steps continues bit for bit.
TEST(SelfCollision, EveryFewSubstepsTheDroppedSheetStillStaysAboveTheOther) {
  const auto asset = two_sheets(0.03f);
  for (int interval : {2, 3, 4, 100}) {
    const DropResult on = drop(asset, true, 60, Integrator::kXpbd, interval);
    EXPECT_EQ(on.worst_intersections, 0u) << interval;
    EXPECT_GT(on.lowest_gap, Real(0.5) * Real(0.004)) << interval;
  }
  GarmentSettings s;
  s.self_collision.enabled = true;
  s.self_collision.substep_interval = 3;
  Result<Garment> a = Garment::create(asset, s);
  ASSERT_TRUE(a.ok());
  Pose pose;
  for (int f = 0; f < 20; ++f) ASSERT_TRUE(a->step(pose, Real(1) / 60).ok());
  std::vector<std::uint8_t> saved;
  ASSERT_TRUE(a->save_state(saved).ok());
  for (int f = 0; f < 15; ++f) ASSERT_TRUE(a->step(pose, Real(1) / 60).ok());
  Result<Garment> b = Garment::create(asset, s);
  ASSERT_TRUE(b.ok());
  ASSERT_TRUE(b->restore_state(saved).ok());
  for (int f = 0; f < 15; ++f) ASSERT_TRUE(b->step(pose, Real(1) / 60).ok());
  EXPECT_EQ(hash_positions(a->positions()), hash_positions(b->positions()));
}

// While the cloth is clear of itself the stage skips substeps; once the falling sheet touches
// the other, every substep counts again: the sheet is caught whatever the clear interval, and
// the stage skips substeps only in the fall (223 runs of 240 here).
TEST(SelfCollision, WhileClearItSkipsSubstepsAndStillCatchesTheSheet) {
  const auto asset = two_sheets(0.03f);
  const DropResult every = drop(asset, true, 60, Integrator::kXpbd, 1, 1);
  EXPECT_EQ(every.runs, 60u * 4u);
  for (int clear : {4, 1000}) {
    const DropResult on = drop(asset, true, 60, Integrator::kXpbd, 1, clear);
    EXPECT_EQ(on.worst_intersections, 0u) << clear;
    EXPECT_GT(on.lowest_gap, Real(0.5) * Real(0.004)) << clear;
    EXPECT_LT(on.runs, every.runs) << clear << ": it should skip substeps in the fall";
    EXPECT_GT(on.runs, 60u * 3u) << clear << ": resting on the other sheet, it should run on every substep";
  }
}

// A flag never comes near itself: the rest-shape exclusion keeps its neighbours out of it, so
// the run is the same bits as without self-collision.
TEST(SelfCollision, AClothThatNeverTouchesItselfIsUnchanged) {
  auto scene = scenes::make_scene("s1-flag-32");
  ASSERT_TRUE(scene.ok());
  std::uint64_t hash[2] = {0, 0};
  for (int on = 0; on < 2; ++on) {
    GarmentSettings s = scene->settings;
    s.self_collision.enabled = on == 1;
    Result<Garment> g = Garment::create(scene->asset, s);
    ASSERT_TRUE(g.ok());
    Pose pose;
    std::uint32_t contacts = 0;
    for (int f = 0; f < 60; ++f) {
      scene->pose_at((f + 1) / 60.0, pose);
      ASSERT_TRUE(g->step(pose, Real(1) / 60).ok());
      contacts += g->stats().self_contacts;
    }
    EXPECT_EQ(contacts, 0u);
    hash[on] = hash_positions(g->positions());
  }
  EXPECT_EQ(hash[0], hash[1]);
}

// The heap, at its own settings (8 substeps, the edge test): without self-collision it crosses
// itself in over a thousand pairs; with it, in none (checked every 10th frame of its fall and
// first folds), and a second run repeats the first bit for bit.
TEST(SelfCollision, ThePileDoesNotCrossItselfAndRepeatsItself) {
  auto scene = scenes::make_scene("s4-pile");
  ASSERT_TRUE(scene.ok());
  ASSERT_TRUE(scene->settings.self_collision.enabled);
  ASSERT_TRUE(scene->settings.self_collision.edges);
  std::size_t worst[2] = {0, 0};
  std::uint64_t hash = 0;
  for (int run = 0; run < 3; ++run) {
    GarmentSettings s = scene->settings;
    s.self_collision.enabled = run > 0;
    Result<Garment> g = Garment::create(scene->asset, s);
    ASSERT_TRUE(g.ok());
    Pose pose;
    const int frames = run == 2 ? 30 : 90;
    for (int f = 0; f < frames; ++f) {
      scene->pose_at((f + 1) / 60.0, pose);
      ASSERT_TRUE(g->step(pose, Real(1) / 60).ok());
      if (f >= 10 && f % 10 == 0) worst[run > 0] = std::max(worst[run > 0], self_intersections(*g));
      if (run == 1 && f + 1 == 30) hash = hash_positions(g->positions());
    }
    if (run == 2) {
      EXPECT_EQ(hash_positions(g->positions()), hash) << "not deterministic";
    }
  }
  EXPECT_GT(worst[0], 1000u);
  EXPECT_EQ(worst[1], 0u) << "without self-collision " << worst[0];
}

TEST(SelfCollision, BadSettingsAreRefused) {
  auto scene = scenes::make_scene("s1-flag-32");
  ASSERT_TRUE(scene.ok());
  Result<Garment> g = Garment::create(scene->asset, scene->settings);
  ASSERT_TRUE(g.ok());
  const Real nan = std::numeric_limits<Real>::quiet_NaN();
  for (Real thickness : {Real(0), Real(-0.01f), nan, std::numeric_limits<Real>::infinity()}) {
    GarmentSettings s = scene->settings;
    s.self_collision.enabled = true;
    s.self_collision.thickness = thickness;
    const Status st = g->set_settings(s);
    EXPECT_FALSE(st.ok()) << thickness;
    EXPECT_NE(st.message().find("self_collision.thickness"), std::string::npos) << st.message();
  }
  GarmentSettings s = scene->settings;
  s.self_collision.rest_exclusion = -1;
  EXPECT_FALSE(g->set_settings(s).ok());
  s = scene->settings;
  s.self_collision.friction = nan;
  EXPECT_FALSE(g->set_settings(s).ok());
  for (int interval : {0, -3}) {
    s = scene->settings;
    s.self_collision.substep_interval = interval;
    const Status st = g->set_settings(s);
    EXPECT_FALSE(st.ok()) << interval;
    EXPECT_NE(st.message().find("self_collision.substep_interval"), std::string::npos) << st.message();
    s.self_collision.substep_interval = 1;
    s.self_collision.clear_interval = interval;
    const Status clear = g->set_settings(s);
    EXPECT_FALSE(clear.ok()) << interval;
    EXPECT_NE(clear.message().find("self_collision.clear_interval"), std::string::npos) << clear.message();
  }
}
