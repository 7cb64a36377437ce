// SPDX-License-Identifier: MIT
#include "scene_options.h"

#include <cmath>
#include <cstdlib>

namespace clothsim::scenes {

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

Error refuse(const std::string& why) { return make_error(ErrorCode::kInvalidArgument, why); }

// A clip by name or index, "none" for the rest pose (-1), "" for clip 0 (or none).
Result<int> find_clip(const Body& body, const std::string& arg, const std::string& file) {
  if (arg == "none" || (arg.empty() && body.clips.empty())) return -1;
  if (arg.empty()) return 0;
  const std::int32_t by_name = body.find_clip(arg);
  if (by_name >= 0) return by_name;
  char* end = nullptr;
  const long index = std::strtol(arg.c_str(), &end, 10);
  if (end != nullptr && *end == '\0' && index >= 0 && index < static_cast<long>(body.clips.size())) return static_cast<int>(index);
  std::vector<std::string> names;
  for (const AnimationClip& c : body.clips) names.push_back(c.name);
  return make_error(ErrorCode::kInvalidArgument,
                    "'" + file + "' has no clip '" + arg + "' (clips: " + (names.empty() ? "none" : joined(names)) + ")");
}

// The garment to dress `body` in: a built-in fitted to it, or a file in its bind pose.
Result<TriangleMesh> load_garment_arg(const Body& body, const std::string& arg, const SceneOptions& o) {
  if (is_builtin_garment(arg)) return make_builtin_garment(body, arg);
  io::ImportSettings import;
  if (!io::units_from_string(o.garment_units, import.units)) return refuse("--garment-units must be m, dm, cm or mm");
  if (!io::up_axis_from_string(o.garment_up, import.up)) return refuse("--garment-up must be x, y or z");
  import.meshes = o.garment_meshes;
  Result<io::ImportedGarment> imported = io::load_garment(arg, import);
  if (!imported) return imported.error();
  return std::move(imported.value().mesh);
}

// The flags that only some scenes can use.
Status check_flags(const CLI::App& app, const SceneOptions& o) {
  const bool from_file = !o.body_file.empty();
  if (from_file && app.count("--scene") > 0) return refuse("--scene and --body each name a scene: give one of them");
  if (!from_file)
    for (const char* flag : {"--body-units", "--body-up", "--body-mesh"})
      if (app.count(flag) > 0) return refuse(std::string(flag) + " applies to --body only");
  const bool has_body = from_file || o.scene == "character";
  if (!has_body) {
    for (const char* flag : {"--garment", "--clip", "--density"})
      if (app.count(flag) > 0)
        return refuse("--scene " + o.scene + " has no body: " + flag + " needs --body or --scene character");
  }
  if (o.garments.size() > 1)
    return refuse("several --garment (an outfit) need layered garments, which this version does not simulate yet");
  const bool garment_file = !o.garments.empty() && !is_builtin_garment(o.garments[0]);
  if (!garment_file)
    for (const char* flag : {"--garment-units", "--garment-up", "--garment-mesh"})
      if (app.count(flag) > 0) return refuse(std::string(flag) + " applies to a garment file only, not to a built-in garment");
  return {};
}

Result<Scene> make_file_scene(const SceneOptions& o, const SceneOverrides& overrides) {
  io::ImportSettings body_import;
  if (!io::units_from_string(o.body_units, body_import.units)) return refuse("--body-units must be m, dm, cm or mm");
  if (!io::up_axis_from_string(o.body_up, body_import.up)) return refuse("--body-up must be x, y or z");
  body_import.meshes = o.body_meshes;
  Result<Body> loaded = io::load_body(o.body_file, body_import);
  if (!loaded) return loaded.error();
  auto body = std::make_shared<Body>(std::move(loaded.value()));
  Result<int> clip = find_clip(*body, o.clip, o.body_file);
  if (!clip) return clip.error();
  const std::string garment_name = o.garments.empty() ? "skirt" : o.garments[0];
  Result<TriangleMesh> garment = load_garment_arg(*body, garment_name, o);
  if (!garment) return garment.error();
  BuildSettings build;
  if (overrides.stiffness > 0) build.springs.structural_stiffness = overrides.stiffness;
  if (overrides.density > 0) build.springs.density = overrides.density;
  Result<Scene> scene = make_body_scene(o.body_file, body, garment.value(), clip.value(), build);
  if (!scene) return scene;
  const int c = clip.value();
  scene->description = "'" + garment_name + "' on '" + o.body_file + "'" +
                       (c >= 0 ? ", clip '" + body->clips[static_cast<std::size_t>(c)].name + "'" : ", rest pose");
  if (c >= 0) scene->frames = std::max(60, static_cast<int>(std::ceil(body->clips[static_cast<std::size_t>(c)].duration * scene->fps)));
  for (const std::string& w : body->warnings) scene->warnings.push_back("body: " + w);
  return scene;
}

}  // namespace

void add_scene_options(CLI::App& app, SceneOptions& o) {
  app.add_option("--scene", o.scene, "scene: " + joined(scene_names()))->capture_default_str();
  app.add_option("--body", o.body_file, "skinned body to dress (.glb, .gltf, .x, .fbx, .dae, .obj, ...)");
  app.add_option("--clip", o.clip, "clip of the body to play, by name or index (default 0; none: rest pose)");
  app.add_option("--body-units", o.body_units, "units of --body: m, dm, cm, mm")->capture_default_str();
  app.add_option("--body-up", o.body_up, "up axis of --body: x, y, z")->capture_default_str();
  app.add_option("--body-mesh", o.body_meshes, "only these meshes of --body (repeatable)");
  app.add_option("--garment", o.garments,
                 "garment file in the body's bind pose, or a built-in fitted to the body: " + joined(builtin_garment_names()));
  app.add_option("--garment-units", o.garment_units, "units of a --garment file: m, dm, cm, mm")->capture_default_str();
  app.add_option("--garment-up", o.garment_up, "up axis of a --garment file: x, y, z")->capture_default_str();
  app.add_option("--garment-mesh", o.garment_meshes, "only these meshes of a --garment file (repeatable)");
  app.add_option("--stiffness", o.stiffness, "structural stiffness in N/m")->check(CLI::PositiveNumber);
  app.add_option("--density", o.density, "surface density in kg/m² (scenes with a body)")->check(CLI::PositiveNumber);
}

Result<Scene> make_scene(const CLI::App& app, const SceneOptions& o) {
  if (Status s = check_flags(app, o); !s) return s.error();
  SceneOverrides overrides;
  overrides.stiffness = static_cast<Real>(o.stiffness);
  overrides.density = static_cast<Real>(o.density);
  if (!o.body_file.empty()) return make_file_scene(o, overrides);
  if (o.scene != "character" || (o.garments.empty() && o.clip.empty())) return make_scene(o.scene, overrides);
  // The character in another garment, or playing another clip of the mannequin's.
  const std::shared_ptr<const Body> body = mannequin();
  if (Result<int> clip = find_clip(*body, o.clip, "character"); !clip) return clip.error();
  const std::string garment_name = o.garments.empty() ? "skirt" : o.garments[0];
  Result<TriangleMesh> garment = load_garment_arg(*body, garment_name, o);
  if (!garment) return garment.error();
  Result<Scene> scene = make_character_scene(garment.value(), garment_name, overrides);
  if (scene && o.clip == "none") {
    const Pose rest = bind_pose(scene->body->skeleton);
    scene->pose_at = [rest](double, Pose& pose) { pose = rest; };
  }
  return scene;
}

}  // namespace clothsim::scenes
