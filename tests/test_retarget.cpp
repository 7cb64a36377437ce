// SPDX-License-Identifier: MIT
//
// Retargeting on procedural skeletons: a BVH-like source (world-aligned joint frames) onto a
// target half its size, facing the other way, with arbitrary joint frames and one alias name.
#include <gtest/gtest.h>

#include <functional>
#include <map>

#include "clothsim/clothsim.h"

namespace clothsim {
namespace {

struct JointSpec {
  const char* name;
  const char* parent;
  Vec3 offset;  // from the parent, model space, in the reference pose
};

const JointSpec kJoints[] = {
    {"Hips", nullptr, Vec3(0, 1, 0)},
    {"LeftUpLeg", "Hips", Vec3(0.1f, 0, 0)},
    {"LeftLeg", "LeftUpLeg", Vec3(0, -0.5f, 0)},
    {"LeftFoot", "LeftLeg", Vec3(0, -0.45f, 0.05f)},
    {"RightUpLeg", "Hips", Vec3(-0.1f, 0, 0)},
    {"RightLeg", "RightUpLeg", Vec3(0, -0.5f, 0)},
    {"Spine", "Hips", Vec3(0, 0.3f, 0)},
    {"LeftArm", "Spine", Vec3(0.2f, 0.2f, 0)},
    {"LeftHandIndex1", "LeftArm", Vec3(0.3f, 0, 0.02f)},
};

// A skeleton of kJoints: model positions turned by `yaw` and scaled, each joint frame rotated by
// `frame(j)`, names renamed by `rename`.
Skeleton make_skeleton(Real scale, Real yaw, const std::function<Quat(int)>& frame,
                       const std::map<std::string, std::string>& rename) {
  Skeleton s;
  std::vector<Transform> model;
  const Quat turn(Eigen::AngleAxis<Real>(yaw, Vec3::UnitY()));
  for (const JointSpec& j : kJoints) {
    const std::string name = rename.count(j.name) ? rename.at(j.name) : j.name;
    const std::int32_t parent = j.parent ? s.find(rename.count(j.parent) ? rename.at(j.parent) : j.parent) : -1;
    Transform m = Transform::Identity();
    m.translation() = (parent < 0 ? Vec3::Zero() : Vec3(model[static_cast<std::size_t>(parent)].translation())) +
                      scale * (turn * j.offset);
    m.linear() = frame(static_cast<int>(s.joint_count())).toRotationMatrix();
    const Transform local = parent < 0 ? m : Transform(model[static_cast<std::size_t>(parent)].inverse() * m);
    s.add_joint(name, parent, decompose(local), m.inverse());
    model.push_back(m);
  }
  return s;
}

Quat any_frame(int j) { return Quat(Eigen::AngleAxis<Real>(0.7f * Real(j + 1), Vec3(1, Real(j % 3), 2).normalized())); }

// Source keys at 0 (reference), 0.5 and 1: the left leg swings forward, the spine twists, the
// hips travel 2 units forward (+Z) and drop a little.
AnimationClip source_clip(const Skeleton& s) {
  AnimationClip clip;
  clip.name = "walk";
  clip.duration = 1;
  const auto rotation = [&](const char* joint, const Vec3& axis, Real degrees) {
    JointChannel ch;
    ch.joint = s.find(joint);
    for (Real t : {0.0f, 0.5f, 1.0f}) {
      ch.rotation.times.push_back(t);
      ch.rotation.values.push_back(s.rest_local[static_cast<std::size_t>(ch.joint)].rotation *
                                   Quat(Eigen::AngleAxis<Real>(t * degrees * kPi / 180, axis)));
    }
    return ch;
  };
  JointChannel root = rotation("Hips", Vec3::UnitY(), 0);
  for (Real t : {0.0f, 0.5f, 1.0f}) {
    root.translation.times.push_back(t);
    root.translation.values.push_back(Vec3(0, 1 - 0.05f * t, 2 * t));
  }
  clip.channels.push_back(root);
  clip.channels.push_back(rotation("LeftUpLeg", Vec3::UnitX(), -40));
  clip.channels.push_back(rotation("Spine", Vec3::UnitY(), 20));
  return clip;
}

std::vector<Transform> sampled(const AnimationClip& clip, const Skeleton& s, Real t) {
  Pose pose;
  sample_pose(clip, s, t, WrapMode::kClamp, pose);
  return pose.joints;
}

// Each target bone (joint to parent) points where its source bone points, turned by the yaw:
// the retargeted clip at t against the source at t + 0.5 (its reference key dropped).
void expect_bones_point_as_in_the_source(const Skeleton& source, const AnimationClip& clip, const Skeleton& target,
                                         const AnimationClip& out, const Quat& turn, Real t) {
  const std::vector<Transform> s = sampled(clip, source, t + 0.5f), g = sampled(out, target, t);
  for (std::size_t j = 1; j < target.joint_count(); ++j) {
    const auto p = static_cast<std::size_t>(target.parents[j]);
    const Vec3 want = turn * Vec3(s[j].translation() - s[p].translation()).normalized();
    const Vec3 got = Vec3(g[j].translation() - g[p].translation()).normalized();
    EXPECT_LT((want - got).norm(), 1e-4f) << target.names[j] << " at " << t;
  }
}

TEST(Retarget, BonesPointWhereTheSourceBonesPointAndTheRootTravelsScaled) {
  const Skeleton source = make_skeleton(1, 0, [](int) { return Quat::Identity(); }, {});
  const Skeleton target = make_skeleton(0.5f, kPi, any_frame,
                                        {{"LeftUpLeg", "mixamorig:leftUpLeg"}, {"LeftHandIndex1", "LeftHandFinger1"}});
  const AnimationClip clip = source_clip(source);
  RetargetReport report;
  Result<AnimationClip> out = retarget_clip(source, clip, target, {}, &report);
  ASSERT_TRUE(out) << out.message();
  EXPECT_EQ(report.matched.size(), target.joint_count());  // by name, case and prefix, and the alias
  EXPECT_EQ(report.root, "Hips");
  EXPECT_NEAR(report.scale, 0.5f, 1e-4f);  // measured from the leg
  EXPECT_NEAR(std::fabs(report.yaw), kPi, 1e-4f);
  EXPECT_NEAR(out->duration, 0.5f, 1e-6f);  // the reference key dropped: source 0.5 → 1 is 0 → 0.5

  const Quat turn(Eigen::AngleAxis<Real>(report.yaw, Vec3::UnitY()));
  for (Real t : {0.0f, 0.5f}) {
    expect_bones_point_as_in_the_source(source, clip, target, *out, turn, t);
    const std::vector<Transform> s = sampled(clip, source, t + 0.5f), g = sampled(*out, target, t);
    const std::vector<Transform> s0 = sampled(clip, source, 0);
    const Vec3 target_rest_hips = target.inverse_bind[0].inverse().translation();
    const Vec3 want_root = target_rest_hips + 0.5f * (turn * Vec3(s[0].translation() - s0[0].translation()));
    EXPECT_LT((g[0].translation() - want_root).norm(), 1e-4f) << t;
  }
  // Forward in the source (+Z) is forward for the target, which faces −Z.
  const std::vector<Transform> end = sampled(*out, target, 0.5f);
  EXPECT_LT(end[0].translation().z(), -0.9f);
}

// A file whose nodes hold another pose than the one its skin is bound in (the Kenney FBX: a step
// of a walk against a T-pose): the reference is the bind pose. With the nodes' pose as the
// reference the legs and the spine kept its 50° offsets, the arms of the Kenney walk came up in
// front of its chest and the facing fit turned it 29°.
TEST(Retarget, TheTargetsReferenceIsThePoseItsSkinIsBoundIn) {
  const Skeleton source = make_skeleton(1, 0, [](int) { return Quat::Identity(); }, {});
  Skeleton target = make_skeleton(0.5f, kPi, any_frame, {});
  for (const char* moved : {"LeftUpLeg", "Spine", "LeftArm"}) {
    JointTransform& rest = target.rest_local[static_cast<std::size_t>(target.find(moved))];
    rest.rotation = rest.rotation * Quat(Eigen::AngleAxis<Real>(50 * kPi / 180, Vec3(1, 1, 0).normalized()));
  }
  const AnimationClip clip = source_clip(source);
  RetargetReport report;
  Result<AnimationClip> out = retarget_clip(source, clip, target, {}, &report);
  ASSERT_TRUE(out) << out.message();
  EXPECT_NEAR(std::fabs(report.yaw), kPi, 1e-4f);
  const Quat turn(Eigen::AngleAxis<Real>(report.yaw, Vec3::UnitY()));
  for (Real t : {0.0f, 0.5f}) expect_bones_point_as_in_the_source(source, clip, target, *out, turn, t);
}

TEST(Retarget, UnmatchedJointsKeepTheirReferencePoseUnderTheirParent) {
  const Skeleton source = make_skeleton(1, 0, [](int) { return Quat::Identity(); }, {});
  const Skeleton target = make_skeleton(1, 0, any_frame, {{"Spine", "Chest"}});
  RetargetReport report;
  Result<AnimationClip> out = retarget_clip(source, source_clip(source), target, {}, &report);
  ASSERT_TRUE(out) << out.message();
  EXPECT_EQ(report.unmatched_target, std::vector<std::string>{"Chest"});
  const std::vector<Transform> g = sampled(*out, target, 0.5f);
  const auto spine = static_cast<std::size_t>(target.find("Chest"));
  const Quat local = rotation_of(g[0]).conjugate() * rotation_of(g[spine]);
  EXPECT_LT(local.angularDistance(target.rest_local[spine].rotation), 1e-4f);
}

TEST(Retarget, RefusesWhatItCannotDo) {
  const Skeleton source = make_skeleton(1, 0, [](int) { return Quat::Identity(); }, {});
  Skeleton other;
  other.add_joint("a", -1, {}, Transform::Identity());
  other.add_joint("b", 0, {}, Transform::Identity());
  EXPECT_FALSE(retarget_clip(source, source_clip(source), other));  // nothing matches
  RetargetSettings wrong_size;
  wrong_size.target_reference.resize(2);
  EXPECT_FALSE(retarget_clip(source, source_clip(source), source, wrong_size));
  RetargetSettings bad_scale;
  bad_scale.scale = -1;
  EXPECT_FALSE(retarget_clip(source, source_clip(source), source, bad_scale));
  AnimationClip one_key = source_clip(source);
  for (JointChannel& ch : one_key.channels) {
    ch.rotation.times.resize(1);
    ch.rotation.values.resize(1);
    ch.translation.times.resize(1);
    ch.translation.values.resize(1);
  }
  EXPECT_NE(retarget_clip(source, one_key, source).message().find("no keys after"), std::string::npos);
}

}  // namespace
}  // namespace clothsim
