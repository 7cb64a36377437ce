// SPDX-License-Identifier: MIT
#include "file_scene.h"

#include <cmath>
#include <cstdlib>

namespace clothsim::scenes {

// A scene from a body file, with a garment file or a built-in garment fitted to the body.
Result<Scene> make_file_scene(const std::string& body_file, const io::ImportSettings& body_import, const std::string& clip_arg,
                                      const std::string& garment_arg, const io::ImportSettings& garment_import,
                                      const SceneOverrides& overrides) {
  Result<Body> loaded = io::load_body(body_file, body_import);
  if (!loaded) return loaded.error();
  auto body = std::make_shared<Body>(std::move(loaded.value()));
  int clip = body->clips.empty() ? -1 : 0;
  if (clip_arg == "none") {
    clip = -1;
  } else if (!clip_arg.empty()) {
    clip = body->find_clip(clip_arg);
    if (clip < 0) {
      char* end = nullptr;
      const long index = std::strtol(clip_arg.c_str(), &end, 10);
      if (end != nullptr && *end == '\0' && index >= 0 && index < static_cast<long>(body->clips.size())) clip = static_cast<int>(index);
    }
    if (clip < 0) {
      std::string names;
      for (const AnimationClip& c : body->clips) names += (names.empty() ? "" : ", ") + c.name;
      return make_error(ErrorCode::kInvalidArgument, "'" + body_file + "' has no clip '" + clip_arg + "' (clips: " +
                                                         (names.empty() ? "none" : names) + ")");
    }
  }
  TriangleMesh garment;
  const std::string g = garment_arg.empty() ? "skirt" : garment_arg;
  if (g == "skirt" || g == "cape" || g == "tube") {
    Result<TriangleMesh> made = g == "skirt" ? make_skirt(*body) : (g == "cape" ? make_cape(*body) : make_torso_tube(*body));
    if (!made) return made.error();
    garment = std::move(made.value());
  } else {
    Result<io::ImportedGarment> imported = io::load_garment(g, garment_import);
    if (!imported) return imported.error();
    garment = std::move(imported.value().mesh);
  }
  BuildSettings build;
  if (overrides.stiffness > 0) build.springs.structural_stiffness = overrides.stiffness;
  if (overrides.density > 0) build.springs.density = overrides.density;
  Result<Scene> scene = make_body_scene(body_file, body, garment, clip, build);
  if (!scene) return scene;
  scene->description = "'" + g + "' on '" + body_file + "'" + (clip >= 0 ? ", clip '" + body->clips[static_cast<std::size_t>(clip)].name + "'" : ", rest pose");
  if (clip >= 0) scene->frames = std::max(60, static_cast<int>(std::ceil(body->clips[static_cast<std::size_t>(clip)].duration * scene->fps)));
  for (const std::string& w : body->warnings) scene->warnings.push_back("body: " + w);
  return scene;
}

}  // namespace clothsim::scenes
