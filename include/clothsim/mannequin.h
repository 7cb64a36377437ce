// SPDX-License-Identifier: MIT
//
// A procedural character that needs no files: a skinned mannequin and its walk cycle, the body
// of the demo's default scene, of hello_clothsim and of the tests.
#pragma once

#include "clothsim/animation.h"
#include "clothsim/body.h"

namespace clothsim {

struct MannequinOptions {
  int ring_segments = 48;  ///< Vertices around the torso (limbs use fewer).
};

/// A skinned humanoid in metres, +Y up, facing +Z, about 1.7 m tall, feet at y = 0: pelvis, spine,
/// chest, neck, head, and per side thigh, shin, foot, upper arm, forearm, hand (17 joints).
/// About 4500 vertices of overlapping capped tubes with weights blended across each joint, and
/// one clip: its walk (make_walk_clip).
Body make_mannequin(const MannequinOptions& options = {});

/// A looping procedural walk cycle for the mannequin's skeleton, in place: a walk forward at
/// kMannequinWalkSpeed is the pose's world transform.
AnimationClip make_walk_clip(const Skeleton& skeleton, Real period = 1.0f);
/// Forward speed (m/s) of the walk, along +Z.
constexpr Real kMannequinWalkSpeed = 1.2f;

}  // namespace clothsim
