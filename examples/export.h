// SPDX-License-Identifier: MIT
//
// Exporting a simulated garment: a glTF 2.0 binary (.glb) with one mesh node per frame, each
// shown during its frame by a step scale animation (Blender, three.js and assimp read it), or a
// numbered OBJ sequence.
#pragma once

#include <string>
#include <vector>

#include "clothsim/clothsim.h"

namespace clothsim::demo {

struct Recording {
  std::vector<Triangle> triangles;
  std::vector<std::vector<Vec3>> positions, normals;  ///< One entry per frame.
  double fps = 60;
};

/// Writes `recording` to FILE.glb, or to a printf pattern such as DIR/frame_%04d.obj.
Status export_recording(const Recording& recording, const std::string& target);

}  // namespace clothsim::demo
