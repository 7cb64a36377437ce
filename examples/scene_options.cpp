// SPDX-License-Identifier: MIT
#include "scene_options.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>

namespace clothsim::scenes {

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

Error refuse(const std::string& why) { return make_error(ErrorCode::kInvalidArgument, why); }

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// --clip names a file (to retarget) rather than a clip of the body when it has an extension and exists.
bool looks_like_file(const std::string& arg) { return arg.find('.') != std::string::npos && std::ifstream(arg).good(); }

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

// The garment to dress `body` in: a built-in fitted to it, a `.mhclo` bound to a rigged
// MakeHuman body, or a file in its bind pose.
struct GarmentArg {
  TriangleMesh mesh;
  std::vector<SkinWeights> binding_skin;  ///< A .mhclo's own skin (empty otherwise).
  std::vector<std::uint32_t> hidden_body_vertices;  ///< A .mhclo's delete_verts.
  std::optional<FitReport> fit;                     ///< --fit's report.
  std::optional<TriangleMesh> render_mesh;          ///< --sim-vertices: the mesh as given.
  double simplify_seconds = -1;                     ///< --sim-vertices: simplify_mesh's time.
};

// What a scene keeps of its garment beyond the mesh it simulates: the render mesh, the fit's
// report and warnings, the hidden body vertices.
void hand_over(GarmentArg& garment, Scene& scene) {
  scene.hidden_body_vertices = std::move(garment.hidden_body_vertices);
  scene.render_mesh = std::move(garment.render_mesh);
  if (garment.simplify_seconds >= 0) scene.facts.push_back({"simplify_seconds", garment.simplify_seconds});
  scene.fit = std::move(garment.fit);
  if (scene.fit) scene.warnings.insert(scene.warnings.end(), scene.fit->warnings.begin(), scene.fit->warnings.end());
}

// The springs' flags as the scenes take them.
SceneOverrides overrides_of(const SceneOptions& o) {
  SceneOverrides overrides;
  overrides.stiffness = static_cast<Real>(o.stiffness);
  overrides.density = static_cast<Real>(o.density);
  overrides.solver_parts = o.solver_parts;
  overrides.skin_smoothing = o.skin_smoothing;
  return overrides;
}

// --sim-vertices N: the garment simulated as a coarser mesh made from it, the given one drawn.
Status make_coarse(GarmentArg& garment, const SceneOptions& o) {
  if (o.sim_vertices <= 0) return {};
  SimplifySettings settings;
  settings.target_vertices = static_cast<std::size_t>(o.sim_vertices);
  const auto start = std::chrono::steady_clock::now();
  Result<TriangleMesh> coarse = simplify_mesh(garment.mesh, settings);
  garment.simplify_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!coarse) return make_error(coarse.error().code, "--sim-vertices: " + coarse.message());
  garment.render_mesh = std::move(garment.mesh);
  garment.mesh = std::move(coarse.value());
  return {};
}

// --lod-switch F:M: frame F and about M vertices (0: the garment as given); false when malformed.
bool parse_lod_switch(const std::string& text, int& frame, int& vertices) {
  char tail = 0;
  return std::sscanf(text.c_str(), "%d:%d%c", &frame, &vertices, &tail) == 2 && frame >= 1 && (vertices == 0 || vertices >= 16);
}

// --lod-switch: the level switched to, from the garment as given (the render mesh), built as the
// scene's asset was.
Status add_lod_level(Scene& scene, const SceneOptions& o, const BuildSettings& build) {
  if (o.lod_switch.empty()) return {};
  int frame = 0, vertices = 0;
  parse_lod_switch(o.lod_switch, frame, vertices);  // checked with the flags
  if (!scene.render_mesh) scene.render_mesh = scene.asset->mesh;  // drawn on either level
  TriangleMesh level = *scene.render_mesh;
  if (vertices > 0) {
    SimplifySettings simplify;
    simplify.target_vertices = static_cast<std::size_t>(vertices);
    Result<TriangleMesh> coarse = simplify_mesh(level, simplify);
    if (!coarse) return make_error(coarse.error().code, "--lod-switch: " + coarse.message());
    level = std::move(coarse.value());
  }
  Result<std::shared_ptr<const GarmentAsset>> asset = build_garment(*scene.body, level, build);
  if (!asset) return make_error(asset.error().code, "--lod-switch: " + asset.message());
  scene.lod_level = std::move(asset.value());
  scene.lod_frame = frame;
  return {};
}

// --render-detail: the render mesh built as the scene's asset was (the fine garment the detail
// learns from; the demo trains it with its final settings).
Status build_render_fine(Scene& scene, const SceneOptions& o, const BuildSettings& build,
                         std::shared_ptr<const GarmentAsset>& fine) {
  if (o.render_detail <= 0) return {};
  Result<std::shared_ptr<const GarmentAsset>> asset = build_garment(*scene.body, *scene.render_mesh, build);
  if (!asset) return make_error(asset.error().code, "--render-detail: " + asset.message());
  fine = std::move(asset.value());
  return {};
}

// `inner`: with --fit, the garments already on the body (an outfit's layers under this one).
Result<GarmentArg> load_garment_arg(const Body& body, const std::string& arg, const SceneOptions& o,
                                    const io::RiggedBody* rigged, Scene* facts, Span<const TriangleMesh> inner = {}) {
  GarmentArg out;
  if (is_builtin_garment(arg)) {
    Result<TriangleMesh> mesh = make_builtin_garment(body, arg);
    if (!mesh) return mesh.error();
    out.mesh = std::move(mesh.value());
    return out;
  }
  if (ends_with(arg, ".mhclo")) {
    if (rigged == nullptr)
      return refuse(
          "a .mhclo garment is bound to the MakeHuman mesh: it needs --body base.obj with --body-rig and "
          "--body-weights");
    Result<io::MhcloGarment> bound = io::load_mhclo(arg, *rigged);
    if (!bound) return bound.error();
    if (facts) {
      facts->facts.push_back({"hidden_body_vertices", double(bound->hidden_body_vertices.size())});
      facts->facts.push_back({"pushed_out_vertices", double(bound->pushed_out)});
      facts->facts.push_back({"max_push_out_m", double(bound->max_push_out)});
      facts->facts.push_back({"z_depth", double(bound->z_depth)});
      for (const std::string& w : bound->warnings) facts->warnings.push_back("garment: " + w);
    }
    out.mesh = std::move(bound->mesh);
    out.binding_skin = std::move(bound->skin);
    out.hidden_body_vertices = std::move(bound->hidden_body_vertices);
    return out;
  }
  io::ImportSettings import;
  if (!io::units_from_string(o.garment_units, import.units)) return refuse("--garment-units must be m, dm, cm or mm");
  if (!io::up_axis_from_string(o.garment_up, import.up)) return refuse("--garment-up must be x, y or z");
  import.meshes = o.garment_meshes;
  Result<io::ImportedGarment> imported = io::load_garment(arg, import);
  if (!imported) return imported.error();
  out.mesh = std::move(imported.value().mesh);
  if (o.fit) {
    FitSettings fit;
    fit.max_grading = static_cast<Real>(o.fit_grading);
    for (std::size_t i = 0; i + 6 <= o.fit_landmarks.size(); i += 6) {
      const double* l = &o.fit_landmarks[i];
      fit.landmarks.push_back({Vec3(Real(l[0]), Real(l[1]), Real(l[2])), Vec3(Real(l[3]), Real(l[4]), Real(l[5]))});
    }
    Result<FittedGarment> fitted = fit_garment(body, out.mesh, inner, fit);
    if (!fitted) return make_error(fitted.error().code, "--fit: '" + arg + "': " + fitted.message());
    out.mesh = std::move(fitted->mesh);
    out.fit = std::move(fitted->report);
  }
  return out;
}

// `--clip FILE`: the file's first clip retargeted onto the body by joint name and appended to its
// clips. The reference pose (the clip's frame 0) is --clip-reference, else MPFB2's T-pose for the
// rig when it sits beside the rig (poses/<rig>_fk/t-pose.json), else the pose the body's skin is
// bound in.
Result<int> add_clip_from_file(Body& body, const std::string& file, const SceneOptions& o, const std::string& rig_name,
                               Scene& scene) {
  Result<Body> source = io::load_body(file);
  if (!source) return source.error();
  if (source->clips.empty()) return refuse("'" + file + "' has no clip");
  RetargetSettings settings;
  std::string reference = o.clip_reference;
  if (reference.empty() && !o.body_rig.empty()) {
    const std::string rigs = o.body_rig.substr(0, o.body_rig.find_last_of('/') + 1);
    const std::string t_pose = rigs + "../poses/" + rig_name + "_fk/t-pose.json";
    if (std::ifstream(t_pose).good()) reference = t_pose;
  }
  if (!reference.empty() && reference != "rest") {
    Result<std::vector<JointTransform>> pose = io::load_mpfb_pose(reference, body.skeleton);
    if (!pose) return pose.error();
    settings.target_reference = std::move(pose.value());
    scene.warnings.push_back("clip: frame 0 of '" + file + "' matched to the pose in '" + reference + "'");
  } else {
    scene.warnings.push_back("clip: frame 0 of '" + file +
                             "' matched to the body's bind pose (--clip-reference FILE to give another)");
  }
  RetargetReport report;
  Result<AnimationClip> clip = retarget_clip(source->skeleton, source->clips[0], body.skeleton, settings, &report);
  if (!clip) return make_error(clip.error().code, "'" + file + "': " + clip.message());
  clip->name = file.substr(file.find_last_of('/') + 1);
  scene.facts.push_back({"retarget_matched_joints", double(report.matched.size())});
  scene.facts.push_back({"retarget_unmatched_joints", double(report.unmatched_target.size())});
  scene.facts.push_back({"retarget_scale", double(report.scale)});
  scene.facts.push_back({"retarget_yaw_deg", double(report.yaw * 180 / kPi)});
  body.clips.push_back(std::move(clip.value()));
  return static_cast<int>(body.clips.size() - 1);
}

// The flags that only some scenes can use.
Status check_flags(const CLI::App& app, const SceneOptions& o) {
  const bool from_file = !o.body_file.empty();
  if (from_file && app.count("--scene") > 0) return refuse("--scene and --body each name a scene: give one of them");
  if (!from_file)
    for (const char* flag : {"--body-units", "--body-up", "--body-mesh", "--body-rig", "--body-weights", "--clip-wrap"})
      if (app.count(flag) > 0) return refuse(std::string(flag) + " applies to --body only");
  const bool has_body = from_file || o.scene == "character";
  if (!has_body) {
    for (const char* flag : {"--garment", "--clip", "--density", "--sim-vertices"})
      if (app.count(flag) > 0)
        return refuse("--scene " + o.scene + " has no body: " + flag + " needs --body or --scene character");
  }
  if (o.body_rig.empty() != o.body_weights.empty()) return refuse("--body-rig and --body-weights go together");
  if (!o.clip_wrap.empty() && o.clip_wrap != "loop" && o.clip_wrap != "clamp")
    return refuse("--clip-wrap must be loop or clamp");
  if (o.garment_skin != "transfer" && o.garment_skin != "binding")
    return refuse("--garment-skin must be transfer or binding");
  if (o.garment_skin == "binding" && (o.garments.empty() || !ends_with(o.garments[0], ".mhclo")))
    return refuse("--garment-skin binding needs a .mhclo garment (it has its own skin)");
  const bool fit_flags = app.count("--fit-landmark") > 0 || app.count("--fit-grading") > 0;
  if (fit_flags && !o.fit) return refuse("--fit-landmark and --fit-grading go with --fit");
  if (o.fit && (o.garments.empty() || is_builtin_garment(o.garments[0]) || ends_with(o.garments[0], ".mhclo")))
    return refuse("--fit applies to a --garment file (a built-in or a .mhclo garment is already on its body)");
  if (o.sim_vertices > 0 && o.garment_skin == "binding")
    return refuse("--sim-vertices makes a new mesh: a .mhclo's own skin (--garment-skin binding) does not apply to it");
  if (!o.clip_reference.empty() && !looks_like_file(o.clip))
    return refuse("--clip-reference applies to a clip from a file (--clip FILE) only");
  if (!from_file && looks_like_file(o.clip)) return refuse("--clip FILE retargets onto a body file: it needs --body");
  if (o.garments.size() > 1 && o.sim_vertices > 0) return refuse("--sim-vertices applies to one garment, not to an outfit");
  if (o.render_detail > 0 && (o.sim_vertices == 0 || !o.lod_switch.empty()))
    return refuse("--render-detail needs --sim-vertices (the detail of the given garment drawn on the coarse one), without --lod-switch");
  if ((o.render_curved || o.render_keep_out) && o.sim_vertices == 0 && o.lod_switch.empty())
    return refuse(std::string(o.render_curved ? "--render-curved" : "--render-keep-out") +
                  " draws the garment on a simulated mesh: it needs --sim-vertices or --lod-switch");
  if (!o.lod_switch.empty()) {
    int frame = 0, vertices = 0;
    if (!parse_lod_switch(o.lod_switch, frame, vertices))
      return refuse("--lod-switch needs FRAME:VERTICES (frame >= 1; vertices 0 for the garment as given, else >= 16), got '" +
                    o.lod_switch + "'");
    if (o.garments.size() > 1) return refuse("--lod-switch applies to one garment, not to an outfit");
    if (o.garment_skin == "binding") return refuse("--lod-switch makes a new mesh: --garment-skin binding does not apply to it");
    if (o.body_file.empty() && o.scene != "character") return refuse("--lod-switch needs a body: --body or --scene character");
  }
  const bool garment_file = !o.garments.empty() && !is_builtin_garment(o.garments[0]);
  if (!garment_file)
    for (const char* flag : {"--garment-units", "--garment-up", "--garment-mesh"})
      if (app.count(flag) > 0) return refuse(std::string(flag) + " applies to a garment file only, not to a built-in garment");
  return {};
}

Result<Scene> make_file_scene(const SceneOptions& o, const SceneOverrides& overrides, std::shared_ptr<const GarmentAsset>& fine) {
  io::ImportSettings body_import;
  if (!io::units_from_string(o.body_units, body_import.units)) return refuse("--body-units must be m, dm, cm or mm");
  if (!io::up_axis_from_string(o.body_up, body_import.up)) return refuse("--body-up must be x, y or z");
  body_import.meshes = o.body_meshes;
  std::shared_ptr<Body> body;
  std::optional<io::RiggedBody> rigged;
  if (!o.body_rig.empty()) {
    io::RiggedBodySettings rig_settings;
    rig_settings.import = body_import;
    Result<io::RiggedBody> loaded = io::load_rigged_body(o.body_file, o.body_rig, o.body_weights, rig_settings);
    if (!loaded) return loaded.error();
    rigged = std::move(loaded.value());
    body = std::make_shared<Body>(rigged->body);
  } else {
    Result<Body> loaded = io::load_body(o.body_file, body_import);
    if (!loaded) return loaded.error();
    body = std::make_shared<Body>(std::move(loaded.value()));
  }
  Scene facts;
  const bool clip_file = looks_like_file(o.clip);
  Result<int> clip = clip_file ? add_clip_from_file(*body, o.clip, o, rigged ? rigged->rig_name : std::string(), facts)
                               : find_clip(*body, o.clip, o.body_file);
  if (!clip) return clip.error();
  const std::string garment_name = o.garments.empty() ? "skirt" : o.garments[0];
  Result<GarmentArg> garment = load_garment_arg(*body, garment_name, o, rigged ? &*rigged : nullptr, &facts);
  if (!garment) return garment.error();
  if (Status s = make_coarse(*garment, o); !s) return s.error();
  const BuildSettings build = garment_build(*body, garment_name, overrides);
  const WrapMode wrap = o.clip_wrap == "loop"
                            ? WrapMode::kLoop
                            : (o.clip_wrap == "clamp" || clip_file ? WrapMode::kClamp : WrapMode::kLoop);
  Result<Scene> scene = make_body_scene(o.body_file, body, garment->mesh, clip.value(), build, wrap);
  if (!scene) return scene;
  if (o.garment_skin == "binding") {
    // MakeHuman's own skinning of clothes in place of skin transfer: the asset re-cooked with it.
    auto edited = std::make_shared<GarmentAsset>(*scene->asset);
    edited->skin = garment->binding_skin;
    if (Status s = cook_asset(*edited); !s) return s.error();
    scene->asset = edited;
  }
  const int c = clip.value();
  scene->description = "'" + garment_name + "' on '" + o.body_file + "'" +
                       (c >= 0 ? ", clip '" + body->clips[static_cast<std::size_t>(c)].name + "'" : ", rest pose");
  if (c >= 0) scene->frames = std::max(60, static_cast<int>(std::ceil(body->clips[static_cast<std::size_t>(c)].duration * scene->fps)));
  for (const std::string& w : body->warnings) scene->warnings.push_back("body: " + w);
  scene->warnings.insert(scene->warnings.end(), facts.warnings.begin(), facts.warnings.end());
  scene->facts = std::move(facts.facts);
  hand_over(*garment, *scene);
  if (Status s = add_lod_level(*scene, o, build); !s) return s.error();
  if (Status s = build_render_fine(*scene, o, build, fine); !s) return s.error();
  return scene;
}

}  // namespace

void add_scene_options(CLI::App& app, SceneOptions& o) {
  app.add_option("--scene", o.scene, "scene: " + joined(scene_names()))->capture_default_str();
  app.add_option("--body", o.body_file, "skinned body to dress (.glb, .gltf, .x, .fbx, .dae, .obj, ...)");
  app.add_option("--clip", o.clip,
                 "clip of the body to play, by name or index (default 0; none: rest pose), or an animation file (.bvh, "
                 "...) retargeted onto --body by joint name");
  app.add_option("--body-units", o.body_units, "units of --body: m, dm, cm, mm")->capture_default_str();
  app.add_option("--body-up", o.body_up, "up axis of --body: x, y, z")->capture_default_str();
  app.add_option("--body-mesh", o.body_meshes, "only these meshes of --body (repeatable)");
  app.add_option("--body-rig", o.body_rig,
                 "rig of an OBJ --body: MPFB2 rig.*.json or MakeHuman .mhskel (with --body-weights)");
  app.add_option("--body-weights", o.body_weights,
                 "skin weights of --body-rig: MPFB2 weights.*.json or MakeHuman .mhw");
  app.add_option("--clip-wrap", o.clip_wrap, "loop | clamp (default: loop, clamp for a --clip FILE)");
  app.add_option("--clip-reference", o.clip_reference,
                 "with --clip FILE: the body's pose at the clip's frame 0 (MPFB2 pose .json, or rest; default: the "
                 "rig's T-pose when found)");
  app.add_option("--garment-skin", o.garment_skin,
                 "transfer (skin transfer from the body) | binding (a .mhclo's own skin)")
      ->capture_default_str();
  app.add_option("--garment", o.garments,
                 "garment file in the body's bind pose, or a built-in fitted to the body: " + joined(builtin_garment_names()));
  app.add_option("--garment-units", o.garment_units, "units of a --garment file: m, dm, cm, mm")->capture_default_str();
  app.add_option("--garment-up", o.garment_up, "up axis of a --garment file: x, y, z")->capture_default_str();
  app.add_option("--garment-mesh", o.garment_meshes, "only these meshes of a --garment file (repeatable)");
  app.add_flag("--fit", o.fit, "fit the --garment file onto the body first (a garment made for another body: units, placement, drape)");
  app.add_option("--fit-landmark", o.fit_landmarks,
                 "with --fit: gx,gy,gz,bx,by,bz, a garment point (its file's units) and the body point (m) it goes to; "
                 "repeatable, overrides the automatic placement")
      ->expected(6)
      ->delimiter(',');
  app.add_option("--fit-grading", o.fit_grading, "with --fit: uniform growth allowed for a garment too small (1 = none; FitSettings::max_grading)")
      ->check(CLI::Range(1.0, 2.0))
      ->capture_default_str();
  app.add_option("--sim-vertices", o.sim_vertices,
                 "simulate a coarse mesh of about N vertices made from the garment, and draw the garment on it")
      ->check(CLI::Range(16, 10000000));
  app.add_flag("--render-curved", o.render_curved,
               "with --sim-vertices or --lod-switch: draw the garment on curved patches through the simulated vertices and "
               "normals (RenderMeshSettings::curved), not on flat triangles");
  app.add_flag("--render-keep-out", o.render_keep_out,
               "with --sim-vertices or --lod-switch: push the drawn garment's vertices out of the proxies "
               "(RenderMeshSettings::keep_out_of_proxies)");
  app.add_option("--render-detail", o.render_detail,
                 "with --sim-vertices: learn fine detail for the drawn garment from F frames of it simulated, tracking the coarse "
                 "one (train_render_detail), before the run")
      ->check(CLI::Range(1, 100000));
  app.add_option("--lod-switch", o.lod_switch,
                 "FRAME:N: at frame FRAME switch to a level of about N simulated vertices (0: the garment as given), "
                 "positions and velocities carried across, the garment drawn on both (GarmentLod)");
  app.add_option("--stiffness", o.stiffness, "structural stiffness in N/m")->check(CLI::PositiveNumber);
  app.add_option("--density", o.density, "surface density in kg/m² (scenes with a body)")->check(CLI::PositiveNumber);
  app.add_option("--solver-parts", o.solver_parts, "XPBD's pass in this many parts that threads share (SpringNetworkSettings::solver_parts)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--skin-smoothing", o.skin_smoothing,
                 "Laplacian passes of the garment's transferred skin weights along its edges (SkinTransferSettings::smoothing_passes)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  app.add_flag("--self-collision", o.self_collision, "cloth self-collision on (GarmentSettings::self_collision)");
  app.add_flag("--no-self-collision", o.no_self_collision, "cloth self-collision off (s4-pile has it on)");
  app.add_option("--self-thickness", o.self_thickness, "self-collision thickness in m (default 0.004)")->check(CLI::PositiveNumber);
  app.add_option("--self-interval", o.self_interval,
                 "self-collision on every N-th substep and the step's last, over the paths since it last ran (default 1)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--self-clear-interval", o.self_clear_interval,
                 "while the cloth is clear of itself, self-collision on every N-th substep only (default 4; 1: every substep)")
      ->check(CLI::Range(1, 1000));
  app.add_flag("--self-edges", o.self_edges, "self-collision with edge-edge tests too (SelfCollisionSettings::edges)");
  app.add_flag("--collision-edges", o.collision_edges,
               "structural and shear edges pushed out of the spheres and capsules too, not only particles (CollisionSettings::edges)");
  app.add_flag("--float-kernels", o.float_kernels,
               "XPBD's constraint passes in float, eight at a time with AVX2 (KernelPath::kFloat: faster, not the reference's bits)");
  app.add_option("--body-collider", o.body_collider,
                 "what keeps the cloth out of the body: proxies (its capsules), mesh (its skinned surface) or both")
      ->check(CLI::IsMember({"proxies", "mesh", "both"}));
}

namespace {

Result<Scene> make_scene_of_flags(const CLI::App& app, const SceneOptions& o, std::shared_ptr<const GarmentAsset>& fine) {
  if (Status s = check_flags(app, o); !s) return s.error();
  const SceneOverrides overrides = overrides_of(o);
  if (!o.body_file.empty()) return make_file_scene(o, overrides, fine);
  if (o.scene != "character" || (o.garments.empty() && o.clip.empty() && o.sim_vertices == 0 && o.lod_switch.empty()))
    return make_scene(o.scene, overrides);
  // The character in another garment, or playing another clip of the mannequin's.
  const std::shared_ptr<const Body> body = mannequin();
  if (Result<int> clip = find_clip(*body, o.clip, "character"); !clip) return clip.error();
  const std::string garment_name = o.garments.empty() ? "skirt" : o.garments[0];
  Result<GarmentArg> garment = load_garment_arg(*body, garment_name, o, nullptr, nullptr);
  if (!garment) return garment.error();
  if (Status s = make_coarse(*garment, o); !s) return s.error();
  Result<Scene> scene = make_character_scene(garment->mesh, garment_name, overrides);
  if (scene) hand_over(*garment, *scene);
  if (scene)
    if (Status s = add_lod_level(*scene, o, garment_build(*body, garment_name, overrides)); !s) return s.error();
  if (scene)
    if (Status s = build_render_fine(*scene, o, garment_build(*body, garment_name, overrides), fine); !s) return s.error();
  if (scene && o.clip == "none") {
    const Pose rest = bind_pose(scene->body->skeleton);
    scene->pose_at = [rest](double, Pose& pose) { pose = rest; };
  }
  return scene;
}

}  // namespace

Result<Scene> make_scene(const CLI::App& app, const SceneOptions& o) {
  if (o.self_collision && o.no_self_collision)
    return make_error(ErrorCode::kInvalidArgument, "--self-collision and --no-self-collision contradict each other");
  std::shared_ptr<const GarmentAsset> fine;  // --render-detail's
  Result<Scene> scene = make_scene_of_flags(app, o, fine);
  if (!scene) return scene;
  scene->render_fine = std::move(fine);
  scene->render_detail_frames = o.render_detail;
  SelfCollisionSettings& self = scene->settings.self_collision;
  if (o.self_collision || o.no_self_collision) self.enabled = o.self_collision;
  if (o.self_thickness > 0) self.thickness = static_cast<Real>(o.self_thickness);
  if (o.self_interval > 0) self.substep_interval = o.self_interval;
  if (o.self_clear_interval > 0) self.clear_interval = o.self_clear_interval;
  if (o.self_edges) self.edges = true;
  if (o.collision_edges) scene->settings.collision.edges = true;
  if (o.float_kernels) scene->settings.kernels = KernelPath::kFloat;
  scene->render_settings.curved = o.render_curved;
  scene->render_settings.keep_out_of_proxies = o.render_keep_out;
  // An outfit: the garments after the first, built on the same body, over it in order.
  for (std::size_t i = 1; i < o.garments.size(); ++i) {
    const std::string& name = o.garments[i];
    if (ends_with(name, ".mhclo"))
      return refuse("--garment " + name + ": an outfit's outer layers are built-ins or garment files (a .mhclo goes first)");
    SceneOptions plain = o;  // --fit fits every garment file over those under it; its landmarks are the first garment's
    plain.fit_landmarks.clear();
    std::vector<TriangleMesh> under = {scene->asset->mesh};
    for (const auto& inner : scene->outer_layers) under.push_back(inner->mesh);
    Result<GarmentArg> layer =
        load_garment_arg(*scene->body, name, plain, nullptr, nullptr, Span<const TriangleMesh>(under.data(), under.size()));
    if (!layer) return make_error(layer.error().code, "--garment " + name + ": " + layer.message());
    Result<std::shared_ptr<const GarmentAsset>> asset =
        build_garment(*scene->body, layer->mesh, garment_build(*scene->body, name, overrides_of(o)));
    if (!asset) return make_error(asset.error().code, "--garment " + name + ": " + asset.message());
    scene->outer_layers.push_back(asset.value());
    scene->outer_layer_names.push_back(name);
  }
  if (o.body_collider != "proxies") {
    if (!scene->body) return make_error(ErrorCode::kInvalidArgument, "--body-collider " + o.body_collider + ": scene '" + scene->name + "' has no body");
    Result<std::shared_ptr<const BodyColliderMesh>> mesh = make_body_collider(*scene->body);
    if (!mesh) return mesh.error();
    scene->body_collider = std::move(mesh.value());
    scene->settings.collision.proxies = o.body_collider == "both";
  }
  return scene;
}

Status learn_render_detail(Scene& scene, const GarmentSettings& settings, double fps, RenderMesh& render) {
  if (!scene.render_fine) return {};
  RenderDetailSettings learn;
  learn.frames = scene.render_detail_frames;
  learn.fps = static_cast<Real>(fps);
  learn.render = scene.render_settings;
  const auto start = std::chrono::steady_clock::now();
  Result<std::shared_ptr<const RenderDetail>> detail = train_render_detail(scene.asset, scene.render_fine, settings, scene.pose_at, learn);
  if (!detail) return make_error(detail.error().code, "--render-detail: " + detail.message());
  if (Status s = render.set_detail(detail.value()); !s) return make_error(s.error().code, "--render-detail: " + s.message());
  scene.facts.push_back({"render_detail_frames", double(learn.frames)});
  scene.facts.push_back({"render_detail_seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
  return {};
}

}  // namespace clothsim::scenes
