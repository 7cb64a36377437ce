// SPDX-License-Identifier: MIT
#include "clothsim/retarget.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace clothsim {

namespace {

// Lower case, without a "namespace:" prefix and without punctuation.
std::string normalised(const std::string& name) {
  const std::size_t colon = name.find_last_of(':');
  std::string out;
  for (std::size_t i = colon == std::string::npos ? 0 : colon + 1; i < name.size(); ++i)
    if (std::isalnum(static_cast<unsigned char>(name[i])) != 0)
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(name[i]))));
  return out;
}

// For each target joint, its source joint or -1.
std::vector<std::int32_t> match_joints(const Skeleton& source, const Skeleton& target, const RetargetSettings& s) {
  std::vector<std::pair<std::string, std::string>> aliases = s.aliases;
  aliases.push_back({"LeftHandIndex1", "LeftHandFinger1"});
  aliases.push_back({"RightHandIndex1", "RightHandFinger1"});
  std::vector<std::int32_t> out(target.joint_count(), -1);
  for (std::size_t j = 0; j < target.joint_count(); ++j) {
    std::int32_t m = source.find(target.names[j]);
    for (std::size_t k = 0; m < 0 && k < source.joint_count(); ++k)
      if (normalised(source.names[k]) == normalised(target.names[j])) m = static_cast<std::int32_t>(k);
    for (const auto& [from, to] : aliases)
      if (m < 0 && normalised(to) == normalised(target.names[j])) m = source.find(from);
    out[j] = m;
  }
  return out;
}

std::vector<Transform> model_pose(const Skeleton& skeleton, const std::vector<JointTransform>& local) {
  std::vector<Transform> model(skeleton.joint_count());
  local_to_model(skeleton, local, model);
  return model;
}

}  // namespace

Result<AnimationClip> retarget_clip(const Skeleton& source, const AnimationClip& clip, const Skeleton& target,
                                    const RetargetSettings& settings, RetargetReport* report) {
  if (Status s = validate_skeleton(source); !s)
    return make_error(ErrorCode::kInvalidArgument, "source skeleton: " + s.message());
  if (Status s = validate_skeleton(target); !s)
    return make_error(ErrorCode::kInvalidArgument, "target skeleton: " + s.message());
  if (Status s = validate_clip(clip, source); !s)
    return make_error(ErrorCode::kInvalidArgument, "source clip: " + s.message());
  // The target's own reference: the pose its skin is bound in. A file's rest pose (its nodes'
  // transforms) may be another one: the Kenney FBX's is a step of a walk, its bind pose a T-pose.
  std::vector<JointTransform> bind_local;
  if (settings.target_reference.empty()) {
    bind_local.resize(target.joint_count());
    model_to_local(target.parents, bind_pose(target).joints, bind_local);
  }
  const std::vector<JointTransform>& reference_local = settings.target_reference.empty() ? bind_local : settings.target_reference;
  if (reference_local.size() != target.joint_count())
    return make_error(ErrorCode::kInvalidArgument, "target_reference has " + std::to_string(reference_local.size()) +
                                                       " joints, the target " + std::to_string(target.joint_count()));
  if (!std::isfinite(settings.scale) || settings.scale < 0 || !std::isfinite(settings.source_reference_time))
    return make_error(ErrorCode::kInvalidArgument, "scale and source_reference_time must be finite, scale >= 0");

  const std::vector<std::int32_t> match = match_joints(source, target, settings);
  RetargetReport r;
  std::size_t matched = 0;
  for (std::size_t j = 0; j < target.joint_count(); ++j) {
    if (match[j] >= 0) {
      r.matched.push_back({source.names[static_cast<std::size_t>(match[j])], target.names[j]});
      ++matched;
    } else {
      r.unmatched_target.push_back(target.names[j]);
    }
  }
  if (matched < 2)
    return make_error(ErrorCode::kInvalidArgument, "fewer than two joints of the target match a source joint by name");
  // The travelling joint: the first matched one in parents-first order (the hips, usually).
  std::size_t root = 0;
  while (match[root] < 0) ++root;
  r.root = target.names[root];
  const auto source_root = static_cast<std::size_t>(match[root]);

  // Reference poses of both skeletons, model space.
  std::vector<JointTransform> source_local(source.joint_count());
  sample_local(clip, source, settings.source_reference_time, WrapMode::kClamp, source_local);
  const std::vector<Transform> source_ref = model_pose(source, source_local);
  const std::vector<Transform> target_ref = model_pose(target, reference_local);

  // Facing: the yaw that best turns the source's matched joints (about its root) onto the
  // target's, on the ground plane (2-D Procrustes). Size: root height above the lowest joint.
  Real cross = 0, dot = 0, source_low = 0, target_low = 0;
  for (std::size_t j = 0; j < target.joint_count(); ++j) {
    if (match[j] < 0) continue;
    const Vec3 a = source_ref[static_cast<std::size_t>(match[j])].translation() - source_ref[source_root].translation();
    const Vec3 b = target_ref[j].translation() - target_ref[root].translation();
    cross += a.z() * b.x() - a.x() * b.z();
    dot += a.x() * b.x() + a.z() * b.z();
    source_low = std::min(source_low, a.y());
    target_low = std::min(target_low, b.y());
  }
  r.yaw = std::atan2(cross, dot);
  if (settings.scale > 0) {
    r.scale = settings.scale;
  } else {
    if (!(source_low < 0) || !(target_low < 0))
      return make_error(ErrorCode::kInvalidArgument,
                        "cannot measure the scale: no matched joint below the root (give RetargetSettings::scale)");
    r.scale = target_low / source_low;
  }
  const Quat turn(Eigen::AngleAxis<Real>(r.yaw, Vec3::UnitY()));

  // Key times: the source root's densest track after the reference.
  std::vector<Real> times;
  for (const JointChannel& ch : clip.channels) {
    if (static_cast<std::size_t>(ch.joint) != source_root) continue;
    times = ch.rotation.times.size() >= ch.translation.times.size() ? ch.rotation.times : ch.translation.times;
  }
  if (times.empty())
    for (const JointChannel& ch : clip.channels)
      if (ch.rotation.times.size() > times.size()) times = ch.rotation.times;
  const Real first_kept = settings.source_reference_time + (settings.skip_reference_keys ? Real(1e-6) : Real(-1e30));
  times.erase(times.begin(), std::lower_bound(times.begin(), times.end(), first_kept));
  if (times.empty())
    return make_error(ErrorCode::kInvalidArgument, "the source clip has no keys after its reference pose");
  const Real start = times.front();

  AnimationClip out;
  out.name = clip.name;
  out.duration = times.back() - start;
  out.channels.resize(target.joint_count());
  for (std::size_t j = 0; j < target.joint_count(); ++j) out.channels[j].joint = static_cast<std::int32_t>(j);

  std::vector<Transform> source_model(source.joint_count());
  std::vector<Quat> target_rotation(target.joint_count());
  for (Real t : times) {
    sample_local(clip, source, t, WrapMode::kClamp, source_local);
    local_to_model(source, source_local, source_model);
    for (std::size_t j = 0; j < target.joint_count(); ++j) {
      const std::int32_t p = target.parents[j];
      const Quat parent = p < 0 ? Quat::Identity() : target_rotation[static_cast<std::size_t>(p)];
      Quat model;
      if (match[j] >= 0) {
        const auto s = static_cast<std::size_t>(match[j]);
        const Quat turned = rotation_of(source_model[s]) * rotation_of(source_ref[s]).conjugate();
        model = turn * turned * turn.conjugate() * rotation_of(target_ref[j]);
      } else {
        model = parent * reference_local[j].rotation;
      }
      target_rotation[j] = model.normalized();
      JointChannel& ch = out.channels[j];
      ch.rotation.times.push_back(t - start);
      ch.rotation.values.push_back((parent.conjugate() * target_rotation[j]).normalized());
    }
    // The root's travel, scaled and turned, from its reference placement.
    const Vec3 travel = turn * (source_model[source_root].translation() - source_ref[source_root].translation());
    const Vec3 model_position = target_ref[root].translation() + r.scale * travel;
    const std::int32_t p = target.parents[root];
    Vec3 local_position = model_position;
    if (p >= 0) local_position = target_ref[static_cast<std::size_t>(p)].inverse() * model_position;
    out.channels[root].translation.times.push_back(t - start);
    out.channels[root].translation.values.push_back(local_position);
  }
  // Joints with no channel of their own still need their reference translation and scale.
  for (std::size_t j = 0; j < target.joint_count(); ++j) {
    if (j == root) continue;
    if (!(reference_local[j].translation - target.rest_local[j].translation).isZero(Real(1e-7))) {
      out.channels[j].translation.times.push_back(0);
      out.channels[j].translation.values.push_back(reference_local[j].translation);
    }
  }
  if (Status s = validate_clip(out, target); !s)
    return make_error(ErrorCode::kInvalidArgument, "retargeted clip: " + s.message());
  if (report) *report = std::move(r);
  return out;
}

}  // namespace clothsim
