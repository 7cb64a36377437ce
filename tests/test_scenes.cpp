// SPDX-License-Identifier: MIT
//
// The scene library builds the scenes of benchmark-scenes.md with their exact sizes and motion;
// the built-in offset garments lie outside the mannequin.
#include <gtest/gtest.h>

#include "clothsim/clothsim.h"
#include "scenes.h"
#include "support/test_support.h"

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

namespace {

// The character scene for `frames` frames with its walk placed at `far` along x and z: with
// `follow` the pose's origin sits on the character every frame (its world transform keeps only
// the rotation), else the far placement goes into the float world transform. Returns the last
// positions relative to the character, and the max strain.
struct FarRun {
  std::vector<Vec3> relative;
  Real strain = 0;
};
FarRun walk_far_away(double far, bool follow, int frames, KernelPath kernels = KernelPath::kAuto) {
  scenes::Scene scene = scenes::make_scene("character").value();
  scene.settings.kernels = kernels;
  Garment g = Garment::create(scene.asset, scene.settings).value();
  Pose pose;
  DVec3 character = DVec3::Zero();
  for (int f = 0; f < frames; ++f) {
    scene.pose_at((f + 1) / 60.0, pose);
    character = DVec3(far, 0, far) + pose.world.translation().cast<double>();
    if (follow) {
      pose.origin = character;
      pose.world.translation().setZero();
    } else {
      pose.world.translation() = character.cast<Real>();
    }
    EXPECT_TRUE(g.step(pose, Real(1.0 / 60.0)).ok());
  }
  std::vector<DVec3> world(g.positions().size());
  EXPECT_TRUE(g.copy_world_positions(Span<DVec3>(world)).ok());
  FarRun out;
  for (const DVec3& p : world) out.relative.push_back((p - character).cast<Real>());
  out.strain = structural_strain(g.asset(), g.positions()).max;
  return out;
}

Real largest_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  Real d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

}  // namespace

TEST(Origin, ACharacterFarFromTheWorldOriginWalksAsItDoesAtTheOrigin) {
  const int frames = 90;
  // The same walk with the origin on the character: what the solver sees does not depend on
  // where in the world that is (the rest is the double rounding of far + a few metres).
  // XPBD's float passes too (KernelPath::kFloat): their positions are relative to the cloth.
  for (KernelPath kernels : {KernelPath::kAuto, KernelPath::kFloat}) {
    const FarRun home = walk_far_away(0, true, frames, kernels);
    for (double far : {1e5, 1e7}) {
      const FarRun away = walk_far_away(far, true, frames, kernels);
      EXPECT_LT(largest_difference(home.relative, away.relative), 1e-5f) << far << (kernels == KernelPath::kFloat ? " float" : "");
      EXPECT_NEAR(away.strain, home.strain, 1e-6f) << far;
    }
  }
  const FarRun home = walk_far_away(0, true, frames);
  // Without the origin, float world coordinates (8 mm apart at 10⁵ m) tear the cloth.
  const FarRun lost = walk_far_away(1e5, false, frames);
  EXPECT_GT(lost.strain, 5 * home.strain);
  EXPECT_GT(largest_difference(home.relative, lost.relative), 1e-3f);
}

TEST(Origin, TheOutputIsRelativeToTheLastPosesOrigin) {
  scenes::Scene scene = scenes::make_scene("character").value();
  Garment g = Garment::create(scene.asset, scene.settings).value();
  Pose pose;
  scene.pose_at(1 / 60.0, pose);
  pose.origin = DVec3(3e6, -2, 5e5);
  ASSERT_TRUE(g.step(pose, Real(1.0 / 60.0)).ok());
  EXPECT_EQ(g.origin(), pose.origin);
  std::vector<DVec3> world(g.positions().size());
  ASSERT_TRUE(g.copy_world_positions(Span<DVec3>(world)).ok());
  for (std::size_t v = 0; v < world.size(); ++v) EXPECT_EQ(world[v], pose.origin + g.positions()[v].cast<double>());
  std::vector<DVec3> short_buffer(3);
  EXPECT_FALSE(g.copy_world_positions(Span<DVec3>(short_buffer)).ok());
  // A saved state keeps its origin.
  std::vector<std::uint8_t> saved;
  ASSERT_TRUE(g.save_state(saved).ok());
  Garment other = Garment::create(scene.asset, scene.settings).value();
  ASSERT_TRUE(other.restore_state(saved).ok());
  EXPECT_EQ(other.origin(), pose.origin);
}

// The t-shirt and the trousers are offset surfaces of the skin; on a body of overlapping parts
// (the mannequin's) a sign taken from the nearest face's normal grew a sheet inside the body:
// 20 % of their vertices, up to 97 mm deep. By the skin's winding number, almost none.
TEST(BuiltinGarments, OffsetGarmentsLieOutsideTheMannequin) {
  const std::shared_ptr<const Body> body = scenes::mannequin();
  const WindingNumber inside(body->skin.mesh.positions, body->skin.mesh.triangles);
  const TriangleBvh skin(body->skin.mesh.positions, body->skin.mesh.triangles);
  for (const char* name : {"tshirt", "trousers"}) {
    Result<TriangleMesh> garment = make_builtin_garment(*body, name);
    ASSERT_TRUE(garment.ok()) << garment.message();
    std::size_t count = 0;
    Real deepest = 0;
    for (const Vec3& p : garment->positions)
      if (inside.at(p) > 0.5f) {
        ++count;
        deepest = std::max(deepest, skin.closest_point(p).distance);
      }
    EXPECT_LT(count * 50, garment->positions.size()) << name << ": " << count << " vertices inside";
    EXPECT_LT(deepest, 0.015f) << name;
  }
}

// The raylib robot's hips mesh ends at its hip joint, above the tube's lowest rings: the tube
// was refused ("found no body surface around the torso"). Below the last section it finds it now
// goes straight down; above, it is the tube of the whole body, to the bit.
TEST(BuiltinGarments, TheTubeGoesOnStraightBelowATorsoThatEndsAtTheHips) {
  const std::shared_ptr<const Body> whole = scenes::mannequin();
  Body cut = *whole;
  const Real hip_y = find_landmarks(*whole).value().pelvis_position.y();
  cut.skin.mesh.triangles.clear();
  for (const Triangle& t : whole->skin.mesh.triangles) {
    const auto above = [&](int k) { return whole->skin.mesh.positions[t.v[k]].y() >= hip_y; };
    if (above(0) || above(1) || above(2)) cut.skin.mesh.triangles.push_back(t);
  }
  const SectionGarmentOptions o;
  const TriangleMesh full = make_torso_tube(*whole, o).value();
  Result<TriangleMesh> tube = make_torso_tube(cut, o);
  ASSERT_TRUE(tube.ok()) << tube.message();
  ASSERT_EQ(tube->positions.size(), full.positions.size());
  const auto at = [&](const TriangleMesh& m, int ring, int k) { return m.positions[std::size_t(ring * o.around + k)]; };
  int same_rings = 0;
  for (int r = 0; r < o.rings; ++r) {
    bool same = true;
    for (int k = 0; k < o.around; ++k) same = same && at(*tube, r, k) == at(full, r, k);
    if (!same) break;
    ++same_rings;
  }
  EXPECT_GE(same_rings, o.rings / 2) << "the rings above the cut are the whole body's";
  EXPECT_LT(same_rings, o.rings) << "the cut reaches the lowest rings";
  const Vec3 axis = find_landmarks(*whole).value().pelvis_position;
  for (int k = 0; k < o.around; ++k) {  // the last two rings: one radius, straight down
    const Vec3 a = at(*tube, o.rings - 2, k) - axis, b = at(*tube, o.rings - 1, k) - axis;
    EXPECT_NEAR(std::hypot(a.x(), a.z()), std::hypot(b.x(), b.z()), 1e-5f) << k;
    EXPECT_LT(b.y(), a.y());
  }
}

// Bodies whose chest is more than two joints from the pelvis: the dwarf's spine has five joints,
// BCN_Epileptic's runs beside its legs' branch. The tube and the cape were refused ("found no body
// surface"): their sections counted the pelvis and two joints around it only, not the spine.
TEST(BuiltinGarments, TheTorsoSectionsFollowALongSpine) {
  CLOTHSIM_REQUIRE_DATA(dwarf_file, "assimp-nonbsd/X/dwarf.x");
  CLOTHSIM_REQUIRE_DATA(bcn_file, "assimp/X/BCN_Epileptic.X");
  io::ImportSettings cm;
  cm.units = io::Units::kCentimetres;
  for (const auto& [file, settings] : {std::pair{dwarf_file, cm}, std::pair{bcn_file, io::ImportSettings{}}}) {
    Result<Body> body = io::load_body(file.string(), settings);
    ASSERT_TRUE(body.ok()) << body.message();
    for (const char* name : {"tube", "cape"}) {
      Result<TriangleMesh> garment = make_builtin_garment(*body, name);
      ASSERT_TRUE(garment.ok()) << file << " " << name << ": " << garment.message();
      Result<std::shared_ptr<const GarmentAsset>> asset = build_garment(*body, *garment, builtin_build_settings(*body, name).value());
      EXPECT_TRUE(asset.ok()) << file << " " << name << ": " << asset.message();
    }
  }
}

// A static mesh (one joint, as io::load_body makes of an OBJ) has no legs to find: the reason says
// so, not "found no joint the legs hang from" (arcsim/guy.obj).
TEST(BuiltinGarments, AStaticBodyIsRefusedForHavingNoSkeleton) {
  const Body body = test::make_cylinder_body(1, 0.15f, 0, 1.7f);
  for (const char* name : {"skirt", "tshirt"}) {
    Result<TriangleMesh> garment = make_builtin_garment(body, name);
    ASSERT_FALSE(garment.ok()) << name;
    EXPECT_NE(garment.message().find("no skeleton"), std::string::npos) << garment.message();
  }
}

// The tube's top lies against the mannequin's hanging arms: skinned from the body surface it lies
// on, 784 of its 1008 vertices followed an arm and the walk stretched it ×3.7. With its build
// settings (no arm joint followed) it stays within the cloth's own stretch.
TEST(BuiltinGarments, TheTubeDoesNotFollowTheArmsItLiesAgainst) {
  Result<scenes::Scene> scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok());
  const Body& body = *scene->body;
  const TriangleMesh tube = make_builtin_garment(body, "tube").value();
  Real peak[2] = {0, 0};
  for (int own = 0; own < 2; ++own) {
    const BuildSettings build = own ? builtin_build_settings(body, "tube").value() : BuildSettings{};
    Result<std::shared_ptr<const GarmentAsset>> asset = build_garment(body, tube, build);
    ASSERT_TRUE(asset.ok()) << asset.message();
    Garment g = Garment::create(asset.value(), scene->settings).value();
    Pose pose;
    for (int f = 0; f < 40; ++f) {
      scene->pose_at(double(f + 1) / 60, pose);
      ASSERT_TRUE(g.step(pose, Real(1) / 60).ok());
      peak[own] = std::max(peak[own], structural_strain(*asset.value(), g.positions()).max);
    }
  }
  EXPECT_GT(peak[0], 1.5f) << "following the arms should tear it";
  EXPECT_LT(peak[1], 0.5f);
  EXPECT_TRUE(builtin_build_settings(body, "tshirt")->transfer.follow_joints.empty()) << "the sleeves follow the arms";
  EXPECT_TRUE(builtin_build_settings(body, "cape")->transfer.follow_joints.empty()) << "its top follows the shoulders";
  EXPECT_FALSE(builtin_build_settings(body, "scarf").ok());
}
