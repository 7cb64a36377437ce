// SPDX-License-Identifier: MIT
//
// Body: the character a garment is dressed on — its skinned surface, skeleton and clips.
#pragma once

#include <string>
#include <vector>

#include "clothsim/animation.h"
#include "clothsim/result.h"
#include "clothsim/skeleton.h"
#include "clothsim/skinned_mesh.h"

namespace clothsim {

struct Body {
  SkinnedMesh skin;  ///< Bind-pose surface in model space (metres, +Y up).
  Skeleton skeleton;
  std::vector<AnimationClip> clips;
  /// Which source mesh each vertex came from (bodies merged from several meshes); may be empty.
  std::vector<std::uint32_t> source_mesh;
  std::vector<std::string> mesh_names;
  std::vector<std::string> warnings;  ///< Non-fatal findings of whoever made the body.

  /// Index of the clip with this name, or -1.
  std::int32_t find_clip(std::string_view name) const;
};

/// Checks the skeleton, the skin against it, and every clip.
Status validate_body(const Body& body);

}  // namespace clothsim
