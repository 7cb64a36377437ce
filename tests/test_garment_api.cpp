// SPDX-License-Identifier: MIT
//
// The stepping API: build, create, step, reset, teleport, and every user-input error path.
#include <gtest/gtest.h>

#include <cstring>

#include "clothsim/clothsim.h"
#include "scenes.h"
#include "support/test_support.h"

using namespace clothsim;

namespace {

// A skirt-like tube around a cylinder body: its top is within the tight floor, the rest loose.
TriangleMesh make_sleeve(Real body_radius, int around = 24, int rings = 10) {
  TriangleMesh m;
  for (int r = 0; r < rings; ++r)
    for (int k = 0; k < around; ++k) {
      const Real a = 2 * kPi * Real(k) / Real(around);
      const Real radius = body_radius + 0.003f + 0.015f * Real(r);
      m.positions.push_back(Vec3(radius * std::cos(a), 0.9f - 0.05f * Real(r), radius * std::sin(a)));
    }
  for (int r = 0; r + 1 < rings; ++r)
    for (int k = 0; k < around; ++k) {
      const auto id = [&](int rr, int kk) { return static_cast<std::uint32_t>(rr * around + (kk % around)); };
      m.triangles.push_back({{id(r, k), id(r, k + 1), id(r + 1, k + 1)}});
      m.triangles.push_back({{id(r, k), id(r + 1, k + 1), id(r + 1, k)}});
    }
  return m;
}

struct Fixture {
  Body body = test::make_cylinder_body(3, 0.1f);
  std::shared_ptr<const GarmentAsset> asset;
  Fixture() {
    auto a = build_garment(body, make_sleeve(0.1f));
    EXPECT_TRUE(a.ok()) << a.message();
    asset = a.value();
  }
};

}  // namespace

TEST(BuildGarment, RejectsBadInputWithAReason) {
  const Body body = test::make_cylinder_body(2);
  TriangleMesh empty;
  auto r = build_garment(body, empty);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("no vertices"), std::string::npos) << r.message();

  TriangleMesh nan = make_sleeve(0.1f);
  nan.positions[5].z() = std::numeric_limits<Real>::quiet_NaN();
  r = build_garment(body, nan);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("non-finite"), std::string::npos) << r.message();

  TriangleMesh range = make_sleeve(0.1f);
  range.triangles[0].v[1] = 100000;
  EXPECT_FALSE(build_garment(body, range).ok());

  Body bad_weights = body;
  bad_weights.skin.weights[0].weights[0] = 0.3f;
  r = build_garment(bad_weights, make_sleeve(0.1f));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("sum to"), std::string::npos) << r.message();

  Body bad_parent = body;
  bad_parent.skeleton.parents[0] = 1;
  EXPECT_FALSE(build_garment(bad_parent, make_sleeve(0.1f)).ok());
}

TEST(BuildGarment, DropsDegenerateTrianglesWithAWarning) {
  const Body body = test::make_cylinder_body(2);
  TriangleMesh m = make_sleeve(0.1f);
  m.triangles.push_back({{0, 0, 1}});
  m.triangles.push_back({{2, 3, 2}});
  auto r = build_garment(body, m);
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_FALSE(r.value()->warnings.empty());
  EXPECT_NE(r.value()->warnings[0].find("dropped 2 degenerate"), std::string::npos);
  EXPECT_EQ(r.value()->mesh.triangles.size(), make_sleeve(0.1f).triangles.size());
}

TEST(BuildCloth, RejectsBadPins) {
  const TriangleMesh m = test::make_square(4, 1, 0);
  EXPECT_FALSE(build_cloth(m, {Pin{99, kWorldJoint}}).ok());
  EXPECT_FALSE(build_cloth(m, {Pin{0, -7}}).ok());
  auto ok = build_cloth(m, {Pin{0, kWorldJoint}, Pin{3, 2}});
  ASSERT_TRUE(ok.ok()) << ok.message();
  EXPECT_EQ(ok.value()->joint_count, 3u);
}

TEST(GarmentSettings, ValidationRejectsEachBadField) {
  EXPECT_TRUE(validate_settings(GarmentSettings{}).ok());
  const auto bad = [](auto mutate) {
    GarmentSettings s;
    mutate(s);
    return !validate_settings(s).ok();
  };
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.substeps = 0; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.xpbd.passes = 0; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.implicit_euler.max_cg_iterations = 0; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.implicit_euler.cg_tolerance = 0; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.fast_mass_spring.iterations = 0; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.integrator = static_cast<Integrator>(99); }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.kernels = static_cast<KernelPath>(7); }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.linear_damping = -1; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.gravity.x() = std::numeric_limits<Real>::quiet_NaN(); }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.wind.velocity.y() = std::numeric_limits<Real>::infinity(); }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.stiffness_scale = 0; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.inertia_scale = 1.5f; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.max_dt = 0; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.collision.thickness = -0.1f; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.collision.static_friction = std::numeric_limits<Real>::quiet_NaN(); }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.ease_in = -1; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.overstretch_limit = -0.5f; }));
  EXPECT_TRUE(bad([](GarmentSettings& s) { s.overstretch_frames = 0; }));
  Fixture f;
  auto g = Garment::create(f.asset);
  ASSERT_TRUE(g.ok());
  GarmentSettings s;
  s.substeps = -3;
  EXPECT_FALSE(g->set_settings(s).ok());
  EXPECT_EQ(g->settings().substeps, GarmentSettings{}.substeps);
  EXPECT_FALSE(Garment::create(nullptr).ok());
}

TEST(Step, InvalidPoseOrDtIsAnErrorAndLeavesTheStateUntouched) {
  Fixture f;
  auto g = Garment::create(f.asset);
  ASSERT_TRUE(g.ok());
  Pose pose = bind_pose(f.body.skeleton);
  ASSERT_TRUE(g->step(pose, 1 / 60.f).ok());
  const std::vector<Vec3> before(g->positions().begin(), g->positions().end());
  const auto unchanged = [&] {
    for (std::size_t i = 0; i < before.size(); ++i)
      if (before[i] != g->positions()[i]) return false;
    return true;
  };

  Pose short_pose = pose;
  short_pose.joints.pop_back();
  EXPECT_EQ(g->step(short_pose, 1 / 60.f).status, StepStatus::kInvalidPose);
  EXPECT_TRUE(unchanged());
  Pose nan_pose = pose;
  nan_pose.joints[1](0, 3) = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_EQ(g->step(nan_pose, 1 / 60.f).status, StepStatus::kInvalidPose);
  Pose nan_world = pose;
  nan_world.world(1, 1) = std::numeric_limits<Real>::infinity();
  EXPECT_EQ(g->step(nan_world, 1 / 60.f).status, StepStatus::kInvalidPose);
  Pose far_origin = pose;
  far_origin.origin.x() = 1e16;
  EXPECT_EQ(g->step(far_origin, 1 / 60.f).status, StepStatus::kInvalidPose);
  far_origin.origin.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(g->step(far_origin, 1 / 60.f).status, StepStatus::kInvalidPose);
  EXPECT_TRUE(unchanged());
  for (Real dt : {0.0f, -0.01f, std::numeric_limits<Real>::quiet_NaN(), std::numeric_limits<Real>::infinity()}) {
    const StepResult r = g->step(pose, dt);
    EXPECT_EQ(r.status, StepStatus::kInvalidDt);
    EXPECT_GT(std::strlen(r.message), 0u);
  }
  EXPECT_TRUE(unchanged());
  EXPECT_FALSE(g->reset(short_pose).ok());
  EXPECT_FALSE(g->teleport(nan_pose).ok());
  EXPECT_TRUE(unchanged());
}

TEST(Step, FrameHitchIsSplitOrClampedAndFlagged) {
  Fixture f;
  GarmentSettings s;
  s.max_dt = 1 / 30.f;
  s.max_dt_splits = 3;
  auto g = Garment::create(f.asset, s);
  const Pose pose = bind_pose(f.body.skeleton);
  ASSERT_TRUE(g->step(pose, 1 / 60.f).ok());
  StepResult r = g->step(pose, 0.06f);  // two max-dt steps
  EXPECT_TRUE(r.has(kWarnDtSplit));
  EXPECT_FALSE(r.has(kWarnDtClamped));
  EXPECT_EQ(g->stats().substeps, 2u * s.substeps);
  r = g->step(pose, 0.5f);  // more than 3 splits: clamped to 3 × max_dt
  EXPECT_TRUE(r.has(kWarnDtSplit));
  EXPECT_TRUE(r.has(kWarnDtClamped));
  s.dt_policy = DtPolicy::kClamp;
  ASSERT_TRUE(g->set_settings(s).ok());
  r = g->step(pose, 0.5f);
  EXPECT_TRUE(r.has(kWarnDtClamped));
  EXPECT_EQ(g->stats().substeps, static_cast<std::uint32_t>(s.substeps));
}

TEST(Step, TightVerticesEqualLinearBlendSkinning) {
  Fixture f;
  auto g = Garment::create(f.asset);
  Pose pose = bind_pose(f.body.skeleton);
  pose.joints[2] = pose.joints[2] * Transform(Eigen::AngleAxis<Real>(0.4f, Vec3::UnitX()));
  pose.world = Transform(Eigen::Translation<Real, 3>(1, 0, 0));
  ASSERT_TRUE(g->step(pose, 1 / 60.f).ok());
  std::vector<Transform> skin(f.body.skeleton.joint_count());
  compute_skin_matrices(f.body.skeleton.inverse_bind, pose, skin);
  const GarmentAsset& a = *f.asset;
  std::size_t tight = 0;
  for (std::size_t v = 0; v < a.vertex_count(); ++v) {
    if (a.regions.vertex_class[v] == VertexClass::kLoose) continue;
    ++tight;
    const SkinWeights& w = a.skin[v];
    Vec3 expected = Vec3::Zero();
    for (int k = 0; k < 4; ++k) expected += w.weights[k] * (skin[w.joints[k]] * a.mesh.positions[v]);
    EXPECT_LT((g->positions()[v] - expected).norm(), 1e-5f) << "vertex " << v;
  }
  EXPECT_GT(tight, 0u);
}

// The output stage's normals follow the one smooth-normal rule of compute_vertex_normals bit for
// bit (the faces around each vertex in the same order), on the walking character in a gusty wind.
TEST(Step, NormalsAreTheSmoothNormalRuleOnTheStepsPositions) {
  auto scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok());
  GarmentSettings s = scene->settings;
  s.wind.velocity = Vec3(3, 0, 0);
  s.wind.gust_amplitude = 0.3f;
  auto g = Garment::create(scene->asset, s);
  ASSERT_TRUE(g.ok());
  Pose pose;
  std::vector<Vec3> expected;
  for (int f = 0; f < 30; ++f) {
    scene->pose_at(double(f + 1) / scene->fps, pose);
    ASSERT_TRUE(g->step(pose, 1 / scene->fps).ok());
  }
  compute_vertex_normals(g->positions(), scene->asset->mesh.triangles, expected);
  ASSERT_EQ(expected.size(), g->normals().size());
  for (std::size_t v = 0; v < expected.size(); ++v) ASSERT_EQ(expected[v], g->normals()[v]) << "vertex " << v;
}

// The output stage sums four vertices' faces side by side: a vertex count that is not a multiple
// of four, faces collapsed to a point (no direction: zero) and sums whose square overflows float
// take the rule's other branches, lane by lane.
TEST(Step, NormalsFollowTheRuleOnCollapsedAndHugeFaces) {
  const TriangleMesh grid = scenes::make_grid(3, 5, Vec3(0, 1, 0), Vec3(1, 0, 0), Vec3(0, -1, 0));
  ASSERT_NE(grid.positions.size() % 4, 0u);
  auto asset = build_cloth(grid, {Pin{0, kWorldJoint}});
  ASSERT_TRUE(asset.ok()) << asset.message();
  auto g = Garment::create(asset.value());
  ASSERT_TRUE(g.ok());
  Pose pose;
  pose.joints.assign(asset.value()->joint_count, Transform::Identity());
  const StepResult first = g->step(pose, 1 / 60.f);
  ASSERT_TRUE(first.ok()) << first.message;
  std::vector<Vec3> x(g->positions().begin(), g->positions().end()), expected;
  for (std::uint32_t v : {1u, 2u, 6u, 7u}) x[v] = x[1];       // the faces between them have no area
  for (std::uint32_t v : {9u, 13u, 14u}) x[v] *= Real(1e10);  // faces of |n| ~ 1e20: |n|² overflows
  ASSERT_TRUE(g->set_positions(x).ok());
  compute_vertex_normals(g->positions(), grid.triangles, expected);
  std::vector<Vec3> sums(x.size(), Vec3::Zero());
  for (const Triangle& t : grid.triangles)
    for (std::uint32_t v : t.v) sums[v] += (x[t.v[1]] - x[t.v[0]]).cross(x[t.v[2]] - x[t.v[0]]);
  int zero = 0, overflowed = 0;
  for (std::size_t v = 0; v < expected.size(); ++v) {
    ASSERT_EQ(expected[v], g->normals()[v]) << "vertex " << v;
    zero += sums[v] == Vec3::Zero();
    overflowed += sums[v].allFinite() && std::isinf(sums[v].squaredNorm()) && std::abs(expected[v].norm() - 1) < 1e-5f;
  }
  EXPECT_GT(zero, 0);
  EXPECT_GT(overflowed, 0);
}

TEST(Step, CopiesIntoAStridedBuffer) {
  Fixture f;
  auto g = Garment::create(f.asset);
  ASSERT_TRUE(g->step(bind_pose(f.body.skeleton), 1 / 60.f).ok());
  const std::size_t n = g->positions().size();
  std::vector<float> buffer(n * 8, -1);  // interleaved: position (3), normal (3), uv (2)
  ASSERT_TRUE(g->copy_positions(buffer.data(), 32, buffer.size() * 4).ok());
  ASSERT_TRUE(g->copy_normals(buffer.data() + 3, 32, buffer.size() * 4 - 12).ok());
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(buffer[i * 8 + 0], g->positions()[i].x());
    EXPECT_EQ(buffer[i * 8 + 5], g->normals()[i].z());
    EXPECT_EQ(buffer[i * 8 + 6], -1.0f);
  }
  EXPECT_FALSE(g->copy_positions(buffer.data(), 8, buffer.size() * 4).ok());
  EXPECT_FALSE(g->copy_positions(buffer.data(), 32, 100).ok());
  EXPECT_FALSE(g->copy_positions(nullptr, 32, 1000000).ok());
}

TEST(Step, ResetPutsTheClothOnItsSkinnedPose) {
  Fixture f;
  auto g = Garment::create(f.asset);
  Pose pose = bind_pose(f.body.skeleton);
  pose.joints[2] = pose.joints[2] * Transform(Eigen::AngleAxis<Real>(0.4f, Vec3::UnitX()));  // bend the top joint
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(g->step(pose, 1 / 60.f).ok());
  pose.world = Transform(Eigen::Translation<Real, 3>(0, 0, 3));
  ASSERT_TRUE(g->reset(pose).ok());
  // The skinned pose computed here, independently of the garment: LBS of the rest garment with
  // the asset's weights (the extra slot is the world's identity).
  const GarmentAsset& a = *f.asset;
  std::vector<Transform> skin(a.joint_count + 1, Transform::Identity());
  compute_skin_matrices(a.inverse_bind, pose, Span<Transform>(skin.data(), a.joint_count));
  std::vector<Vec3> expected(a.vertex_count()), unused;
  skin_linear_blend(skin, a.skin, a.mesh.positions, {}, expected, {});
  Real moved = 0;
  for (std::size_t v = 0; v < expected.size(); ++v) {
    EXPECT_LT((g->positions()[v] - expected[v]).norm(), 1e-5f) << v;
    moved = std::max(moved, (expected[v] - a.mesh.positions[v]).norm());
  }
  EXPECT_GT(moved, 2.9f);  // the pose really moved it (3 m, plus the bend)
  for (const Vec3& vel : g->velocities()) EXPECT_EQ(vel.norm(), 0.0f);
}

TEST(Step, DifferentGarmentsShareOneAssetAndStayIndependent) {
  Fixture f;
  GarmentSettings windy;
  windy.wind.velocity = Vec3(5, 0, 0);
  const Pose pose = bind_pose(f.body.skeleton);
  const auto alone = [&](const GarmentSettings& s) {
    auto g = Garment::create(f.asset, s);
    for (int i = 0; i < 20; ++i) EXPECT_TRUE(g->step(pose, 1 / 60.f).ok());
    return hash_positions(g->positions());
  };
  // Stepped interleaved, each ends where it ends when stepped alone: nothing of one garment's
  // state lives in the shared asset or leaks into the other.
  auto a = Garment::create(f.asset);
  auto b = Garment::create(f.asset, windy);
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(a->step(pose, 1 / 60.f).ok());
    ASSERT_TRUE(b->step(pose, 1 / 60.f).ok());
  }
  EXPECT_EQ(&a->asset(), &b->asset());
  EXPECT_EQ(a->shared_asset()->cooked, b->shared_asset()->cooked);
  EXPECT_EQ(hash_positions(a->positions()), alone(GarmentSettings{}));
  EXPECT_EQ(hash_positions(b->positions()), alone(windy));
  EXPECT_NE(hash_positions(a->positions()), hash_positions(b->positions()));
}

// A cloth held stretched (its two edges pinned to joints pulled 1.6x its width apart; the
// tethers to each edge keep the middle the most stretched) is caught: kWarnOverstretched within
// the set number of steps (exactly, where the check runs every step), and never with the check
// off or when the strain stays below the limit.
TEST(Step, AGarmentHeldStretchedIsFlaggedOverstretchedWithinTheSetFrames) {
  constexpr int kRows = 6, kColumns = 9;
  TriangleMesh cloth;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kColumns; ++c) cloth.positions.push_back(Vec3(Real(c) / (kColumns - 1), Real(-r) * Real(0.1), 0));
  for (int r = 0; r + 1 < kRows; ++r)
    for (int c = 0; c + 1 < kColumns; ++c) {
      const auto id = [&](int rr, int cc) { return static_cast<std::uint32_t>(rr * kColumns + cc); };
      cloth.triangles.push_back({{id(r, c), id(r, c + 1), id(r + 1, c + 1)}});
      cloth.triangles.push_back({{id(r, c), id(r + 1, c + 1), id(r + 1, c)}});
    }
  std::vector<Pin> pins;
  for (int r = 0; r < kRows; ++r) {
    pins.push_back({static_cast<std::uint32_t>(r * kColumns), 0});
    pins.push_back({static_cast<std::uint32_t>(r * kColumns + kColumns - 1), 1});
  }
  auto asset = build_cloth(cloth, pins);
  ASSERT_TRUE(asset.ok()) << asset.message();
  Pose pose;
  pose.joints.assign(2, Transform::Identity());
  pose.joints[1].translation().x() = Real(0.6);  // 1.6 m between 1 m of cloth
  Real settled = 0;
  // Settled for a second with the check off (the pins' jump on the first step strains the edge
  // columns far more than the held stretch does), then the check is turned on.
  const auto first_flagged = [&](Real limit, int frames) {
    GarmentSettings s;
    s.overstretch_limit = 0;
    auto g = Garment::create(asset.value(), s);
    EXPECT_TRUE(g.ok());
    for (int f = 0; f < 60; ++f) EXPECT_FALSE(g->step(pose, Real(1.0 / 60.0)).has(kWarnOverstretched));
    settled = structural_strain(*asset.value(), g->positions()).max;
    s.overstretch_limit = limit;
    s.overstretch_frames = frames;
    EXPECT_TRUE(g->set_settings(s).ok());
    for (int f = 1; f <= 60; ++f) {
      const StepResult r = g->step(pose, Real(1.0 / 60.0));
      EXPECT_TRUE(r.ok());
      if (r.has(kWarnOverstretched)) {
        EXPECT_STREQ(to_string(kWarnOverstretched), "overstretched");
        return f;
      }
    }
    return 0;
  };
  const int at30 = first_flagged(Real(0.5), 30);  // checked every 5 steps
  EXPECT_GE(at30, 25);
  EXPECT_LE(at30, 30);
  EXPECT_EQ(first_flagged(Real(0.5), 5), 5);  // checked every step
  EXPECT_EQ(first_flagged(Real(0), 5), 0);
  EXPECT_GT(settled, Real(0.5));
  EXPECT_EQ(first_flagged(settled + Real(0.1), 5), 0);
}
