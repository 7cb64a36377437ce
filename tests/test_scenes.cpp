// SPDX-License-Identifier: MIT
//
// The scene library builds the scenes of benchmark-scenes.md with their exact sizes and motion.
#include <gtest/gtest.h>

#include "clothsim/clothsim.h"
#include "scenes.h"

using namespace clothsim;

TEST(Scenes, EveryNamedSceneBuilds) {
  for (const std::string& name : scenes::scene_names()) {
    auto scene = scenes::make_scene(name);
    ASSERT_TRUE(scene.ok()) << name << ": " << scene.message();
    EXPECT_EQ(scene->name, name);
    EXPECT_TRUE(scene->pose_at);
    Pose pose;
    scene->pose_at(0.5, pose);
    EXPECT_TRUE(validate_pose(pose, scene->asset->joint_count).ok()) << name;
  }
  EXPECT_FALSE(scenes::make_scene("no-such-scene").ok());
}

TEST(Scenes, FlagsHaveNSquaredVerticesAndAPinnedTopRow) {
  for (int n : {32, 64, 128}) {
    auto scene = scenes::make_scene("s1-flag-" + std::to_string(n));
    ASSERT_TRUE(scene.ok());
    const GarmentAsset& a = *scene->asset;
    EXPECT_EQ(a.vertex_count(), static_cast<std::size_t>(n * n));
    EXPECT_EQ(a.network.particle_count() - a.network.dynamic_count, static_cast<std::size_t>(n));
    for (int c = 0; c < n; ++c) {
      EXPECT_EQ(a.regions.vertex_class[static_cast<std::size_t>(c)], VertexClass::kControl);
      EXPECT_FLOAT_EQ(a.mesh.positions[static_cast<std::size_t>(c)].y(), 1.0f);
    }
    // 1 kg spread evenly over the free vertices; 1 m × 1 m in the x–y plane.
    double mass = 0;
    for (std::uint32_t p = 0; p < a.network.dynamic_count; ++p) mass += a.network.mass[p];
    EXPECT_NEAR(mass, 1.0, 1e-4);
    const Aabb box = compute_bounds(a.mesh.positions);
    EXPECT_NEAR(box.extent().x(), 1.0f, 1e-6f);
    EXPECT_NEAR(box.extent().y(), 1.0f, 1e-6f);
    EXPECT_EQ(box.extent().z(), 0.0f);
    // Structural springs join the horizontal and vertical neighbours, 2·N·(N−1) of them, but for
    // the N−1 along the pinned top row (no spring joins two kinematic particles).
    EXPECT_EQ(a.network.structural.size() + 0u, static_cast<std::size_t>(2 * n * (n - 1) - (n - 1)));
  }
}

TEST(Scenes, DrapeIsAFreeClothOverASphere) {
  auto scene = scenes::make_scene("s2-drape");
  ASSERT_TRUE(scene.ok());
  const GarmentAsset& a = *scene->asset;
  EXPECT_EQ(a.vertex_count(), 1024u);
  EXPECT_EQ(a.network.dynamic_count, 1024u);
  ASSERT_EQ(a.proxies.size(), 1u);
  EXPECT_EQ(a.proxies[0].shape.type, ShapeType::kSphere);
  EXPECT_FLOAT_EQ(a.proxies[0].shape.radius, 0.3f);
  for (const Vec3& p : a.mesh.positions) EXPECT_FLOAT_EQ(p.y(), 0.8f);
}

TEST(Scenes, LegsSceneMovesTheHipAndSwingsTheLegs) {
  auto scene = scenes::make_scene("s3-legs");
  ASSERT_TRUE(scene.ok());
  const GarmentAsset& a = *scene->asset;
  EXPECT_EQ(a.vertex_count(), 768u);
  EXPECT_EQ(a.network.particle_count() - a.network.dynamic_count, 48u);
  ASSERT_EQ(a.proxies.size(), 2u);
  Pose pose;
  scene->pose_at(0.25, pose);  // quarter period: θ_L = +30°
  EXPECT_NEAR(pose.joints[0].translation().x(), 0.25f, 1e-6f);
  const Vec3 foot_l = pose.joints[1] * Vec3(0, -0.4f, 0);
  EXPECT_NEAR(foot_l.x(), 0.25f + 0.4f * std::sin(kPi / 6), 1e-5f);
  EXPECT_NEAR(foot_l.z(), 0.1f, 1e-6f);
  const Vec3 foot_r = pose.joints[2] * Vec3(0, -0.4f, 0);
  EXPECT_NEAR(foot_r.x(), 0.25f - 0.4f * std::sin(kPi / 6), 1e-5f);
}

TEST(Scenes, CharacterIsASkirtedMannequinLikeTheSeed) {
  auto scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok());
  ASSERT_TRUE(scene->body);
  const Body& body = *scene->body;
  EXPECT_TRUE(validate_body(body).ok()) << validate_body(body).message();
  EXPECT_GE(body.skin.mesh.positions.size(), 3000u);
  EXPECT_LE(body.skin.mesh.positions.size(), 6000u);
  for (const char* joint : {"pelvis", "spine", "thigh_l", "shin_l", "foot_l", "thigh_r", "shin_r", "foot_r"})
    EXPECT_GE(body.skeleton.find(joint), 0) << joint;
  const GarmentAsset& a = *scene->asset;
  EXPECT_GE(a.vertex_count(), 900u);
  EXPECT_LE(a.vertex_count(), 1100u);
  EXPECT_GT(a.regions.count(VertexClass::kTight), 0u);
  EXPECT_GT(a.regions.count(VertexClass::kLoose), a.vertex_count() / 2);
  // The walk moves the character forward and swings the legs.
  Pose p0, p1;
  scene->pose_at(0.0, p0);
  scene->pose_at(0.25, p1);
  EXPECT_NEAR(p1.world.translation().z() - p0.world.translation().z(), scenes::kWalkSpeed * 0.25f, 1e-5f);
  const std::size_t shin = static_cast<std::size_t>(body.skeleton.find("shin_l"));
  EXPECT_GT((p1.joints[shin].translation() - p0.joints[shin].translation()).norm(), 0.05f);
}

// The demo's default scene, stepped as the demo steps it, is never caught on its body.
TEST(Scenes, TheDefaultSceneIsNeverFlaggedOverstretched) {
  auto scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok());
  Result<Garment> g = Garment::create(scene->asset, scene->settings);
  ASSERT_TRUE(g.ok());
  Pose pose;
  for (int f = 0; f < scene->frames; ++f) {
    scene->pose_at(double(f + 1) / scene->fps, pose);
    const StepResult r = g->step(pose, Real(1 / scene->fps));
    ASSERT_TRUE(r.ok());
    ASSERT_FALSE(r.has(kWarnOverstretched)) << "frame " << f;
  }
}
