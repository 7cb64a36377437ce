// SPDX-License-Identifier: MIT
//
// Reliability: determinism, the extremes matrix with collisions, degenerate geometry, and every
// public entry point fed bad input (an error back, never a crash or a NaN).
#include <gtest/gtest.h>

#include <thread>

#include "clothsim/clothsim.h"
#include "clothsim/io/import.h"
#include "scenes.h"
#include "support/test_support.h"

using namespace clothsim;

namespace {

const Integrator kAll[] = {Integrator::kExplicitEuler, Integrator::kSymplecticEuler, Integrator::kVerlet,
                           Integrator::kXpbd,          Integrator::kImplicitEuler,   Integrator::kFastMassSpring};

std::uint64_t run_hash(const scenes::Scene& scene, const GarmentSettings& s, int frames) {
  auto g = Garment::create(scene.asset, s);
  EXPECT_TRUE(g.ok());
  Pose pose;
  for (int f = 0; f < frames; ++f) {
    scene.pose_at(double(f + 1) / scene.fps, pose);
    EXPECT_TRUE(g->step(pose, 1 / scene.fps).ok());
  }
  return hash_positions(g->positions());
}

constexpr Real kNaN = std::numeric_limits<Real>::quiet_NaN();

}  // namespace

TEST(Determinism, SameSceneSteppedTwiceGivesBitIdenticalPositions) {
  for (const char* name : {"character", "s2-drape", "s3-legs"}) {
    auto scene = scenes::make_scene(name);
    ASSERT_TRUE(scene.ok());
    for (Integrator i : {Integrator::kXpbd, Integrator::kImplicitEuler, Integrator::kFastMassSpring}) {
      GarmentSettings s = scene->settings;
      s.integrator = i;
      set_iterations(s, i == Integrator::kImplicitEuler ? 10 : 2);
      EXPECT_EQ(run_hash(scene.value(), s, 60), run_hash(scene.value(), s, 60)) << name << " " << to_string(i);
    }
  }
}

TEST(Determinism, ResetAndReplayGivesTheSameHash) {
  auto scene = scenes::make_scene("s3-legs");
  auto g = Garment::create(scene->asset, scene->settings);
  Pose pose;
  std::uint64_t first = 0;
  for (int pass = 0; pass < 2; ++pass) {
    scene->pose_at(1.0 / 60, pose);
    ASSERT_TRUE(g->reset(pose).ok());
    for (int f = 1; f < 60; ++f) {
      scene->pose_at(double(f + 1) / 60, pose);
      ASSERT_TRUE(g->step(pose, 1 / 60.f).ok());
    }
    if (pass == 0) first = hash_positions(g->positions());
  }
  EXPECT_EQ(first, hash_positions(g->positions()));
}

TEST(Determinism, GarmentsSharingAnAssetOnTwoThreadsMatchOneThread) {
  auto scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok());
  const std::uint64_t sequential = run_hash(scene.value(), scene->settings, 60);
  std::uint64_t a = 0, b = 0;
  std::thread ta([&] { a = run_hash(scene.value(), scene->settings, 60); });
  std::thread tb([&] { b = run_hash(scene.value(), scene->settings, 60); });
  ta.join();
  tb.join();
  EXPECT_EQ(a, sequential);
  EXPECT_EQ(b, sequential);
}

TEST(Extremes, WithCollisionsNoNaNEverReachesTheOutput) {
  const TriangleMesh m = scenes::make_grid(8, 8, Vec3(-0.2f, 0.5f, -0.2f), Vec3(0.4f, 0, 0), Vec3(0, 0, 0.4f));
  WorldColliders world;  // a thin box, a bumpy height field and a mesh of the cloth's own shape, in its way
  ASSERT_TRUE(world.add_shape(ColliderShape::box(Vec3(0.1f, 0.002f, 0.1f)), Transform(Eigen::Translation<Real, 3>(0, 0.4f, 0))).ok());
  ASSERT_TRUE(world.add_height_field(HeightField{3, 3, 0.3f, {0.3f, 0.2f, 0.3f, 0.2f, 0.25f, 0.2f, 0.3f, 0.2f, 0.3f}},
                                     Transform(Eigen::Translation<Real, 3>(-0.3f, 0, -0.3f)))
                  .ok());
  ASSERT_TRUE(world.add_mesh(m, Transform(Eigen::Translation<Real, 3>(0, -0.15f, 0))).ok());
  for (Real stiffness : {1.0f, 1e4f, 1e9f})
    for (Real mass : {1e-6f, 1e-2f, 10.0f}) {
      BuildSettings b;
      b.springs.total_mass = mass * 64;
      b.springs.structural_stiffness = stiffness;
      b.springs.shear_stiffness = stiffness;
      b.springs.bend_stiffness = stiffness / 10;
      ColliderProxy sphere;
      sphere.shape = ColliderShape::sphere(0.15f);
      sphere.local = Transform(Eigen::Translation<Real, 3>(0, 0.3f, 0));
      b.proxies.push_back(sphere);
      ColliderProxy floor;
      floor.shape = ColliderShape::plane();
      b.proxies.push_back(floor);
      // A tapered capsule is a convex hull to FCL: its GJK is the path the fuzzer found asserting.
      ColliderProxy cone;
      cone.shape = ColliderShape::tapered_capsule(0.08f, 0.03f, 0.1f);
      cone.local = Transform(Eigen::Translation<Real, 3>(0.1f, 0.35f, 0));
      b.proxies.push_back(cone);
      auto asset = build_cloth(m, {Pin{0, kWorldJoint}}, b);
      ASSERT_TRUE(asset.ok()) << asset.message();
      for (Real dt : {1e-4f, 1.0f / 60, 0.1f})
        for (Integrator i : kAll)
          for (CollisionPath path : {CollisionPath::kClosedForm, CollisionPath::kFclOnly}) {
            const bool corner = (stiffness == 1.0f || stiffness == 1e9f) && (mass == 1e-6f || mass == 10.0f);
            if (path == CollisionPath::kFclOnly && !corner) continue;  // FCL is slow: the corners suffice
            GarmentSettings s;
            s.integrator = i;
            set_iterations(s, i == Integrator::kImplicitEuler ? 20 : 4);
            s.collision.path = path;
            s.self_collision.enabled = corner && path == CollisionPath::kClosedForm;  // the corners once with it on
            auto g = Garment::create(asset.value(), s);
            if (corner) g->set_world_colliders(&world);  // the corners once with the world's too
            const Pose pose;
            for (int f = 0; f < 30; ++f) {
              const StepResult r = g->step(pose, dt);
              ASSERT_TRUE(r.ok());
              EXPECT_FALSE(r.has(kWarnCollisionBackend));
              for (const Vec3& p : g->positions())
                ASSERT_TRUE(p.allFinite()) << to_string(i) << " k=" << stiffness << " m=" << mass << " dt=" << dt;
              for (const Vec3& n : g->normals()) ASSERT_TRUE(n.allFinite());
            }
          }
    }
}

TEST(Extremes, WithoutASpeedLimitADivergedStateIsResetBeforeItOverflowsTheFloatOutput) {
  // The state is double and the output float: with no speed limit, a 1e30 m/s wind on absurd
  // stiffness drove the state past 1e38 (float infinity) while it was still finite in double.
  // Found by fuzz_step; every value here passes validation on its own.
  const TriangleMesh m = scenes::make_grid(6, 6, Vec3(-0.2f, 0.5f, -0.2f), Vec3(0.4f, 0, 0), Vec3(0, 0, 0.4f));
  BuildSettings b;
  b.springs.structural_stiffness = b.springs.shear_stiffness = b.springs.bend_stiffness = b.springs.dihedral_stiffness = 2e38f;
  b.springs.total_mass = b.springs.density = 2e38f;
  b.springs.bend = BendModel::kDihedral;
  b.springs.tethers = true;
  ColliderProxy box;  // FCL's sphere–box test aborts on a non-finite point: it must never get one
  box.shape = ColliderShape::box(Vec3(0.7f, 0.7f, 0.7f));
  b.proxies.push_back(box);
  auto asset = build_cloth(m, {Pin{0, kWorldJoint}}, b);
  ASSERT_TRUE(asset.ok());
  for (Integrator i : kAll) {
    GarmentSettings s;
    s.integrator = i;
    s.collision.path = CollisionPath::kFclOnly;
    s.max_speed = std::numeric_limits<Real>::infinity();
    s.stiffness_scale = 2e38f;
    s.wind.velocity = Vec3(2e38f, 2e38f, -1e38f);
    s.wind.gust_amplitude = s.wind.turbulence = s.collision.thickness = 2e38f;
    s.linear_damping = 2.5f;
    s.substeps = 2;
    set_iterations(s, 2);
    auto g = Garment::create(asset.value(), s);
    ASSERT_TRUE(g.ok()) << g.message();
    bool reset = false;
    for (int f = 0; f < 10; ++f) {
      const StepResult r = g->step(Pose{}, 0.1f);
      ASSERT_TRUE(r.ok());
      reset = reset || r.has(kWarnUnstableReset);
      for (const Vec3& p : g->positions()) ASSERT_TRUE(p.allFinite()) << to_string(i) << " frame " << f;
      for (const Vec3& n : g->normals()) ASSERT_TRUE(n.allFinite()) << to_string(i) << " frame " << f;
    }
    // The explicit integrators cannot survive this; the implicit ones may (finite output is the promise).
    if (i == Integrator::kExplicitEuler || i == Integrator::kSymplecticEuler || i == Integrator::kVerlet) {
      EXPECT_TRUE(reset) << to_string(i);
    }
  }
}

TEST(Extremes, AHugeFrameTimeIsSplitThenClampedNotOverflowed) {
  // dt / max_dt overflowed float and then int before it was clamped. Found by fuzz_step.
  const TriangleMesh m = scenes::make_grid(4, 4, Vec3(0, 1, 0), Vec3(0.3f, 0, 0), Vec3(0, -0.3f, 0));
  auto asset = build_cloth(m, {Pin{0, kWorldJoint}}, BuildSettings{});
  ASSERT_TRUE(asset.ok());
  GarmentSettings s;
  s.max_dt = 1e-4f;
  auto g = Garment::create(asset.value(), s);
  const StepResult r = g->step(Pose{}, 3e38f);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.has(kWarnDtSplit));
  EXPECT_TRUE(r.has(kWarnDtClamped));
  for (const Vec3& p : g->positions()) ASSERT_TRUE(p.allFinite());
}

TEST(Extremes, DegenerateGeometryStaysFinite) {
  // A strip with coincident vertices (a zero-length edge between them), a zero-area triangle,
  // and a quad folded flat onto itself (dihedral angle π), pinned at one corner.
  TriangleMesh m;
  m.positions = {Vec3(0, 1, 0), Vec3(0.1f, 1, 0), Vec3(0, 0.9f, 0), Vec3(0.1f, 0.9f, 0), Vec3(0.1f, 0.9f, 0),
                 Vec3(0.2f, 0.9f, 0), Vec3(0.3f, 0.9f, 0), Vec3(0.05f, 1, 0)};
  m.triangles = {{{0, 2, 1}}, {{1, 2, 3}}, {{1, 4, 5}}, {{4, 6, 5}}, {{5, 6, 3}}, {{0, 7, 1}} /* zero area */};
  // Folded flat: a second quad on top of the first, sharing edge 1–2 and its wing lying over 0.
  m.positions.push_back(Vec3(0, 1, 0));
  m.triangles.push_back({{2, 1, 8}});
  for (BendModel bend : {BendModel::kDistance, BendModel::kDihedral}) {
    BuildSettings b;
    b.springs.total_mass = 0.01f;
    b.springs.bend = bend;
    auto asset = build_cloth(m, {Pin{0, kWorldJoint}}, b);
    ASSERT_TRUE(asset.ok()) << asset.message();
    EXPECT_FALSE(asset.value()->warnings.empty());  // the zero-area triangle was dropped
    for (Integrator i : kAll)
      for (bool self_collision : {false, true}) {
        auto g = Garment::create(asset.value(), GarmentSettings{});
        GarmentSettings s;
        s.integrator = i;
        s.self_collision.enabled = self_collision;  // coincident corners and a quad folded flat onto itself
        ASSERT_TRUE(g->set_settings(s).ok());
        for (int f = 0; f < 60; ++f) {
          ASSERT_TRUE(g->step(Pose{}, 1 / 60.f).ok());
          for (const Vec3& p : g->positions()) ASSERT_TRUE(p.allFinite()) << to_string(i);
          for (const Vec3& n : g->normals()) ASSERT_TRUE(n.allFinite()) << to_string(i);
        }
      }
  }
}

TEST(Extremes, AParticleExactlyOnACapsuleAxisIsPushedOutFinitely) {
  // The cloth's centre vertex sits exactly on the capsule's axis: the push-out direction is
  // undefined there, and must come out as the documented fixed perpendicular.
  const TriangleMesh m = scenes::make_grid(5, 5, Vec3(-0.2f, 0, -0.2f), Vec3(0.4f, 0, 0), Vec3(0, 0, 0.4f));
  BuildSettings b;
  b.springs.total_mass = 0.05f;
  ColliderProxy capsule;
  capsule.shape = ColliderShape::capsule(0.05f, 0.3f);
  b.proxies.push_back(capsule);  // axis along y through the origin, where vertex 12 is
  auto asset = build_cloth(m, {}, b);
  ASSERT_TRUE(asset.ok());
  GarmentSettings s;
  s.gravity.setZero();
  auto g = Garment::create(asset.value(), s);
  ASSERT_TRUE(g->step(Pose{}, 1 / 60.f).ok());
  const Vec3 centre = g->positions()[12];
  EXPECT_TRUE(centre.allFinite());
  EXPECT_GE(Vec2(centre.x(), centre.z()).norm(), 0.05f - 1e-4f);  // outside the capsule
}

TEST(BadInput, EveryEntryPointReturnsAnError) {
  const Body body = test::make_cylinder_body(2, 0.1f);
  const TriangleMesh cloth = test::make_square(4, 0.3f, 0.5f);
  // build_garment
  Body nan_body = body;
  nan_body.skin.mesh.positions[3].x() = kNaN;
  EXPECT_FALSE(build_garment(nan_body, cloth).ok());
  TriangleMesh far_cloth = cloth;  // finite, but its cross products overflow float (found by fuzz_step)
  far_cloth.positions[2].y() = 3e38f;
  EXPECT_FALSE(build_garment(body, far_cloth).ok());
  EXPECT_FALSE(build_cloth(far_cloth, {}, BuildSettings{}).ok());
  Body bad_joint = body;
  bad_joint.skin.weights[2].joints[0] = 9;
  EXPECT_FALSE(build_garment(bad_joint, cloth).ok());
  Body bad_inverse = body;
  bad_inverse.skeleton.inverse_bind[1].matrix().setZero();
  EXPECT_FALSE(build_garment(bad_inverse, cloth).ok());
  BuildSettings b;
  b.springs.vertex_mass_scale = {1, 2};
  EXPECT_FALSE(build_cloth(cloth, {}, b).ok());
  b = {};
  b.springs.vertex_mass_scale.assign(cloth.vertex_count(), 0);
  EXPECT_FALSE(build_cloth(cloth, {}, b).ok());
  b = {};
  b.springs.vertex_stiffness_scale.assign(cloth.vertex_count(), kNaN);
  EXPECT_FALSE(build_cloth(cloth, {}, b).ok());
  b = {};
  b.springs.density = -1;
  EXPECT_FALSE(build_cloth(cloth, {}, b).ok());
  b = {};
  b.springs.structural_stiffness = kNaN;
  EXPECT_FALSE(build_cloth(cloth, {}, b).ok());
  b = {};
  ColliderProxy nan_proxy;
  nan_proxy.local.matrix()(0, 3) = kNaN;
  b.proxies.push_back(nan_proxy);
  EXPECT_FALSE(build_cloth(cloth, {}, b).ok());
  b = {};
  b.regions.tight_factor = -1;
  EXPECT_FALSE(build_garment(body, cloth, b).ok());
  b = {};
  b.transfer.search_radius = -1;
  EXPECT_FALSE(build_garment(body, cloth, b).ok());
  b = {};
  b.proxy_trim.reach = kNaN;
  EXPECT_FALSE(build_garment(body, cloth, b).ok());
  // build_strands
  BuildSettings strands;
  strands.springs.total_mass = 1;
  EXPECT_FALSE(build_strands({}, {}, {}, strands).ok());
  EXPECT_FALSE(build_strands({Vec3::Zero(), Vec3::UnitX()}, {{0, 5}}, {}, strands).ok());
  EXPECT_FALSE(build_strands({Vec3::Zero(), Vec3(kNaN, 0, 0)}, {{0, 1}}, {}, strands).ok());
  EXPECT_FALSE(build_strands({Vec3::Zero(), Vec3::UnitX()}, {{0, 1}}, {}, BuildSettings{}).ok());  // no total mass
  // Lower-level builders
  const BodySurface surface(body);
  const Body no_triangles;
  EXPECT_FALSE(classify_regions(BodySurface(no_triangles), cloth, RegionSettings{}).ok());
  const std::vector<ClosestPoint> wrong(2);
  EXPECT_FALSE(transfer_skin_weights(surface, cloth, SkinTransferSettings{}, &wrong).ok());
  const std::vector<std::uint8_t> two(2, 1);
  EXPECT_FALSE(build_spring_network(cloth, two, std::vector<std::uint8_t>(cloth.vertex_count(), 0), SpringNetworkSettings{}).ok());
  EXPECT_FALSE(build_spring_network(cloth, {}, two, SpringNetworkSettings{}).ok());
  // Queries
  EXPECT_FALSE(signed_distance(ColliderShape::sphere(0.1f), Transform::Identity(), Vec3(kNaN, 0, 0)).ok());
  EXPECT_FALSE(validate_shape(ColliderShape::sphere(2e38f)).ok());  // finite, but r² overflows float
  EXPECT_FALSE(signed_distance(ColliderShape::box(Vec3::Ones()), Transform::Identity(), Vec3(1e30f, 0, 0), DistancePath::kFcl).ok());
  EXPECT_FALSE(signed_distance(ColliderShape::sphere(-1), Transform::Identity(), Vec3::Zero(), DistancePath::kFcl).ok());
  Transform nan_transform = Transform::Identity();
  nan_transform(1, 1) = kNaN;
  EXPECT_FALSE(signed_distance(ColliderShape::box(Vec3::Ones()), nan_transform, Vec3::Zero(), DistancePath::kFcl).ok());
  // Garment
  auto asset = build_garment(body, test::make_square(4, 0.3f, 0.5f));
  ASSERT_TRUE(asset.ok()) << asset.message();
  EXPECT_FALSE(Garment::create(nullptr).ok());
  GarmentSettings bad;
  bad.max_speed = -1;
  EXPECT_FALSE(Garment::create(asset.value(), bad).ok());
  auto g = Garment::create(asset.value());
  ASSERT_TRUE(g.ok());
  Pose wrong_size;
  wrong_size.joints.resize(7);
  EXPECT_FALSE(g->step(wrong_size, 1 / 60.f).ok());
  EXPECT_FALSE(g->reset(wrong_size).ok());
  EXPECT_FALSE(g->teleport(wrong_size).ok());
  // Finite but far enough to overflow float skinning (found by fuzz_step): an error, not infinity.
  Pose far = bind_pose(body.skeleton);
  far.world.translation().x() = 1e20f;
  EXPECT_EQ(g->step(far, 1 / 60.f).status, StepStatus::kInvalidPose);
  EXPECT_FALSE(g->teleport(far).ok());
  EXPECT_FALSE(g->set_velocities(std::vector<Vec3>(3)).ok());
  EXPECT_FALSE(g->set_velocities(std::vector<Vec3>(asset.value()->vertex_count(), Vec3(kNaN, 0, 0))).ok());
  EXPECT_FALSE(g->set_world_proxy(99, Transform::Identity()).ok());
  float small[3];
  EXPECT_FALSE(g->copy_positions(small, 12, sizeof small).ok());
  for (const Vec3& p : g->positions()) EXPECT_TRUE(p.allFinite());
  // Validators
  EXPECT_FALSE(validate_pose(wrong_size, 2).ok());
  Skeleton empty;
  EXPECT_FALSE(validate_skeleton(empty).ok());
  AnimationClip clip;
  clip.channels.push_back(JointChannel{});
  EXPECT_FALSE(validate_clip(clip, body.skeleton).ok());
}

// A garment in other units than its body is refused with the likely unit named: the DiffAvatar
// t-shirt is in centimetres, read here as metres (100x CesiumMan's size), and so is the
// mannequin's skirt scaled up 100x (the procedural case, which needs no shared data).
TEST(BadInput, AGarmentInOtherUnitsIsRefusedNamingTheLikelyUnit) {
  const std::shared_ptr<const Body> mannequin = scenes::mannequin();
  Result<TriangleMesh> skirt = make_skirt(*mannequin);
  ASSERT_TRUE(skirt.ok());
  TriangleMesh huge = skirt.value();
  for (Vec3& p : huge.positions) p *= Real(100);
  Result<std::shared_ptr<const GarmentAsset>> big = build_garment(*mannequin, huge);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.message().find("centimetres"), std::string::npos) << big.message();

  CLOTHSIM_REQUIRE_DATA(body_path, "khronos-gltf/CesiumMan/CesiumMan.glb");
  CLOTHSIM_REQUIRE_DATA(tshirt_path, "diffavatar/tshirt.obj");
  Result<Body> body = io::load_body(body_path.string());
  Result<io::ImportedGarment> tshirt = io::load_garment(tshirt_path.string());  // metres: wrong
  ASSERT_TRUE(body.ok() && tshirt.ok());
  Result<std::shared_ptr<const GarmentAsset>> asset = build_garment(body.value(), tshirt->mesh);
  ASSERT_FALSE(asset.ok());
  EXPECT_NE(asset.message().find("centimetres"), std::string::npos) << asset.message();
}

// Reading the value of an error is a programming error: in every build it stops the program with
// the error's message (never std::bad_variant_access, never a silent abort), through the
// replaceable assert handler.
TEST(BadInput, ValueOfAnErrorStopsWithTheErrorsMessageInEveryBuild) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH((void)Result<int>(make_error(ErrorCode::kIoError, "no such file")).value(),
               "Result::value\\(\\) on an error: no such file");
  EXPECT_DEATH((void)Result<int>(3).error(), "Result::error\\(\\) on a value");
  EXPECT_DEATH((void)Status().error(), "Result::error\\(\\) on a value");

  struct Reported {};
  static std::string seen;
  const AssertHandler previous = set_assert_handler([](const char*, const char* message, const char*, int) {
    seen = message;
    throw Reported{};
  });
  EXPECT_THROW((void)Result<std::string>(make_error(ErrorCode::kParseError, "bad line 3")).value(), Reported);
  set_assert_handler(previous);
  EXPECT_EQ(seen, "Result::value() on an error: bad line 3");
  const Result<int> fine(7);
  EXPECT_EQ(fine.value(), 7);
}
