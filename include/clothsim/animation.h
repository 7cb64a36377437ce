// SPDX-License-Identifier: MIT
//
// Animation clips: per-joint translation / rotation / scale keys, sampled at any time with linear
// interpolation and quaternion slerp, looping or clamped.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "clothsim/pose.h"
#include "clothsim/result.h"
#include "clothsim/skeleton.h"
#include "clothsim/types.h"

namespace clothsim {

enum class WrapMode {
  kLoop,   ///< Time wraps into [0, duration).
  kClamp,  ///< Time is clamped to [0, duration].
};

/// Keys of one component: times in seconds, strictly increasing, one value per time.
template <class V>
struct Track {
  std::vector<Real> times;
  std::vector<V> values;
  bool empty() const { return times.empty(); }
};

/// The animated components of one joint. An empty track leaves that component at rest.
struct JointChannel {
  std::int32_t joint = -1;
  Track<Vec3> translation;
  Track<Quat> rotation;
  Track<Vec3> scale;
};

struct AnimationClip {
  std::string name;
  Real duration = 0;  ///< Seconds; 0 for a single-key or bind-pose clip.
  std::vector<JointChannel> channels;
};

/// Checks joint indices, key counts, increasing finite times and finite values.
Status validate_clip(const AnimationClip& clip, const Skeleton& skeleton);

/// Maps a time onto the clip's [0, duration] range. A zero-duration clip always maps to 0.
Real wrap_time(Real time, Real duration, WrapMode wrap);

/// Samples one track at a (wrapped) time: linear between keys, the end key outside them.
Vec3 sample_track(const Track<Vec3>& track, Real time);
/// Same for rotations, with shortest-path slerp.
Quat sample_track(const Track<Quat>& track, Real time);

/// Local joint transforms at `time`. Joints without a channel keep their rest transform.
/// `local` must have one entry per joint.
void sample_local(const AnimationClip& clip, const Skeleton& skeleton, Real time, WrapMode wrap,
                  Span<JointTransform> local);

/// Model-space pose at `time`; `pose.joints` is resized to the joint count (no allocation once it
/// has that size) and `pose.world` is left as it is.
void sample_pose(const AnimationClip& clip, const Skeleton& skeleton, Real time, WrapMode wrap, Pose& pose);

}  // namespace clothsim
