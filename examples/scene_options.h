// SPDX-License-Identifier: MIT
//
// The body, garment and scene flags of clothsim-demo and clothsim-viewer, defined once
// (docs/interfaces.md): a named scene, or a body file with a clip, dressed in a garment
// file or a built-in garment. A flag the chosen scene cannot use is refused with a reason.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <utility>
#include <vector>

#include "clothsim/clothsim.h"
#include "scenes.h"

namespace clothsim::scenes {

struct SceneOptions {
  std::string scene = "character";
  std::string body_file, clip;
  std::string body_rig, body_weights;  ///< A body from a mesh, a rig and weights (MakeHuman).
  std::string clip_wrap;               ///< loop | clamp; "" = loop, clamp for a clip from a file.
  std::string clip_reference;          ///< The target's pose at the clip file's reference frame.
  std::string garment_skin = "transfer";  ///< transfer | binding (a .mhclo's own skin).
  std::string body_units = "m", body_up = "y";
  std::vector<std::string> body_meshes;
  std::vector<std::string> garments;  ///< Files or built-in names; more than one is an outfit.
  std::string garment_units = "m", garment_up = "y";
  std::vector<std::string> garment_meshes;
  bool fit = false;  ///< fit_garment before binding (a garment made for another body).
  std::vector<double> fit_landmarks;  ///< --fit-landmark gx,gy,gz,bx,by,bz (repeatable): overrides.
  double fit_grading = 1.15;          ///< FitSettings::max_grading.
  int sim_vertices = 0;  ///< Simulate a coarse mesh of about this many vertices, draw the given one (0: off).
  bool render_curved = false;    ///< --render-curved: the drawn garment on curved patches (RenderMeshSettings::curved).
  bool render_keep_out = false;  ///< --render-keep-out: drawn vertices kept out of the proxies (RenderMeshSettings::keep_out_of_proxies).
  /// --render-detail F: with --sim-vertices, fine detail learned from F frames of the given garment
  /// simulated and tracking the coarse one (train_render_detail; 0: none).
  int render_detail = 0;
  /// --lod-switch F:M: at frame F switch to a level of about M simulated vertices (0: the garment as given).
  std::string lod_switch;
  double stiffness = 0, density = 0;
  int solver_parts = 1;  ///< SpringNetworkSettings::solver_parts (threads share a big garment's pass).
  int skin_smoothing = 0;  ///< SkinTransferSettings::smoothing_passes of a body scene's garment.
  /// GarmentSettings::self_collision turned on or off in the scene's settings (neither: the scene's own).
  bool self_collision = false, no_self_collision = false;
  double self_thickness = 0;  ///< m; 0 keeps the settings' own.
  int self_interval = 0;      ///< SelfCollisionSettings::substep_interval; 0 keeps the settings' own.
  int self_clear_interval = 0;  ///< SelfCollisionSettings::clear_interval; 0 keeps the settings' own.
  bool self_edges = false;  ///< SelfCollisionSettings::edges on.
  bool collision_edges = false;  ///< CollisionSettings::edges on (edges pushed out of the round proxies).
  bool float_kernels = false;    ///< GarmentSettings::kernels = KernelPath::kFloat (XPBD's float passes).
  /// What keeps the cloth out of the body: proxies (its capsules), mesh (its skinned surface:
  /// Garment::set_body_collider) or both.
  std::string body_collider = "proxies";
};

/// Adds the flags to `app`; they fill `options` when it parses.
void add_scene_options(CLI::App& app, SceneOptions& options);

/// The scene the parsed flags describe. Errors (exit 2 in the programs): a bad value, a file that
/// does not load, a flag the scene cannot use.
Result<Scene> make_scene(const CLI::App& app, const SceneOptions& options);

/// --render-detail: the scene's render detail learned with the run's settings and frame rate
/// (train_render_detail), set on `render`; its frames and wall time added to scene.facts
/// (render_detail_frames, render_detail_seconds). Nothing without the flag.
Status learn_render_detail(Scene& scene, const GarmentSettings& settings, double fps, RenderMesh& render);

}  // namespace clothsim::scenes
