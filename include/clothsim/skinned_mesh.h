// SPDX-License-Identifier: MIT
//
// Skinned mesh: a triangle mesh whose vertices carry up to four joint weights summing to one.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "clothsim/mesh.h"
#include "clothsim/result.h"

namespace clothsim {

constexpr int kMaxInfluences = 4;

/// Up to four (joint, weight) pairs. Unused slots have weight 0 (and joint 0).
struct SkinWeights {
  std::array<std::uint16_t, kMaxInfluences> joints{};
  std::array<Real, kMaxInfluences> weights{};

  /// One joint with weight 1.
  static SkinWeights rigid(std::uint16_t joint) {
    SkinWeights w;
    w.joints[0] = joint;
    w.weights[0] = 1;
    return w;
  }
  Real sum() const { return weights[0] + weights[1] + weights[2] + weights[3]; }
};

/// Keeps the `kMaxInfluences` largest of any number of (joint, weight) pairs, renormalised to sum
/// to one, largest first. Returns a rigid binding to `fallback_joint` if every weight is <= 0.
SkinWeights make_skin_weights(const std::uint16_t* joints, const Real* weights, std::size_t count,
                              std::uint16_t fallback_joint = 0);

struct SkinnedMesh {
  TriangleMesh mesh;
  std::vector<SkinWeights> weights;  ///< One per vertex.
};

/// Tolerance on |sum of weights - 1| accepted from user input.
constexpr Real kWeightSumTolerance = Real(1e-3);

/// Checks the mesh, one weight set per vertex, weights finite, non-negative and summing to 1,
/// joint indices below `joint_count`.
Status validate_skinned_mesh(const SkinnedMesh& skinned, std::size_t joint_count);

}  // namespace clothsim
