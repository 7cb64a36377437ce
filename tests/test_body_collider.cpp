// SPDX-License-Identifier: MIT
//
// The body's skinned surface as a collider: a skin wound inside out is turned, bad meshes are
// refused, a sphere swept through a hanging sheet faster than the thickness a substep does not
// leave the sheet inside it, and the walking mannequin's skirt in a 3 m/s wind stays out of the
// skin (the hands went through it with the proxies alone).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "clothsim/clothsim.h"
#include "scenes.h"
#include "support/test_support.h"

using namespace clothsim;

namespace {

constexpr Real kDt = Real(1) / 60;
constexpr Real kRadius = Real(0.1);

// A closed UV sphere of radius r at the origin, wound counter-clockwise seen from outside
// (clockwise when `inside_out`).
TriangleMesh sphere_mesh(Real r, bool inside_out = false, int rings = 16, int around = 24) {
  TriangleMesh m;
  m.positions.push_back(Vec3(0, r, 0));
  for (int i = 1; i < rings; ++i) {
    const Real polar = kPi * Real(i) / Real(rings);
    for (int k = 0; k < around; ++k) {
      const Real a = 2 * kPi * Real(k) / Real(around);
      m.positions.push_back(r * Vec3(std::sin(polar) * std::cos(a), std::cos(polar), std::sin(polar) * std::sin(a)));
    }
  }
  m.positions.push_back(Vec3(0, -r, 0));
  const auto ring = [&](int i, int k) { return static_cast<std::uint32_t>(1 + (i - 1) * around + (k % around)); };
  const auto south = static_cast<std::uint32_t>(m.positions.size() - 1);
  for (int k = 0; k < around; ++k) {
    m.triangles.push_back({{0, ring(1, k + 1), ring(1, k)}});
    m.triangles.push_back({{south, ring(rings - 1, k), ring(rings - 1, k + 1)}});
    for (int i = 1; i + 1 < rings; ++i) {
      m.triangles.push_back({{ring(i, k), ring(i, k + 1), ring(i + 1, k + 1)}});
      m.triangles.push_back({{ring(i, k), ring(i + 1, k + 1), ring(i + 1, k)}});
    }
  }
  if (inside_out)
    for (Triangle& t : m.triangles) std::swap(t.v[1], t.v[2]);
  return m;
}

double signed_volume(const std::vector<Vec3>& p, const std::vector<Triangle>& triangles) {
  double v = 0;
  for (const Triangle& t : triangles)
    v += p[t.v[0]].cast<double>().dot(p[t.v[1]].cast<double>().cross(p[t.v[2]].cast<double>())) / 6;
  return v;
}

// Two joints at the origin: 0 carries the sphere, 1 the sheet's pins.
Body sphere_body(bool inside_out = false) {
  Body body;
  body.skeleton.add_joint("sphere", -1, JointTransform{}, Transform::Identity());
  body.skeleton.add_joint("hanger", -1, JointTransform{}, Transform::Identity());
  bind_at_rest_pose(body.skeleton);
  body.skin.mesh = sphere_mesh(kRadius, inside_out);
  body.skin.weights.assign(body.skin.mesh.positions.size(), SkinWeights::rigid(0));
  return body;
}

// A 0.6 m square sheet of 20 x 20 vertices hanging in the x–y plane (z = 0) from its top row,
// which is pinned to joint 1; centred on y = 0.
std::shared_ptr<const GarmentAsset> hanging_sheet() {
  TriangleMesh mesh = test::make_square(20, 0.6f, 0);
  for (Vec3& p : mesh.positions) p = Vec3(p.x(), -p.z(), 0);
  std::vector<Pin> pins;
  for (std::uint32_t v = 0; v < mesh.positions.size(); ++v)
    if (mesh.positions[v].y() > Real(0.29)) pins.push_back(Pin{v, 1});
  BuildSettings b;
  b.springs.total_mass = 0.1f;
  Result<std::shared_ptr<const GarmentAsset>> asset = build_cloth(mesh, pins, b);
  EXPECT_TRUE(asset.ok()) << asset.message();
  return asset.value();
}

// The sphere from z = -0.3 to +0.3 through the sheet's middle at `speed` m/s, then held; the
// deepest any particle was inside it (m) over the frames.
Real sphere_through_sheet(Real speed, bool with_collider) {
  const Body body = sphere_body();
  Result<std::shared_ptr<const BodyColliderMesh>> collider = make_body_collider(body);
  EXPECT_TRUE(collider.ok()) << collider.message();
  GarmentSettings s;
  s.collision.proxies = false;
  s.ease_in = 0;
  Result<Garment> g = Garment::create(hanging_sheet(), s);
  EXPECT_TRUE(g.ok()) << g.message();
  if (with_collider) {
    EXPECT_TRUE(g->set_body_collider(collider.value()).ok());
  }
  Pose pose;
  pose.joints.assign(2, Transform::Identity());
  std::vector<Vec3> skinned(body.skin.mesh.positions.size());
  Real deepest = 0;
  for (int f = 0; f <= 60; ++f) {
    const Real z = std::min(Real(0.3), Real(-0.3) + speed * kDt * Real(f));
    pose.joints[0] = Transform(Eigen::Translation<Real, 3>(0, 0, z));
    EXPECT_TRUE(g->step(pose, kDt).ok());
    for (std::size_t i = 0; i < skinned.size(); ++i) skinned[i] = pose.joints[0] * body.skin.mesh.positions[i];
    deepest = std::max(deepest, max_body_penetration(g.value(), skinned, body.skin.mesh.triangles));
  }
  return deepest;
}

}  // namespace

TEST(BodyCollider, ASkinWoundInsideOutIsTurned) {
  for (bool inside_out : {false, true}) {
    const Body body = sphere_body(inside_out);
    ASSERT_GT(signed_volume(body.skin.mesh.positions, body.skin.mesh.triangles) * (inside_out ? -1 : 1), 0.0);
    Result<std::shared_ptr<const BodyColliderMesh>> mesh = make_body_collider(body);
    ASSERT_TRUE(mesh.ok()) << mesh.message();
    const double volume = signed_volume((*mesh)->positions, (*mesh)->triangles);
    const double ball = 4.0 / 3.0 * kPi * std::pow(kRadius, 3);
    EXPECT_NEAR(volume, ball, 0.05 * ball) << inside_out;  // a polyhedron inscribed in the ball
    EXPECT_EQ((*mesh)->joint_count, 2u);
  }
}

TEST(BodyCollider, BadMeshesAreRefusedWithAReason) {
  GarmentSettings s;
  Result<Garment> g = Garment::create(hanging_sheet(), s);
  ASSERT_TRUE(g.ok());
  Result<std::shared_ptr<const BodyColliderMesh>> good = make_body_collider(sphere_body());
  ASSERT_TRUE(good.ok());
  EXPECT_TRUE(g->set_body_collider(good.value()).ok());
  EXPECT_EQ(g->body_collider(), good.value());
  const auto refused = [&](BodyColliderMesh m, const char* why) {
    const Status st = g->set_body_collider(std::make_shared<const BodyColliderMesh>(std::move(m)));
    ASSERT_FALSE(st.ok()) << why;
    EXPECT_NE(st.message().find(why), std::string::npos) << st.message();
  };
  BodyColliderMesh m = *good.value();
  m.joint_count = 3;
  refused(m, "joints");
  m = *good.value();
  m.triangles[5].v[1] = 100000;
  refused(m, "vertex");
  m = *good.value();
  m.weights.pop_back();
  refused(m, "weight sets");
  m = *good.value();
  m.positions[7].x() = std::nanf("");
  refused(m, "not finite");
  m = *good.value();
  m.weights[3].joints[0] = 9;
  refused(m, "joint 9");
  EXPECT_TRUE(g->set_body_collider(nullptr).ok());
  EXPECT_EQ(g->body_collider(), nullptr);

  Body empty = sphere_body();
  for (Triangle& t : empty.skin.mesh.triangles) t = Triangle{{0, 0, 1}};
  EXPECT_FALSE(make_body_collider(empty).ok());
  Body bad = sphere_body();
  bad.skin.weights.pop_back();
  EXPECT_FALSE(make_body_collider(bad).ok());
}

// At 9 m/s the sphere moves 3.75 cm a substep, almost four times as deep as a particle is still
// seen inside: only the sweep (a particle that went through a face is put back in front of it)
// keeps the sheet out. Without the collider the sphere passes through the sheet.
TEST(BodyCollider, AFastSphereCarriesAHangingSheetInsteadOfPassingThroughIt) {
  EXPECT_LT(sphere_through_sheet(9, true), 0.001f);
  EXPECT_LT(sphere_through_sheet(1, true), 0.001f);
  EXPECT_GT(sphere_through_sheet(9, false), 0.05f);
}

// Stiff and soft springs, tiny and large masses, long and short steps, every integrator, and
// the sphere jumping 100 m and back: the output stays finite.
TEST(BodyCollider, ExtremesNoNaNEverReachesTheOutput) {
  Result<std::shared_ptr<const BodyColliderMesh>> collider = make_body_collider(sphere_body());
  ASSERT_TRUE(collider.ok());
  const TriangleMesh mesh = test::make_square(6, 0.3f, 0);
  std::vector<Pin> pins{Pin{0, 1}};
  for (Real stiffness : {1.0f, 1e9f})
    for (Real mass : {1e-6f, 10.0f}) {
      BuildSettings b;
      b.springs.total_mass = mass;
      b.springs.structural_stiffness = b.springs.shear_stiffness = stiffness;
      Result<std::shared_ptr<const GarmentAsset>> asset = build_cloth(mesh, pins, b);
      ASSERT_TRUE(asset.ok()) << asset.message();
      for (Real dt : {1e-4f, 0.1f})
        for (Integrator i : {Integrator::kExplicitEuler, Integrator::kSymplecticEuler, Integrator::kVerlet, Integrator::kXpbd,
                             Integrator::kImplicitEuler, Integrator::kFastMassSpring}) {
          GarmentSettings s;
          s.integrator = i;
          s.collision.proxies = false;
          Result<Garment> g = Garment::create(asset.value(), s);
          ASSERT_TRUE(g.ok()) << g.message();
          ASSERT_TRUE(g->set_body_collider(collider.value()).ok());
          Pose pose;
          pose.joints.assign(2, Transform::Identity());
          for (int f = 0; f < 20; ++f) {
            pose.joints[0] = Transform(Eigen::Translation<Real, 3>(0, f == 10 ? 100.0f : 0.05f * Real(f % 3), 0));
            ASSERT_TRUE(g->step(pose, dt).ok());
            for (const Vec3& p : g->positions()) ASSERT_TRUE(p.allFinite()) << to_string(i) << " k=" << stiffness << " m=" << mass;
          }
        }
    }
}

// The character scene in a 3 m/s wind: with the proxies alone the hands pass through the
// skirt; with the skin as the collider nothing of the skirt is inside the body mesh.
TEST(BodyCollider, TheWalkingMannequinsSkirtStaysOutOfTheSkinInTheWind) {
  Result<scenes::Scene> scene = scenes::make_scene("character");
  ASSERT_TRUE(scene.ok()) << scene.message();
  Result<std::shared_ptr<const BodyColliderMesh>> collider = make_body_collider(*scene->body);
  ASSERT_TRUE(collider.ok()) << collider.message();
  const auto deepest = [&](bool proxies, bool mesh) {
    GarmentSettings s = scene->settings;
    s.wind.velocity = Vec3(3, 0, 0);
    s.wind.gust_amplitude = 0.3f;
    s.wind.turbulence = 0.2f;
    s.collision.proxies = proxies;
    Result<Garment> g = Garment::create(scene->asset, s);
    EXPECT_TRUE(g.ok()) << g.message();
    if (mesh) {
      EXPECT_TRUE(g->set_body_collider(collider.value()).ok());
    }
    Pose pose;
    std::vector<Vec3> body;
    Real worst = 0;
    std::uint64_t contacts = 0;
    for (int f = 0; f < 90; ++f) {
      scene->pose_at(double(f + 1) * kDt, pose);
      const StepResult r = g->step(pose, kDt);
      EXPECT_TRUE(r.ok()) << r.message;
      contacts += g->stats().body_contacts;
      if (f < 10) continue;
      skin_mesh(scene->body->skin, scene->body->skeleton, pose, SkinningMethod::kLinearBlend, body);
      worst = std::max(worst, max_body_penetration(g.value(), body, scene->body->skin.mesh.triangles));
    }
    EXPECT_EQ(contacts > 0, mesh);
    return worst;
  };
  EXPECT_LE(deepest(false, true), 0.001f);
  EXPECT_LE(deepest(true, true), 0.001f);
  EXPECT_GT(deepest(true, false), 0.005f);
}
