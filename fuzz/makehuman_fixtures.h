// SPDX-License-Identifier: MIT
//
// The small MakeHuman-style files fuzz_makehuman parses its inputs against, and from which
// make_corpus writes its seeds: a body mesh with a `body` group and a helper group, a two-bone
// MPFB2 rig, weights, a pose, a garment OBJ and its `.mhclo` binding.
#pragma once

#include <string>

namespace clothsim::fuzz {

// Input's first byte (mod 5): which reader gets the rest of the input as its file.
enum class MakeHumanReader { kObj, kRig, kWeights, kMhclo, kPose };

inline const char* kBodyObj =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 2 0\nv 1 2 0\nv 0.5 0.5 0.1\ng body\nf 1 2 3 4\nf 4 3 6 5\n"
    "g helper-tights\nf 1 2 7\n";
inline const char* kRigJson = R"({"Hips": {"parent": "", "roll": 0.1,
  "head": {"strategy": "MEAN", "vertex_indices": [0, 1]}, "tail": {"strategy": "MEAN", "vertex_indices": [2, 3]}},
 "Spine": {"parent": "Hips", "roll": 0,
  "head": {"strategy": "CUBE", "cube_name": "body", "default_position": [0, 0, 1]},
  "tail": {"strategy": "MEAN", "vertex_indices": [4, 5]}}})";
inline const char* kWeightsJson = R"({"weights": {"Hips": [[0, 1.0], [1, 1.0], [2, 0.5], [3, 0.5], [6, 1]],
 "Spine": [[2, 0.5], [3, 0.5], [4, 1.0], [5, 1.0]]}})";
inline const char* kPoseJson =
    R"({"bone_rotations": {"Spine": [0.1, -0.2, 0.3]}, "bone_translations": {"Hips": [0, 0.01, 0]}})";
inline const char* kGarmentObj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
inline const char* kMhclo =
    "name garment\nobj_file garment.obj\nx_scale 0 1 1.0\ny_scale 0 3 1.0\nz_scale 0 6 0.1\nz_depth 3\nverts 0\n"
    "0 1 2 0.5 0.25 0.25 0.01 0.02 0.03\n3 4 6 0.2 0.3 0.5 0 0 0.01\n5\ndelete_verts\n0 - 2 5\n";

}  // namespace clothsim::fuzz
