// SPDX-License-Identifier: MIT
//
// Where a standing humanoid's parts are in its bind pose, found from the shape of its skeleton
// and skin (joint names are not needed): what the built-in garments are cut and sized by.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "clothsim/body.h"
#include "clothsim/result.h"
#include "clothsim/types.h"

namespace clothsim {

/// Side 0 is the body's +X side, side 1 its −X side (its left and right when it faces +Z).
struct BodyLandmarks {
  Real floor = 0;   ///< Lowest y of the bind-pose skin (m).
  Real height = 0;  ///< Skin height (m).
  std::int32_t pelvis = -1;  ///< The joint the legs hang from (a pelvis/hips joint by name first).
  std::int32_t neck = -1;    ///< The first joint above the arms' branch on the way to the head.
  std::int32_t head = -1;    ///< The highest weighted joint with no weighted descendant.
  Vec3 pelvis_position = Vec3::Zero(), neck_position = Vec3::Zero(), head_position = Vec3::Zero();
  /// Per side: the arm chain's first joint (clavicle or upper arm), where the arm leaves the
  /// torso, the elbow and the hand's tip (bind-pose positions).
  std::array<std::int32_t, 2> arm_root{{-1, -1}};
  std::array<Vec3, 2> shoulder{}, elbow{}, hand{};
  /// Per joint: 0 not an arm, 1 + side for the joints of that side's arm chain (and below it).
  std::vector<std::uint8_t> arm_side;
  /// Per side: the leg chain's first joint (the hip), the knee and the ankle, when the skeleton
  /// has two chains hanging from the spine down to near the floor (`has_legs`).
  bool has_legs = false;
  std::array<Vec3, 2> hip{}, knee{}, ankle{};
  /// Half the torso's width at the shoulders (m): the lateral reach of the skin that no arm
  /// joint dominates, about the spine.
  Real torso_half_width = 0;
};

/// Finds the landmarks of a skinned body standing upright (+Y) in its bind pose, arms away from
/// the sides or hanging (T-pose, A-pose). Errors for a body without a skeleton, skin weights or
/// two arms.
Result<BodyLandmarks> find_landmarks(const Body& body);

}  // namespace clothsim
