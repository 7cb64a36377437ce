// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include "clothsim/clothsim.h"
#include "support/test_support.h"

using namespace clothsim;

namespace {

AnimationClip two_key_clip() {
  AnimationClip clip;
  clip.name = "test";
  clip.duration = 2;
  JointChannel ch;
  ch.joint = 1;
  ch.translation.times = {0, 2};
  ch.translation.values = {Vec3(0, 1, 0), Vec3(2, 1, 0)};
  ch.rotation.times = {0, 2};
  ch.rotation.values = {Quat::Identity(), Quat(Eigen::AngleAxis<Real>(kPi / 2, Vec3::UnitZ()))};
  clip.channels.push_back(ch);
  return clip;
}

}  // namespace

TEST(Animation, SamplesExactlyAtKeys) {
  const Body body = test::make_cylinder_body(2);
  const AnimationClip clip = two_key_clip();
  ASSERT_TRUE(validate_clip(clip, body.skeleton).ok());
  std::vector<JointTransform> local(2);
  sample_local(clip, body.skeleton, 0, WrapMode::kClamp, local);
  EXPECT_LT((local[1].translation - Vec3(0, 1, 0)).norm(), 1e-6f);
  EXPECT_LT(local[1].rotation.angularDistance(Quat::Identity()), 1e-6f);
  sample_local(clip, body.skeleton, 2, WrapMode::kClamp, local);
  EXPECT_LT((local[1].translation - Vec3(2, 1, 0)).norm(), 1e-6f);
  EXPECT_LT(local[1].rotation.angularDistance(Quat(Eigen::AngleAxis<Real>(kPi / 2, Vec3::UnitZ()))), 1e-5f);
  // A joint without a channel keeps its rest transform.
  EXPECT_LT((local[0].translation - body.skeleton.rest_local[0].translation).norm(), 1e-7f);
}

TEST(Animation, InterpolatesLinearlyAndWithSlerpBetweenKeys) {
  const Body body = test::make_cylinder_body(2);
  const AnimationClip clip = two_key_clip();
  std::vector<JointTransform> local(2);
  sample_local(clip, body.skeleton, 0.5f, WrapMode::kClamp, local);
  EXPECT_LT((local[1].translation - Vec3(0.5f, 1, 0)).norm(), 1e-6f);
  // Slerp keeps constant angular velocity: a quarter of the way is 22.5° about z.
  const Eigen::AngleAxis<Real> aa(local[1].rotation);
  EXPECT_NEAR(aa.angle(), kPi / 8, 1e-5f);
  EXPECT_NEAR(std::abs(aa.axis().z()), 1.0f, 1e-5f);
}

TEST(Animation, SlerpTakesTheShortestPath) {
  Track<Quat> t;
  t.times = {0, 1};
  const Quat q(Eigen::AngleAxis<Real>(0.2f, Vec3::UnitX()));
  t.values = {Quat::Identity(), Quat(-q.w(), -q.x(), -q.y(), -q.z())};  // same rotation, other hemisphere
  const Quat mid = sample_track(t, 0.5f);
  EXPECT_NEAR(mid.angularDistance(Quat::Identity()), 0.1f, 1e-5f);
}

TEST(Animation, LoopsAndClamps) {
  EXPECT_NEAR(wrap_time(2.5f, 2, WrapMode::kLoop), 0.5f, 1e-6f);
  EXPECT_NEAR(wrap_time(-0.5f, 2, WrapMode::kLoop), 1.5f, 1e-6f);
  EXPECT_NEAR(wrap_time(7.0f, 2, WrapMode::kClamp), 2.0f, 1e-6f);
  EXPECT_NEAR(wrap_time(-1.0f, 2, WrapMode::kClamp), 0.0f, 1e-6f);
  const Body body = test::make_cylinder_body(2);
  const AnimationClip clip = two_key_clip();
  std::vector<JointTransform> a(2), b(2);
  sample_local(clip, body.skeleton, 0.5f, WrapMode::kLoop, a);
  sample_local(clip, body.skeleton, 4.5f, WrapMode::kLoop, b);
  EXPECT_LT((a[1].translation - b[1].translation).norm(), 1e-5f);
}

TEST(Animation, SingleKeyAndZeroDurationSampleToTheKey) {
  const Body body = test::make_cylinder_body(2);
  AnimationClip clip;
  clip.duration = 0;
  JointChannel ch;
  ch.joint = 1;
  ch.translation.times = {0.3f};
  ch.translation.values = {Vec3(7, 8, 9)};
  clip.channels.push_back(ch);
  std::vector<JointTransform> local(2);
  for (Real t : {-5.0f, 0.0f, 0.3f, 100.0f})
    for (WrapMode w : {WrapMode::kLoop, WrapMode::kClamp}) {
      sample_local(clip, body.skeleton, t, w, local);
      EXPECT_LT((local[1].translation - Vec3(7, 8, 9)).norm(), 1e-6f);
    }
}

TEST(Animation, SamplePoseComposesParentsFirst) {
  const Body body = test::make_cylinder_body(3);
  AnimationClip clip;
  clip.duration = 1;
  JointChannel root;
  root.joint = 0;
  root.rotation.times = {0};
  root.rotation.values = {Quat(Eigen::AngleAxis<Real>(kPi / 2, Vec3::UnitZ()))};
  clip.channels.push_back(root);
  Pose pose;
  sample_pose(clip, body.skeleton, 0, WrapMode::kLoop, pose);
  ASSERT_EQ(pose.joints.size(), 3u);
  // Joint 2 sits 1 m above the root at rest; a 90° roll of the root puts it at −x.
  EXPECT_LT((pose.joints[2].translation() - Vec3(-1, 0, 0)).norm(), 1e-5f);
}

TEST(Animation, ValidationRejectsBadClips) {
  const Body body = test::make_cylinder_body(2);
  AnimationClip clip = two_key_clip();
  clip.channels[0].joint = 4;
  EXPECT_FALSE(validate_clip(clip, body.skeleton).ok());
  clip = two_key_clip();
  clip.channels[0].translation.times = {1, 0};
  EXPECT_FALSE(validate_clip(clip, body.skeleton).ok());
  clip = two_key_clip();
  clip.channels[0].translation.values.pop_back();
  EXPECT_FALSE(validate_clip(clip, body.skeleton).ok());
  clip = two_key_clip();
  clip.channels[0].rotation.values[0] = Quat(0, 0, 0, 0);
  EXPECT_FALSE(validate_clip(clip, body.skeleton).ok());
  clip = two_key_clip();
  clip.duration = std::numeric_limits<Real>::quiet_NaN();
  EXPECT_FALSE(validate_clip(clip, body.skeleton).ok());
}
