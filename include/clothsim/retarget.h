// SPDX-License-Identifier: MIT
//
// Retargeting a clip from one skeleton onto another by joint name: motion capture (BVH) onto a
// game rig. Each matched joint turns in the world by as much as its source joint turned since a
// reference pose both skeletons share (a T-pose, say), so bone lengths, rest orientations and
// joint frames may all differ; the root's travel is scaled by the skeletons' size ratio.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "clothsim/animation.h"
#include "clothsim/result.h"
#include "clothsim/skeleton.h"

namespace clothsim {

struct RetargetSettings {
  /// Time (s) in the source clip at which it is in the reference pose.
  Real source_reference_time = 0;
  /// The target's local joint transforms in the same pose (e.g. io::load_mpfb_pose of a T-pose);
  /// empty = the pose the target's skin is bound in (Skeleton::inverse_bind), which is its rest
  /// pose unless the file's nodes hold another one.
  std::vector<JointTransform> target_reference;
  /// Target metres per source unit; 0 = measured: the root's height above the lowest matched
  /// joint (the leg) in the two reference poses.
  Real scale = 0;
  /// Drop the keys up to the reference time: a T-pose frame a converter put before the motion is
  /// not part of it. The clip then starts at the first key after it.
  bool skip_reference_keys = true;
  /// (source, target) names matched besides equal names. Names also match when they differ only
  /// in case, a "prefix:" (mixamorig:) or punctuation; `LeftHandIndex1` ↔ `LeftHandFinger1` (CMU
  /// BVH ↔ MakeHuman cmu_mb) is built in.
  std::vector<std::pair<std::string, std::string>> aliases;
};

struct RetargetReport {
  std::vector<std::pair<std::string, std::string>> matched;  ///< (source, target) joint names.
  std::vector<std::string> unmatched_target;                 ///< Target joints that keep their reference pose.
  std::string root;                                          ///< The target joint that carries the travel.
  Real scale = 0;                                            ///< Target metres per source unit used.
  Real yaw = 0;  ///< Radians about +Y that turn the source's reference pose onto the target's.
};

/// The clip on `target`'s joints, keyed at the source's root key times. Errors: fewer than two
/// joints matched, a clip with no keys after the reference, or a mismatched reference pose size.
Result<AnimationClip> retarget_clip(const Skeleton& source, const AnimationClip& clip, const Skeleton& target,
                                    const RetargetSettings& settings = {}, RetargetReport* report = nullptr);

}  // namespace clothsim
