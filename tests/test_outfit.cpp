// SPDX-License-Identifier: MIT
//
// Layered outfits: the built-in cape over the built-in tube on the walking mannequin stays
// over it (and does not without the layers), the inner garment moves as it would alone (one
// way), and bad layers are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "clothsim/clothsim.h"
#include "scenes.h"

using namespace clothsim;

namespace {

constexpr Real kDt = Real(1) / 60;

struct TubeAndCape {
  scenes::Scene scene;
  std::shared_ptr<const GarmentAsset> tube, cape;
};

TubeAndCape tube_and_cape() {
  Result<scenes::Scene> scene = scenes::make_scene("character");
  EXPECT_TRUE(scene.ok()) << scene.message();
  const Body& body = *scene->body;
  Result<std::shared_ptr<const GarmentAsset>> tube =
      build_garment(body, make_builtin_garment(body, "tube").value(), builtin_build_settings(body, "tube").value());
  Result<std::shared_ptr<const GarmentAsset>> cape =
      build_garment(body, make_builtin_garment(body, "cape").value(), builtin_build_settings(body, "cape").value());
  EXPECT_TRUE(tube.ok() && cape.ok());
  return TubeAndCape{std::move(scene.value()), tube.value(), cape.value()};
}

}  // namespace

// 300 frames of the walk: the cape's vertices under the tube, worst frame after the 10th.
TEST(Outfit, TheCapeStaysOverTheTubeOnTheWalkingMannequin) {
  const TubeAndCape t = tube_and_cape();
  const auto worst = [&](bool layered) {
    Outfit outfit;
    EXPECT_TRUE(outfit.add(Garment::create(t.tube, t.scene.settings).value()).ok());
    EXPECT_TRUE(outfit.add(Garment::create(t.cape, t.scene.settings).value()).ok());
    if (!layered) {
      EXPECT_TRUE(outfit.layer(1).set_inner_layers({}).ok());
    }
    Pose pose;
    std::size_t most = 0;
    std::uint64_t contacts = 0;
    for (int f = 0; f < 300; ++f) {
      t.scene.pose_at(double(f + 1) * kDt, pose);
      const StepResult r = outfit.step(pose, kDt);
      EXPECT_TRUE(r.ok()) << r.message;
      contacts += outfit.layer(1).stats().layer_contacts;
      EXPECT_EQ(outfit.layer(0).stats().layer_tests, 0u);  // the innermost has nothing under it
      if (f >= 10) most = std::max(most, layer_penetrations(outfit.layer(1), outfit.layer(0), t.scene.settings.collision.thickness));
    }
    EXPECT_EQ(contacts > 0, layered);
    return most;
  };
  EXPECT_EQ(worst(true), 0u);
  EXPECT_GT(worst(false), 20u);
}

// One way: the tube in the outfit moves bit for bit as the tube alone.
TEST(Outfit, TheInnerGarmentMovesAsItWouldAlone) {
  const TubeAndCape t = tube_and_cape();
  Outfit outfit;
  ASSERT_TRUE(outfit.add(Garment::create(t.tube, t.scene.settings).value()).ok());
  ASSERT_TRUE(outfit.add(Garment::create(t.cape, t.scene.settings).value()).ok());
  Garment alone = Garment::create(t.tube, t.scene.settings).value();
  Pose pose;
  for (int f = 0; f < 30; ++f) {
    t.scene.pose_at(double(f + 1) * kDt, pose);
    ASSERT_TRUE(outfit.step(pose, kDt).ok());
    ASSERT_TRUE(alone.step(pose, kDt).ok());
  }
  EXPECT_EQ(hash_positions(outfit.layer(0).positions()), hash_positions(alone.positions()));
  EXPECT_NE(hash_positions(outfit.layer(1).positions()), hash_positions(outfit.layer(0).positions()));
}

TEST(Outfit, BadLayersAreRefusedWithAReason) {
  const TubeAndCape t = tube_and_cape();
  Garment tube = Garment::create(t.tube, t.scene.settings).value();
  Garment cape = Garment::create(t.cape, t.scene.settings).value();
  const std::vector<const Garment*> self = {&cape};
  EXPECT_FALSE(cape.set_inner_layers(self).ok());
  const std::vector<const Garment*> twice = {&tube, &tube};
  EXPECT_FALSE(cape.set_inner_layers(twice).ok());
  const std::vector<const Garment*> null = {nullptr};
  EXPECT_FALSE(cape.set_inner_layers(null).ok());
  const std::vector<const Garment*> under = {&tube};
  EXPECT_TRUE(cape.set_inner_layers(under).ok());
  EXPECT_TRUE(cape.set_inner_layers({}).ok());

  Outfit outfit;
  ASSERT_TRUE(outfit.add(std::move(tube)).ok());
  BuildSettings b;
  b.springs.total_mass = 0.1f;
  TriangleMesh square;
  square.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  square.triangles = {Triangle{{0, 1, 2}}};
  Result<std::shared_ptr<const GarmentAsset>> cloth = build_cloth(square, {}, b);  // no skeleton
  ASSERT_TRUE(cloth.ok());
  const Status refused = outfit.add(Garment::create(cloth.value()).value());
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("joints"), std::string::npos) << refused.message();
  EXPECT_EQ(outfit.size(), 1u);
}
