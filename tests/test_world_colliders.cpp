// SPDX-License-Identifier: MIT
//
// World colliders that change while stepping: their distances against FCL and closed forms, a
// cloth on a box that falls when the box is removed, a height field and meshes that hold a
// dropped cloth for every integrator, no cost and no change where nothing can be reached, one
// set shared by garments far apart, and bad input; the body-penetration metric on a closed box.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "clothsim/clothsim.h"
#include "scenes.h"
#include "support/test_support.h"

using namespace clothsim;

namespace {

constexpr Real kDt = Real(1) / 60;

// A free 0.6 m square sheet of 16 x 16 vertices at height y.
std::shared_ptr<const GarmentAsset> sheet(Real y) {
  BuildSettings b;
  b.springs.total_mass = 0.1f;
  Result<std::shared_ptr<const GarmentAsset>> asset = build_cloth(test::make_square(16, 0.6f, y), {}, b);
  EXPECT_TRUE(asset.ok()) << asset.message();
  return asset.value();
}

// XPBD and the implicit ones at 4 substeps a frame; the explicit ones below their stable step.
Garment make_garment(const std::shared_ptr<const GarmentAsset>& asset, const WorldColliders* world,
                     Integrator integrator = Integrator::kXpbd) {
  GarmentSettings s;
  s.integrator = integrator;
  s.substeps = 4;
  if (integrator_info(integrator)->conditionally_stable)
    s.substeps = static_cast<int>(std::ceil(kDt / (Real(0.9) * explicit_stable_step(asset->network))));
  Result<Garment> g = Garment::create(asset, s);
  EXPECT_TRUE(g.ok()) << g.message();
  g->set_world_colliders(world);
  return std::move(g.value());
}

Transform at(const Vec3& p) {
  Transform t = Transform::Identity();
  t.translation() = p;
  return t;
}

// A closed box mesh of half extents h, wound counter-clockwise seen from outside.
TriangleMesh box_mesh(const Vec3& h) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back(Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
  const std::uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    m.triangles.push_back({{q[0], q[1], q[2]}});
    m.triangles.push_back({{q[0], q[2], q[3]}});
  }
  return m;
}

Real lowest_y(const Garment& g) {
  Real y = std::numeric_limits<Real>::infinity();
  for (const Vec3& p : g.positions()) y = std::min(y, p.y());
  return y;
}

Real mean_y(const Garment& g) {
  Real y = 0;
  for (const Vec3& p : g.positions()) y += p.y();
  return y / Real(g.positions().size());
}

}  // namespace

TEST(WorldColliders, BoxDistanceMatchesFclOutsideAndIsNegativeInside) {
  WorldColliders world;
  const Vec3 h(0.3f, 0.1f, 0.2f);
  Transform t = at(Vec3(0.5f, -0.2f, 1));
  t.rotate(Eigen::AngleAxis<Real>(0.7f, Vec3(1, 2, 3).normalized()));
  const WorldColliders::Id id = world.add_shape(ColliderShape::box(h), t).value();
  ASSERT_TRUE(world.contains(id));
  std::mt19937 rng(3);
  std::uniform_real_distribution<Real> u(-0.6f, 0.6f);
  int outside = 0;
  for (int i = 0; i < 400; ++i) {
    const Vec3 p = t * Vec3(u(rng), u(rng), u(rng));
    const SurfaceDistance d = distance_to(world.colliders()[0], p);
    const Result<SurfaceDistance> fcl = signed_distance(ColliderShape::box(h), t, p, DistancePath::kFcl);
    ASSERT_TRUE(fcl.ok()) << fcl.message();
    EXPECT_NEAR(d.normal.norm(), 1, 1e-5);
    if (fcl->distance > 0) {
      ++outside;
      EXPECT_NEAR(d.distance, fcl->distance, 2e-5) << i;
      EXPECT_LT((d.normal - fcl->normal).norm(), 1e-3) << i;
    } else {
      EXPECT_LT(d.distance, 0) << i;
      EXPECT_GE(d.distance, -h.minCoeff() - 1e-6f) << i;
    }
  }
  EXPECT_GT(outside, 200);
}

TEST(WorldColliders, HeightFieldIsBilinearAndMeasuresAlongItsNormal) {
  // A tilted plane h = 0.2 x + 0.1 z + 0.05, which bilinear interpolation reproduces exactly.
  HeightField f;
  f.columns = 5;
  f.rows = 4;
  f.spacing = 0.5f;
  for (std::uint32_t j = 0; j < f.rows; ++j)
    for (std::uint32_t i = 0; i < f.columns; ++i) f.heights.push_back(0.2f * f.spacing * Real(i) + 0.1f * f.spacing * Real(j) + 0.05f);
  Real height = 0, sx = 0, sz = 0;
  ASSERT_TRUE(f.sample(1.3f, 0.7f, height, sx, sz));
  EXPECT_NEAR(height, 0.2f * 1.3f + 0.1f * 0.7f + 0.05f, 1e-6);
  EXPECT_NEAR(sx, 0.2f, 1e-6);
  EXPECT_NEAR(sz, 0.1f, 1e-6);
  EXPECT_FALSE(f.sample(2.01f, 0.5f, height, sx, sz));
  EXPECT_FALSE(f.sample(0.5f, -0.01f, height, sx, sz));
  ASSERT_TRUE(f.sample(2, 1.5f, height, sx, sz));  // the far corner is on the grid

  WorldColliders world;
  const Vec3 offset(10, -1, 3);
  ASSERT_TRUE(world.add_height_field(f, at(offset)).ok());
  const Vec3 p = offset + Vec3(1.1f, 0.9f, 0.4f);
  const Vec3 up = Vec3(-0.2f, 1, -0.1f).normalized();
  const SurfaceDistance d = distance_to(world.colliders()[0], p);
  EXPECT_NEAR(d.distance, (0.9f - (0.2f * 1.1f + 0.1f * 0.4f + 0.05f)) * up.y(), 1e-5);
  EXPECT_LT((d.normal - up).norm(), 1e-5);
  EXPECT_TRUE(std::isinf(distance_to(world.colliders()[0], offset + Vec3(-0.1f, 0, 0)).distance));
}

TEST(WorldColliders, ClosedMeshDistanceIsTheBoxsAndSignedOnlyWhenClosed) {
  const Vec3 h(0.2f, 0.15f, 0.1f);
  WorldColliders world;
  ASSERT_TRUE(world.add_mesh(box_mesh(h), Transform::Identity(), MeshSides::kOutside).ok());
  ASSERT_TRUE(world.add_mesh(box_mesh(h), Transform::Identity(), MeshSides::kTwoSided).ok());
  ASSERT_TRUE(world.add_shape(ColliderShape::box(h), Transform::Identity()).ok());
  std::mt19937 rng(5);
  std::uniform_real_distribution<Real> u(-0.4f, 0.4f);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const SurfaceDistance exact = distance_to(world.colliders()[2], p);
    const SurfaceDistance closed = distance_to(world.colliders()[0], p), open = distance_to(world.colliders()[1], p);
    EXPECT_NEAR(closed.distance, exact.distance, 1e-5) << i;
    EXPECT_NEAR(open.distance, std::abs(exact.distance), 1e-5) << i;
  }
}

TEST(WorldColliders, BadInputIsRefusedWithAReason) {
  WorldColliders world;
  Transform scaled = Transform::Identity();
  scaled.scale(2);
  EXPECT_FALSE(world.add_shape(ColliderShape::sphere(0.1f), scaled).ok());
  Transform nan = Transform::Identity();
  nan.translation().x() = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_FALSE(world.add_shape(ColliderShape::sphere(0.1f), nan).ok());
  EXPECT_FALSE(world.add_shape(ColliderShape::sphere(-1), Transform::Identity()).ok());
  const Result<WorldColliders::Id> hull = world.add_shape(ColliderShape::convex({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}), Transform::Identity());
  ASSERT_FALSE(hull.ok());
  EXPECT_NE(hull.message().find("proxy"), std::string::npos) << hull.message();
  HeightField f;
  f.columns = 2;
  f.rows = 2;
  f.heights = {0, 0, 0};
  EXPECT_FALSE(world.add_height_field(f, Transform::Identity()).ok());
  f.heights = {0, 0, 0, std::numeric_limits<Real>::infinity()};
  EXPECT_FALSE(world.add_height_field(f, Transform::Identity()).ok());
  f.heights = {0, 0, 0, 0};
  f.spacing = 0;
  EXPECT_FALSE(world.add_height_field(f, Transform::Identity()).ok());
  TriangleMesh bad = box_mesh(Vec3::Constant(0.1f));
  bad.triangles[3].v[1] = 99;
  EXPECT_FALSE(world.add_mesh(bad, Transform::Identity()).ok());
  EXPECT_TRUE(world.empty());
  const WorldColliders::Id id = world.add_shape(ColliderShape::plane(), Transform::Identity()).value();
  EXPECT_FALSE(world.set_placement(id + 1, Transform::Identity()).ok());
  EXPECT_FALSE(world.set_placement(id, scaled).ok());
  EXPECT_FALSE(world.remove(id + 1).ok());
  EXPECT_TRUE(world.remove(id).ok());
  EXPECT_FALSE(world.remove(id).ok());
  EXPECT_FALSE(world.contains(id));
}

// A sheet dropped onto a box rests on it; the box removed at frame 100, it falls.
TEST(WorldColliders, ClothOnABoxFallsWhenTheBoxIsRemoved) {
  WorldColliders world;
  const WorldColliders::Id box = world.add_shape(ColliderShape::box(Vec3(0.15f, 0.1f, 0.15f)), at(Vec3(0, 0.3f, 0))).value();
  Garment g = make_garment(sheet(0.5f), &world);
  const Pose pose;
  for (int f = 0; f < 100; ++f) ASSERT_TRUE(g.step(pose, kDt).ok());
  // It rests on the top (y = 0.4): nothing inside the box, its middle within a centimetre of it.
  const Real thickness = g.settings().collision.thickness;
  Real deepest = 1;
  for (const Vec3& p : g.positions()) deepest = std::min(deepest, distance_to(world.colliders()[0], p).distance);
  EXPECT_GT(deepest, 0.9f * thickness);
  EXPECT_LT(deepest, 1.1f * thickness);
  EXPECT_NEAR(g.positions()[8 * 16 + 8].y(), 0.4f + thickness, 0.01);
  EXPECT_LT(g.velocities()[8 * 16 + 8].norm(), 0.05);
  EXPECT_GT(g.stats().world_contacts, 0u);
  const Real resting = mean_y(g);
  ASSERT_TRUE(world.remove(box).ok());
  for (int f = 0; f < 30; ++f) ASSERT_TRUE(g.step(pose, kDt).ok());
  EXPECT_EQ(g.stats().world_tests, 0u);
  // Half a second of free fall: g t^2 / 2 = 1.2 m (drag and the shape it had take a little).
  EXPECT_LT(mean_y(g), resting - 1.0f);
}

// A bumpy height field under a dropped sheet: after two seconds every vertex is above the
// surface (less a millimetre) and the sheet has come to rest, for every integrator but explicit
// Euler, which diverges on this free sheet in its first frame with or without colliders (at 0.2×
// its stable step too: undamped springs have no stable step for it).
TEST(WorldColliders, HeightFieldHoldsADroppedClothForEveryIntegrator) {
  HeightField f;
  f.columns = f.rows = 21;
  f.spacing = 0.05f;
  for (std::uint32_t j = 0; j < f.rows; ++j)
    for (std::uint32_t i = 0; i < f.columns; ++i)
      f.heights.push_back(0.04f * std::sin(Real(i) * 0.6f) * std::cos(Real(j) * 0.45f));
  WorldColliders world;
  ASSERT_TRUE(world.add_height_field(f, at(Vec3(-0.5f, 0, -0.5f))).ok());
  const auto asset = sheet(0.3f);
  for (const IntegratorInfo& info : integrators()) {
    if (info.integrator == Integrator::kExplicitEuler) continue;
    Garment g = make_garment(asset, &world, info.integrator);
    const Pose pose;
    for (int k = 0; k < 120; ++k) ASSERT_TRUE(g.step(pose, kDt).ok()) << info.name;
    Real deepest = 0, speed2 = 0;
    for (std::size_t v = 0; v < g.positions().size(); ++v) {
      deepest = std::min(deepest, distance_to(world.colliders()[0], g.positions()[v]).distance);
      speed2 += g.velocities()[v].squaredNorm();
    }
    EXPECT_GT(deepest, -1e-3f) << info.name;
    EXPECT_LT(std::sqrt(speed2 / Real(g.positions().size())), 0.05f) << info.name;
    EXPECT_GT(g.stats().world_contacts, 0u) << info.name;
  }
}

// A table top (two triangles): a sheet above stays above; one below pushed up by reversed
// gravity stays below (two-sided: the side it came from). A closed box mesh keeps it outside.
TEST(WorldColliders, MeshesKeepClothOnItsSide) {
  TriangleMesh top;
  top.positions = {{-0.5f, 0, -0.5f}, {0.5f, 0, -0.5f}, {0.5f, 0, 0.5f}, {-0.5f, 0, 0.5f}};
  top.triangles = {{{0, 2, 1}}, {{0, 3, 2}}};
  WorldColliders world;
  ASSERT_TRUE(world.add_mesh(top, at(Vec3(0, 0.2f, 0))).ok());
  const Pose pose;
  for (const bool below : {false, true}) {
    Garment g = make_garment(sheet(below ? 0.1f : 0.4f), &world);
    GarmentSettings s = g.settings();
    if (below) s.gravity = -s.gravity;
    ASSERT_TRUE(g.set_settings(s).ok());
    for (int f = 0; f < 90; ++f) ASSERT_TRUE(g.step(pose, kDt).ok());
    for (const Vec3& p : g.positions()) {
      const Real above = p.y() - 0.2f;
      EXPECT_GT(below ? -above : above, 0.9f * s.collision.thickness) << (below ? "below" : "above");
    }
  }
  WorldColliders closed;
  ASSERT_TRUE(closed.add_mesh(box_mesh(Vec3(0.15f, 0.1f, 0.15f)), at(Vec3(0, 0.3f, 0)), MeshSides::kOutside).ok());
  Garment g = make_garment(sheet(0.5f), &closed);
  for (int f = 0; f < 100; ++f) ASSERT_TRUE(g.step(pose, kDt).ok());
  Real deepest = 1;
  for (const Vec3& p : g.positions()) deepest = std::min(deepest, distance_to(closed.colliders()[0], p).distance);
  EXPECT_GT(deepest, 0.5f * g.settings().collision.thickness);
  EXPECT_NEAR(g.positions()[8 * 16 + 8].y(), 0.4f + g.settings().collision.thickness, 0.01);
}

// A fast sheet does not tunnel through a thin box: its path is swept.
TEST(WorldColliders, FastClothDoesNotTunnelThroughAThinBox) {
  WorldColliders world;
  ASSERT_TRUE(world.add_shape(ColliderShape::box(Vec3(1, 0.005f, 1)), Transform::Identity()).ok());
  Garment g = make_garment(sheet(0.3f), &world);
  const Pose pose;
  ASSERT_TRUE(g.step(pose, kDt).ok());
  std::vector<Vec3> fast(g.positions().size(), Vec3(0, -30, 0));  // 0.125 m a substep
  ASSERT_TRUE(g.set_velocities(fast).ok());
  for (int f = 0; f < 20; ++f) ASSERT_TRUE(g.step(pose, kDt).ok());
  EXPECT_GT(lowest_y(g), 0.005f);
}

// A collider no cluster can reach is never tested and changes nothing; nor does an empty set.
TEST(WorldColliders, UnreachableOrNoCollidersCostNothingAndChangeNothing) {
  const auto asset = sheet(0.5f);
  const Pose pose;
  const auto run = [&](const WorldColliders* world, std::uint64_t& tests) {
    Garment g = make_garment(asset, world);
    tests = 0;
    for (int f = 0; f < 30; ++f) {
      EXPECT_TRUE(g.step(pose, kDt).ok());
      tests += g.stats().world_tests;
    }
    return hash_positions(g.positions());
  };
  WorldColliders far, empty;
  ASSERT_TRUE(far.add_shape(ColliderShape::sphere(0.5f), at(Vec3(20, 0, 0))).ok());
  ASSERT_TRUE(far.add_height_field(HeightField{2, 2, 1, {0, 0, 0, 0}}, at(Vec3(0, -50, 0))).ok());
  std::uint64_t tests_none = 1, tests_far = 1, tests_empty = 1;
  const std::uint64_t none = run(nullptr, tests_none);
  EXPECT_EQ(run(&far, tests_far), none);
  EXPECT_EQ(run(&empty, tests_empty), none);
  EXPECT_EQ(tests_far, 0u);
  EXPECT_EQ(tests_empty, 0u);
}

// One set for two garments, one of them 1e5 m away with its pose origin there: each meets the
// box under it (its centre pinned to joint 0 above the box), and the far one, seen from its
// origin, moves as the near one does: the set is placed relative to each garment's origin in double.
TEST(WorldColliders, OneSetSharedByGarmentsFarApart) {
  WorldColliders world;
  const Vec3 h(0.15f, 0.1f, 0.15f);
  ASSERT_TRUE(world.add_shape(ColliderShape::box(h), at(Vec3(0, 0.3f, 0))).ok());
  ASSERT_TRUE(world.add_shape(ColliderShape::box(h), at(Vec3(1e5f, 0.3f, 0))).ok());
  BuildSettings b;
  b.springs.total_mass = 0.1f;
  const auto asset = build_cloth(test::make_square(15, 0.6f, 0.45f), {Pin{7 * 15 + 7, 0}}, b).value();
  Garment near_garment = make_garment(asset, &world), far_garment = make_garment(asset, &world);
  Pose near_pose, far_pose;
  near_pose.joints.assign(1, Transform::Identity());
  far_pose = near_pose;
  far_pose.origin = DVec3(1e5, 0, 0);
  std::uint32_t contacts = 0;
  for (int f = 0; f < 60; ++f) {
    ASSERT_TRUE(near_garment.step(near_pose, kDt).ok());
    ASSERT_TRUE(far_garment.step(far_pose, kDt).ok());
    contacts += far_garment.stats().world_contacts;
  }
  EXPECT_GT(contacts, 0u);
  Real deepest = 1;
  for (const Vec3& p : near_garment.positions()) deepest = std::min(deepest, distance_to(world.colliders()[0], p).distance);
  EXPECT_GT(deepest, 0.5f * near_garment.settings().collision.thickness);
  EXPECT_EQ(hash_positions(far_garment.positions()), hash_positions(near_garment.positions()));

  // A set of its own out there, its placements relative to its origin: the same again.
  WorldColliders out_there(DVec3(1e5 - 0.25, 0, 0));
  ASSERT_TRUE(out_there.add_shape(ColliderShape::box(h), at(Vec3(0.25f, 0.3f, 0))).ok());
  Garment third = make_garment(asset, &out_there);
  for (int f = 0; f < 60; ++f) ASSERT_TRUE(third.step(far_pose, kDt).ok());
  EXPECT_EQ(hash_positions(third.positions()), hash_positions(near_garment.positions()));
}

// The body-penetration metric on a closed box "body": a sheet inside it is as deep as its
// vertices' distance to the nearest face; one outside, or partly out, counts only what is in.
TEST(BodyPenetration, IsTheDeepestParticleInsideAClosedSurface) {
  const TriangleMesh body = box_mesh(Vec3::Constant(0.5f));
  const Pose pose;
  const auto deepest_at = [&](Real y) {
    Garment g = make_garment(sheet(y), nullptr);
    EXPECT_TRUE(g.reset(pose).ok());
    return max_body_penetration(g, body.positions, body.triangles);
  };
  EXPECT_NEAR(deepest_at(0.2f), 0.3f, 1e-5);   // every vertex 0.3 below the top face
  EXPECT_NEAR(deepest_at(-0.4f), 0.1f, 1e-5);  // 0.1 above the bottom face
  EXPECT_EQ(deepest_at(0.6f), 0);              // above the box
  EXPECT_EQ(max_body_penetration(make_garment(sheet(0), nullptr), body.positions, {}), 0);
}
