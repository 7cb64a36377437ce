// SPDX-License-Identifier: MIT
//
// The seams an engine plugs into: the debug-draw interface (what it is handed, and that the wire
// shapes lie on the proxies' surfaces) and the profiler hooks (zones balanced, nested and counted).
#include <gtest/gtest.h>

#include <array>
#include <cstring>

#include "clothsim/clothsim.h"
#include "scenes.h"

using namespace clothsim;

namespace {

bool same(DebugColor a, DebugColor b) { return a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a; }

// Counts what it is handed; lines by colour. Round shapes are counted and then drawn by the
// library's wire defaults (so their lines are counted too).
struct CountingRenderer : DebugRenderer {
  std::size_t lines = 0, spring_lines = 0, contact_lines = 0, proxy_lines = 0, crossing_lines = 0, triangles = 0;
  std::size_t spheres = 0, capsules = 0, cylinders = 0;
  std::array<std::size_t, 3> region_triangles{};  // tight, control, loose
  Real longest_contact = 0, shortest_contact = 1e9f;
  void draw_line(const Vec3& a, const Vec3& b, DebugColor c) override {
    ++lines;
    if (same(c, debug_colors::kSpring)) ++spring_lines;
    if (same(c, debug_colors::kProxy) || same(c, debug_colors::kWorldProxy)) ++proxy_lines;
    if (same(c, debug_colors::kSelfIntersection)) ++crossing_lines;
    if (same(c, debug_colors::kContact)) {
      ++contact_lines;
      longest_contact = std::max(longest_contact, (b - a).norm());
      shortest_contact = std::min(shortest_contact, (b - a).norm());
    }
  }
  void draw_triangle(const Vec3&, const Vec3&, const Vec3&, DebugColor c) override {
    ++triangles;
    if (same(c, debug_colors::kTight)) ++region_triangles[0];
    if (same(c, debug_colors::kControl)) ++region_triangles[1];
    if (same(c, debug_colors::kLoose)) ++region_triangles[2];
  }
  void draw_sphere(const Vec3& c, Real r, DebugColor color) override {
    ++spheres;
    DebugRenderer::draw_sphere(c, r, color);
  }
  void draw_capsule(const Vec3& a, const Vec3& b, Real r0, Real r1, DebugColor color) override {
    ++capsules;
    DebugRenderer::draw_capsule(a, b, r0, r1, color);
  }
  void draw_cylinder(const Vec3& a, const Vec3& b, Real r, DebugColor color) override {
    ++cylinders;
    DebugRenderer::draw_cylinder(a, b, r, color);
  }
};

// Settings that draw one kind of thing.
DebugDrawSettings only(bool DebugDrawSettings::*what) {
  DebugDrawSettings s;
  s.proxies = false;
  s.*what = true;
  return s;
}

struct Stepped {
  scenes::Scene scene;
  Garment garment;
};

Stepped step_character(int frames) {
  Result<scenes::Scene> scene = scenes::make_scene("character");
  EXPECT_TRUE(scene.ok()) << scene.message();
  Result<Garment> garment = Garment::create(scene->asset, scene->settings);
  EXPECT_TRUE(garment.ok()) << garment.message();
  Pose pose;
  for (int f = 0; f < frames; ++f) {
    scene->pose_at(double(f + 1) / double(scene->fps), pose);
    EXPECT_TRUE(garment->step(pose, 1 / scene->fps).ok());
  }
  return Stepped{std::move(scene.value()), std::move(garment.value())};
}

}  // namespace

TEST(DebugDraw, HandsEachProxyOnceAndEachStructuralSpringOnce) {
  Stepped s = step_character(40);
  const GarmentAsset& asset = *s.scene.asset;
  std::size_t spheres = 0, capsules = 0, cylinders = 0;
  for (const ColliderProxy& p : asset.proxies) {
    spheres += p.shape.type == ShapeType::kSphere;
    capsules += p.shape.type == ShapeType::kCapsule || p.shape.type == ShapeType::kTaperedCapsule;
    cylinders += p.shape.type == ShapeType::kCylinder;
  }
  ASSERT_GT(asset.proxies.size(), 4u);

  CountingRenderer proxies_only;
  s.garment.debug_draw(proxies_only);  // the default settings: proxies only
  EXPECT_EQ(proxies_only.spheres, spheres);
  EXPECT_EQ(proxies_only.capsules, capsules);
  EXPECT_EQ(proxies_only.cylinders, cylinders);
  EXPECT_EQ(proxies_only.lines, proxies_only.proxy_lines);
  EXPECT_GT(proxies_only.proxy_lines, 20 * asset.proxies.size());  // drawn through the wire defaults
  EXPECT_EQ(proxies_only.triangles, 0u);

  CountingRenderer spring_lines;
  s.garment.debug_draw(spring_lines, only(&DebugDrawSettings::springs));
  EXPECT_EQ(spring_lines.lines, asset.network.structural.size());
  EXPECT_EQ(spring_lines.spring_lines, asset.network.structural.size());
  EXPECT_EQ(spring_lines.spheres + spring_lines.capsules + spring_lines.cylinders, 0u);
}

TEST(DebugDraw, RegionsColourEveryTriangleByItsLoosestVertex) {
  Stepped s = step_character(2);
  const GarmentAsset& asset = *s.scene.asset;
  std::array<std::size_t, 3> expected{};
  for (const Triangle& t : asset.mesh.triangles) {
    int loosest = 0;
    for (std::uint32_t v : t.v) loosest = std::max(loosest, static_cast<int>(asset.regions.vertex_class[v]));
    ++expected[static_cast<std::size_t>(loosest)];
  }
  CountingRenderer r;
  s.garment.debug_draw(r, only(&DebugDrawSettings::regions));
  EXPECT_EQ(r.triangles, asset.mesh.triangles.size());
  EXPECT_EQ(r.region_triangles, expected);
  EXPECT_GT(expected[0], 0u);
  EXPECT_GT(expected[2], 0u);
}

// s4-pile without self-collision passes through itself: each crossing pair is drawn as its two
// triangles' six edges, and nothing else; the character's skirt, which does not cross itself,
// draws none.
TEST(DebugDraw, SelfIntersectionsAreTheCrossingPairsEdges) {
  Result<scenes::Scene> pile = scenes::make_scene("s4-pile");
  ASSERT_TRUE(pile.ok()) << pile.message();
  GarmentSettings s = pile->settings;
  s.self_collision.enabled = false;
  Garment g = Garment::create(pile->asset, s).value();
  const Pose pose;
  for (int f = 0; f < 120; ++f) ASSERT_TRUE(g.step(pose, 1 / pile->fps).ok());
  const std::size_t crossing = self_intersections(g);
  ASSERT_GT(crossing, 100u);
  CountingRenderer r;
  g.debug_draw(r, only(&DebugDrawSettings::self_intersections));
  EXPECT_EQ(r.crossing_lines, 6 * crossing);
  EXPECT_EQ(r.lines, r.crossing_lines);
  Stepped flat = step_character(2);
  CountingRenderer none;
  flat.garment.debug_draw(none, only(&DebugDrawSettings::self_intersections));
  EXPECT_EQ(none.lines, 0u);
}

TEST(DebugDraw, ContactsAreTheLastSubstepsContactsAtTheirLength) {
  Stepped s = step_character(60);  // the skirt meets the legs
  DebugDrawSettings contacts = only(&DebugDrawSettings::contacts);
  contacts.contact_length = 0.05f;
  CountingRenderer r;
  s.garment.debug_draw(r, contacts);
  EXPECT_GT(r.contact_lines, 0u);
  EXPECT_EQ(r.lines, r.contact_lines);
  EXPECT_LE(r.contact_lines, s.garment.stats().contacts);  // one substep's share of the step's count
  EXPECT_NEAR(r.longest_contact, 0.05f, 1e-4f);            // unit normals
  EXPECT_NEAR(r.shortest_contact, 0.05f, 1e-4f);
}

// The wire defaults trace the shapes the collision stage tests: every point of every line of a
// capsule proxy is on its surface.
TEST(DebugDraw, WireCapsulesLieOnTheProxysSurface) {
  Stepped s = step_character(5);
  const GarmentAsset& asset = *s.scene.asset;
  struct OnSurface : DebugRenderer {
    const ColliderShape* shape = nullptr;
    Transform t;
    Real worst = 0;
    std::size_t lines = 0;
    void draw_line(const Vec3& a, const Vec3& b, DebugColor) override {
      const Vec3 bottom = t * Vec3(0, -shape->half_height, 0), top = t * Vec3(0, shape->half_height, 0);
      for (const Vec3& p : {a, b})
        worst = std::max(worst, std::abs(distance_to_capsule(p, bottom, top, shape->radius).distance));
      ++lines;
    }
    void draw_triangle(const Vec3&, const Vec3&, const Vec3&, DebugColor) override {}
  };
  std::size_t checked = 0;
  for (std::size_t i = 0; i < asset.proxies.size(); ++i) {
    if (asset.proxies[i].shape.type != ShapeType::kCapsule) continue;
    OnSurface r;
    r.shape = &asset.proxies[i].shape;
    r.t = s.garment.proxy_transforms()[i];
    const Vec3 bottom = r.t * Vec3(0, -r.shape->half_height, 0), top = r.t * Vec3(0, r.shape->half_height, 0);
    r.draw_capsule(bottom, top, r.shape->radius, r.shape->radius, debug_colors::kProxy);
    EXPECT_GT(r.lines, 40u);
    EXPECT_LT(r.worst, 1e-5f) << asset.proxies[i].name;
    ++checked;
  }
  EXPECT_GT(checked, 0u);
}

namespace {

// Records zones into fixed storage (the hooks run inside step(), which must not allocate).
struct ZoneLog {
  static constexpr std::size_t kMax = 4096;
  std::array<const char*, kMax> names{};
  std::array<bool, kMax> begins{};
  std::size_t count = 0, depth = 0, max_depth = 0;
  bool balanced = true;
  std::array<const char*, 16> stack{};
};

void log_begin(void* user, const char* name) {
  auto& log = *static_cast<ZoneLog*>(user);
  if (log.count < ZoneLog::kMax) log.names[log.count] = name, log.begins[log.count++] = true;
  if (log.depth < log.stack.size()) log.stack[log.depth] = name;
  log.max_depth = std::max(log.max_depth, ++log.depth);
}

void log_end(void* user, const char* name) {
  auto& log = *static_cast<ZoneLog*>(user);
  if (log.count < ZoneLog::kMax) log.names[log.count] = name, log.begins[log.count++] = false;
  if (log.depth == 0 || log.stack[log.depth - 1] != name) log.balanced = false;  // same literal: same address
  if (log.depth > 0) --log.depth;
}

std::size_t begun(const ZoneLog& log, const char* name) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < log.count; ++i) n += log.begins[i] && std::strcmp(log.names[i], name) == 0;
  return n;
}

}  // namespace

TEST(ProfilerHooks, EveryStageIsABalancedZoneInsideTheStep) {
  Result<scenes::Scene> scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok());
  GarmentSettings settings = scene->settings;
  settings.ease_in = 0;  // counted below without the pre-roll's steps
  Result<Garment> garment = Garment::create(scene->asset, settings);
  ASSERT_TRUE(garment.ok());
  Pose pose;
  scene->pose_at(0, pose);
  ASSERT_TRUE(garment->step(pose, 1 / scene->fps).ok());  // warm-up, not logged

  ZoneLog log;
  const ProfilerHooks previous = set_profiler_hooks(ProfilerHooks{&log_begin, &log_end, &log});
  const int steps = 10;
  for (int f = 1; f <= steps; ++f) {
    scene->pose_at(double(f) / double(scene->fps), pose);
    ASSERT_TRUE(garment->step(pose, 1 / scene->fps).ok());
  }
  set_profiler_hooks(previous);
  ASSERT_LT(log.count, ZoneLog::kMax);
  EXPECT_TRUE(log.balanced);
  EXPECT_EQ(log.depth, 0u);
  EXPECT_EQ(log.max_depth, 3u);  // step > substep > solve | limits | collide
  const auto n = static_cast<std::size_t>(steps), substeps = n * static_cast<std::size_t>(settings.substeps);
  EXPECT_EQ(begun(log, "clothsim.step"), n);
  for (const char* stage : {"clothsim.skin", "clothsim.proxies", "clothsim.output"}) EXPECT_EQ(begun(log, stage), n) << stage;
  for (const char* stage : {"clothsim.substep", "clothsim.solve", "clothsim.limits", "clothsim.collide"})
    EXPECT_EQ(begun(log, stage), substeps) << stage;
  EXPECT_EQ(begun(log, "clothsim.ease_in"), 0u);
  EXPECT_STREQ(log.names[0], "clothsim.step");

  // Removed: nothing more is logged.
  const std::size_t before = log.count;
  ASSERT_TRUE(garment->step(pose, 1 / scene->fps).ok());
  EXPECT_EQ(log.count, before);
}

TEST(ProfilerHooks, TheFirstStepsEaseInIsAZoneOfItsOwn) {
  Result<scenes::Scene> scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok());
  ASSERT_GT(scene->settings.ease_in, 0);
  Result<Garment> garment = Garment::create(scene->asset, scene->settings);
  ASSERT_TRUE(garment.ok());
  Pose pose;
  scene->pose_at(0.5, pose);  // away from the bind pose
  auto log = std::make_unique<ZoneLog>();
  const ProfilerHooks previous = set_profiler_hooks(ProfilerHooks{&log_begin, &log_end, log.get()});
  ASSERT_TRUE(garment->step(pose, 1 / scene->fps).ok());
  set_profiler_hooks(previous);
  EXPECT_TRUE(log->balanced);
  EXPECT_EQ(begun(*log, "clothsim.step"), 1u);
  EXPECT_EQ(begun(*log, "clothsim.ease_in"), 1u);
  EXPECT_EQ(std::strcmp(log->names[1], "clothsim.ease_in"), 0);
}
