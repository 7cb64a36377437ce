// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "clothsim/clothsim.h"
#include "support/test_support.h"

using namespace clothsim;

TEST(Skinning, BindPoseIsIdentity) {
  const Body body = test::make_cylinder_body(3);
  std::vector<Vec3> out, normals;
  skin_mesh(body.skin, body.skeleton, bind_pose(body.skeleton), SkinningMethod::kLinearBlend, out, &normals);
  ASSERT_EQ(out.size(), body.skin.mesh.positions.size());
  for (std::size_t v = 0; v < out.size(); ++v) EXPECT_LT((out[v] - body.skin.mesh.positions[v]).norm(), 1e-6f);
  skin_mesh(body.skin, body.skeleton, bind_pose(body.skeleton), SkinningMethod::kDualQuaternion, out, &normals);
  for (std::size_t v = 0; v < out.size(); ++v) EXPECT_LT((out[v] - body.skin.mesh.positions[v]).norm(), 1e-6f);
}

TEST(Skinning, SingleJointRotationMovesVerticesRigidly) {
  // Every vertex weighted 1 to joint 0; rotating joint 0 by R about its origin must map p to R·p.
  Body body = test::make_cylinder_body(1);
  const Quat r(Eigen::AngleAxis<Real>(0.7f, Vec3(1, 2, 3).normalized()));
  Pose pose = bind_pose(body.skeleton);
  pose.joints[0] = Transform(r) * pose.joints[0];
  for (SkinningMethod m : {SkinningMethod::kLinearBlend, SkinningMethod::kDualQuaternion}) {
    std::vector<Vec3> out, normals;
    skin_mesh(body.skin, body.skeleton, pose, m, out, &normals);
    for (std::size_t v = 0; v < out.size(); ++v) EXPECT_LT((out[v] - r * body.skin.mesh.positions[v]).norm(), 1e-5f);
  }
}

TEST(Skinning, WorldTransformAppliesAfterTheSkeleton) {
  Body body = test::make_cylinder_body(2);
  Pose pose = bind_pose(body.skeleton);
  pose.world = Transform(Eigen::Translation<Real, 3>(5, 0, -2)) * Transform(Eigen::AngleAxis<Real>(1.0f, Vec3::UnitY()));
  std::vector<Vec3> out;
  skin_mesh(body.skin, body.skeleton, pose, SkinningMethod::kLinearBlend, out);
  for (std::size_t v = 0; v < out.size(); ++v) EXPECT_LT((out[v] - pose.world * body.skin.mesh.positions[v]).norm(), 1e-5f);
}

TEST(Skinning, LinearBlendOfTwoJointsIsTheWeightedAverage) {
  Body body = test::make_cylinder_body(2);  // weights blend linearly along y
  Pose pose = bind_pose(body.skeleton);
  pose.joints[1] = Transform(Eigen::Translation<Real, 3>(0.3f, 0, 0)) * pose.joints[1];
  std::vector<Vec3> out;
  skin_mesh(body.skin, body.skeleton, pose, SkinningMethod::kLinearBlend, out);
  for (std::size_t v = 0; v < out.size(); ++v) {
    const SkinWeights& w = body.skin.weights[v];
    Real w1 = 0;
    for (int k = 0; k < 4; ++k)
      if (w.joints[k] == 1) w1 += w.weights[k];
    EXPECT_NEAR(out[v].x(), body.skin.mesh.positions[v].x() + 0.3f * w1, 1e-5f);
  }
}

// skin_linear_blend runs four columns at a time where SSE2 is there; it must give the bits of
// the plain formula m = Σ wₖMₖ, m·p + t, normal m·n / |m·n| (what the golden hashes were recorded on).
TEST(Skinning, LinearBlendGivesTheBitsOfThePlainFormula) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<Real> u(-1, 1);
  std::vector<Transform> skin(6);
  for (Transform& t : skin) {
    t = Transform(Eigen::AngleAxis<Real>(3 * u(rng), Vec3(u(rng), u(rng), u(rng)).normalized()));
    t.translation() = Vec3(u(rng), u(rng), u(rng));
    t.linear() *= 1 + Real(0.1) * u(rng);  // a joint may scale
  }
  const std::size_t n = 5000;
  std::vector<SkinWeights> weights(n);
  std::vector<Vec3> positions(n), normals(n);
  for (std::size_t v = 0; v < n; ++v) {
    SkinWeights& w = weights[v];
    const int count = 1 + int(v % 4);  // one to four influences
    Real sum = 0;
    for (int k = 0; k < count; ++k) w.joints[std::size_t(k)] = std::uint16_t((v + std::size_t(k) * 2) % skin.size()), sum += w.weights[std::size_t(k)] = std::abs(u(rng)) + Real(0.01);
    for (int k = 0; k < count; ++k) w.weights[std::size_t(k)] /= sum;
    positions[v] = Vec3(u(rng), u(rng), u(rng));
    normals[v] = Vec3(u(rng), u(rng), u(rng)).normalized();
  }
  std::vector<Vec3> out(n), out_normals(n);
  skin_linear_blend(skin, weights, positions, normals, out, out_normals);
  std::size_t differ = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const SkinWeights& w = weights[v];
    Eigen::Matrix<Real, 3, 4> m = w.weights[0] * skin[w.joints[0]].affine();
    for (std::size_t k = 1; k < kMaxInfluences; ++k)
      if (w.weights[k] != 0) m += w.weights[k] * skin[w.joints[k]].affine();
    const Vec3 p = m.leftCols<3>() * positions[v] + m.col(3);
    const Vec3 r = m.leftCols<3>() * normals[v];
    const Vec3 normal = r / r.norm();
    differ += std::memcmp(p.data(), out[v].data(), sizeof(Vec3)) != 0 || std::memcmp(normal.data(), out_normals[v].data(), sizeof(Vec3)) != 0;
  }
  EXPECT_EQ(differ, 0u) << "of " << n << " vertices";
}

TEST(Skinning, DualQuaternionKeepsVolumeUnderTwist) {
  // A 180° twist of the top joint: LBS collapses the middle ring, DQS keeps its radius.
  Body body = test::make_cylinder_body(2, 0.1f);
  Pose pose = bind_pose(body.skeleton);
  pose.joints[1] = pose.joints[1] * Transform(Eigen::AngleAxis<Real>(kPi * 0.999f, Vec3::UnitY()));
  std::vector<Vec3> lbs, dqs;
  skin_mesh(body.skin, body.skeleton, pose, SkinningMethod::kLinearBlend, lbs);
  skin_mesh(body.skin, body.skeleton, pose, SkinningMethod::kDualQuaternion, dqs);
  const std::size_t middle = 10 * 24;  // ring 10 of 21, weights 0.5 / 0.5
  const Real r_lbs = Vec2(lbs[middle].x(), lbs[middle].z()).norm();
  const Real r_dqs = Vec2(dqs[middle].x(), dqs[middle].z()).norm();
  EXPECT_LT(r_lbs, 0.02f);
  EXPECT_NEAR(r_dqs, 0.1f, 1e-3f);
}

TEST(SkinWeights, KeepsTheFourLargestAndSumsToOne) {
  const std::uint16_t joints[6] = {0, 1, 2, 3, 4, 5};
  const Real weights[6] = {0.05f, 0.3f, 0.1f, 0.4f, 0.02f, 0.13f};
  const SkinWeights w = make_skin_weights(joints, weights, 6);
  EXPECT_NEAR(w.sum(), 1.0f, 1e-6f);
  EXPECT_EQ(w.joints[0], 3);
  EXPECT_EQ(w.joints[1], 1);
  EXPECT_EQ(w.joints[2], 5);
  EXPECT_EQ(w.joints[3], 2);
  EXPECT_NEAR(w.weights[0] / w.weights[1], 0.4f / 0.3f, 1e-5f);
}

TEST(SkinWeights, MergesRepeatedJointsAndFallsBackWhenEmpty) {
  const std::uint16_t joints[3] = {2, 2, 7};
  const Real weights[3] = {0.25f, 0.25f, 0.5f};
  const SkinWeights w = make_skin_weights(joints, weights, 3);
  EXPECT_NEAR(w.weights[0], 0.5f, 1e-6f);
  EXPECT_NEAR(w.weights[1], 0.5f, 1e-6f);
  const Real zero[3] = {0, 0, 0};
  const SkinWeights fallback = make_skin_weights(joints, zero, 3, 9);
  EXPECT_EQ(fallback.joints[0], 9);
  EXPECT_EQ(fallback.weights[0], 1.0f);
}

TEST(SkinnedMesh, ValidationRejectsBadWeights) {
  Body body = test::make_cylinder_body(2);
  EXPECT_TRUE(validate_skinned_mesh(body.skin, 2).ok());
  SkinnedMesh bad = body.skin;
  bad.weights[3].weights[0] += 0.1f;
  const Status s = validate_skinned_mesh(bad, 2);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("sum to"), std::string::npos) << s.message();
  bad = body.skin;
  bad.weights[0].joints[0] = 5;
  EXPECT_FALSE(validate_skinned_mesh(bad, 2).ok());
  bad = body.skin;
  bad.weights.pop_back();
  EXPECT_FALSE(validate_skinned_mesh(bad, 2).ok());
}
