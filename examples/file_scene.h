// SPDX-License-Identifier: MIT
//
// A scene from files: a body (with a clip) and a garment file or a built-in garment fitted to it.
// Shared by clothsim-demo and clothsim-viewer.
#pragma once

#include <string>

#include "clothsim/clothsim.h"
#include "scenes.h"

namespace clothsim::scenes {

/// `clip_arg`: a clip name or index, "none" for the rest pose, "" for clip 0. `garment_arg`: a
/// file, or skirt / cape / tube for a built-in garment fitted to the body.
Result<Scene> make_file_scene(const std::string& body_file, const io::ImportSettings& body_import, const std::string& clip_arg,
                              const std::string& garment_arg, const io::ImportSettings& garment_import,
                              const SceneOverrides& overrides);

}  // namespace clothsim::scenes
