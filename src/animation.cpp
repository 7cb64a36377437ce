// SPDX-License-Identifier: MIT
#include "clothsim/animation.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace clothsim {

namespace {

template <class V>
Status validate_track(const Track<V>& track, const char* what, std::size_t channel) {
  if (track.times.size() != track.values.size())
    return make_error(ErrorCode::kInvalidArgument, std::string(what) + " track of channel " + std::to_string(channel) +
                                                       " has " + std::to_string(track.times.size()) + " times and " +
                                                       std::to_string(track.values.size()) + " values");
  for (std::size_t k = 0; k < track.times.size(); ++k) {
    if (!std::isfinite(track.times[k]))
      return make_error(ErrorCode::kInvalidArgument, std::string(what) + " key time is not finite");
    if (k > 0 && !(track.times[k] > track.times[k - 1]))
      return make_error(ErrorCode::kInvalidArgument, std::string(what) + " key times of channel " +
                                                         std::to_string(channel) + " are not increasing");
  }
  return {};
}

bool finite_value(const Vec3& v) { return v.allFinite(); }
bool finite_value(const Quat& q) { return q.coeffs().allFinite() && q.coeffs().squaredNorm() > Real(1e-12); }

// Index of the last key at or before t (t inside the track's range).
template <class V>
std::size_t key_before(const Track<V>& track, Real t) {
  const auto it = std::upper_bound(track.times.begin(), track.times.end(), t);
  return static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - track.times.begin()) - 1));
}

}  // namespace

Status validate_clip(const AnimationClip& clip, const Skeleton& skeleton) {
  if (!std::isfinite(clip.duration) || clip.duration < 0)
    return make_error(ErrorCode::kInvalidArgument, "clip '" + clip.name + "' has an invalid duration");
  for (std::size_t c = 0; c < clip.channels.size(); ++c) {
    const JointChannel& ch = clip.channels[c];
    if (ch.joint < 0 || static_cast<std::size_t>(ch.joint) >= skeleton.joint_count())
      return make_error(ErrorCode::kInvalidArgument, "clip '" + clip.name + "' channel " + std::to_string(c) +
                                                         " targets joint " + std::to_string(ch.joint) + " of " +
                                                         std::to_string(skeleton.joint_count()));
    if (Status s = validate_track(ch.translation, "translation", c); !s) return s;
    if (Status s = validate_track(ch.rotation, "rotation", c); !s) return s;
    if (Status s = validate_track(ch.scale, "scale", c); !s) return s;
    for (const Vec3& v : ch.translation.values)
      if (!finite_value(v)) return make_error(ErrorCode::kInvalidArgument, "clip '" + clip.name + "' has a non-finite translation key");
    for (const Quat& q : ch.rotation.values)
      if (!finite_value(q)) return make_error(ErrorCode::kInvalidArgument, "clip '" + clip.name + "' has an invalid rotation key");
    for (const Vec3& v : ch.scale.values)
      if (!finite_value(v)) return make_error(ErrorCode::kInvalidArgument, "clip '" + clip.name + "' has a non-finite scale key");
  }
  return {};
}

Real wrap_time(Real time, Real duration, WrapMode wrap) {
  if (!(duration > 0) || !std::isfinite(time)) return 0;
  if (wrap == WrapMode::kClamp) return std::clamp(time, Real(0), duration);
  Real t = std::fmod(time, duration);
  if (t < 0) t += duration;
  return t;
}

Vec3 sample_track(const Track<Vec3>& track, Real t) {
  const std::size_t n = track.times.size();
  if (n == 1 || t <= track.times.front()) return track.values.front();
  if (t >= track.times.back()) return track.values.back();
  const std::size_t k = key_before(track, t);
  const Real t0 = track.times[k], t1 = track.times[k + 1];
  const Real s = (t - t0) / (t1 - t0);
  return track.values[k] + s * (track.values[k + 1] - track.values[k]);
}

Quat sample_track(const Track<Quat>& track, Real t) {
  const std::size_t n = track.times.size();
  if (n == 1 || t <= track.times.front()) return track.values.front().normalized();
  if (t >= track.times.back()) return track.values.back().normalized();
  const std::size_t k = key_before(track, t);
  const Real t0 = track.times[k], t1 = track.times[k + 1];
  const Real s = (t - t0) / (t1 - t0);
  // Eigen's slerp takes the shortest path.
  return track.values[k].normalized().slerp(s, track.values[k + 1].normalized());
}

void sample_local(const AnimationClip& clip, const Skeleton& skeleton, Real time, WrapMode wrap,
                  Span<JointTransform> local) {
  CLOTHSIM_ASSERT(local.size() == skeleton.joint_count(), "local pose size must match the skeleton");
  for (std::size_t j = 0; j < local.size(); ++j) local[j] = skeleton.rest_local[j];
  const Real t = wrap_time(time, clip.duration, wrap);
  for (const JointChannel& ch : clip.channels) {
    JointTransform& out = local[static_cast<std::size_t>(ch.joint)];
    if (!ch.translation.empty()) out.translation = sample_track(ch.translation, t);
    if (!ch.rotation.empty()) out.rotation = sample_track(ch.rotation, t);
    if (!ch.scale.empty()) out.scale = sample_track(ch.scale, t);
  }
}

void sample_pose(const AnimationClip& clip, const Skeleton& skeleton, Real time, WrapMode wrap, Pose& pose) {
  const std::size_t n = skeleton.joint_count();
  pose.joints.resize(n);
  // First the local transforms (rest, overridden by channels), then parents-first to model space,
  // in place: no scratch buffer, no allocation.
  for (std::size_t j = 0; j < n; ++j) pose.joints[j] = skeleton.rest_local[j].to_transform();
  const Real t = wrap_time(time, clip.duration, wrap);
  for (const JointChannel& ch : clip.channels) {
    JointTransform jt = skeleton.rest_local[static_cast<std::size_t>(ch.joint)];
    if (!ch.translation.empty()) jt.translation = sample_track(ch.translation, t);
    if (!ch.rotation.empty()) jt.rotation = sample_track(ch.rotation, t);
    if (!ch.scale.empty()) jt.scale = sample_track(ch.scale, t);
    pose.joints[static_cast<std::size_t>(ch.joint)] = jt.to_transform();
  }
  for (std::size_t j = 0; j < n; ++j) {
    const std::int32_t p = skeleton.parents[j];
    if (p >= 0) pose.joints[j] = pose.joints[static_cast<std::size_t>(p)] * pose.joints[j];
  }
}

}  // namespace clothsim
