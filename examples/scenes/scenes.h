// SPDX-License-Identifier: MIT
//
// The scene library shared by the demo, the viewer, the tests and the benchmarks: the embedded
// `character` scene (a procedural mannequin walking in a skirt) and the standard scenes of
// docs/benchmark-scenes.md (s1-flag-32/64/128, s2-drape, s3-legs, s4-pile).
#pragma once

#include <functional>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include "clothsim/clothsim.h"

namespace clothsim::scenes {

// --- building blocks -------------------------------------------------------------------------

/// Forward speed (m/s) of the mannequin's walk (clothsim/mannequin.h).
constexpr Real kWalkSpeed = kMannequinWalkSpeed;

/// N × M grid in the plane spanned by `u` and `v` (lengths are the grid's size), starting at
/// `origin`; vertex (row r, column c) is index r × columns + c. Quads split on one diagonal.
TriangleMesh make_grid(int rows, int columns, const Vec3& origin, const Vec3& u, const Vec3& v);

/// An open tube around the Y axis: `around` vertices per ring, `rings` rings from y_top down
/// to y_top − height; vertex (ring r, k) is r × around + k.
TriangleMesh make_tube(int around, int rings, Real radius, Real y_top, Real height);

// --- scenes ----------------------------------------------------------------------------------

/// Physics a user (or a demo flag) may override when building a scene; 0 keeps the default.
struct SceneOverrides {
  Real stiffness = 0;  ///< N/m, structural springs.
  Real density = 0;    ///< kg/m² (scenes with a body; the benchmark cloths use 1 kg in total).
  Real hip_speed = 0;  ///< m/s of the hip in s3-legs (default 1).
  int solver_parts = 1;  ///< SpringNetworkSettings::solver_parts.
  int skin_smoothing = 0;  ///< SkinTransferSettings::smoothing_passes (body scenes).
};

struct Scene {
  std::string name;
  std::string description;
  std::shared_ptr<const Body> body;  ///< Null for cloth-only scenes.
  std::shared_ptr<const GarmentAsset> asset;
  GarmentSettings settings;          ///< Recommended per-instance settings.
  Real fps = 60;
  int frames = 600;
  /// Writes the pose at time t (s) into `pose` (sized for the asset; no allocation once sized).
  std::function<void(double, Pose&)> pose_at;
  std::vector<std::string> warnings;  ///< From making the scene (e.g. the body import's).
  /// Numbers found while making it (a binding's pushed-out vertices, a retarget's scale, ...):
  /// printed by the demo and written under `scene_facts` in its --stats-json.
  std::vector<std::pair<std::string, double>> facts;
  /// Body vertices the garment hides (a `.mhclo`'s delete_verts): a viewer does not draw the
  /// triangles they close, so that the skin does not show through a close-fitting garment.
  std::vector<std::uint32_t> hidden_body_vertices;
  /// What fitting the garment onto the body found (`--fit`), written as `fit` in --stats-json.
  std::optional<FitReport> fit;
  /// The garment as given, drawn on the simulated one (`--sim-vertices`: the asset is a coarser
  /// mesh made from it).
  std::optional<TriangleMesh> render_mesh;
  /// How the render mesh is drawn on the simulated one (`--render-curved`).
  RenderMeshSettings render_settings;
  /// `--render-detail F`: the render mesh built as a garment, as the asset was: what the drawing's
  /// fine detail learns from (train_render_detail, with the run's final settings), and F.
  std::shared_ptr<const GarmentAsset> render_fine;
  int render_detail_frames = 0;
  /// `--lod-switch F:M`: a second level of the garment (a mesh of about M vertices, built as the
  /// asset is) that the demo switches to at frame `lod_frame` (GarmentLod), and that frame.
  std::shared_ptr<const GarmentAsset> lod_level;
  int lod_frame = -1;
  /// The body's skinned surface as a collider (`--body-collider mesh|both`): handed to
  /// Garment::set_body_collider.
  std::shared_ptr<const BodyColliderMesh> body_collider;
  /// An outfit (`--garment` given more than once): the garments over `asset`, inner first,
  /// built on the same body, and their names.
  std::vector<std::shared_ptr<const GarmentAsset>> outer_layers;
  std::vector<std::string> outer_layer_names;
};

const std::vector<std::string>& scene_names();
Result<Scene> make_scene(const std::string& name, const SceneOverrides& overrides = {});

/// The procedural mannequin, walking forward at kWalkSpeed, with one clip (its walk).
std::shared_ptr<const Body> mannequin();
/// The `character` scene dressed in another garment, made in the mannequin's bind pose
/// (`garment_name` describes it).
Result<Scene> make_character_scene(const TriangleMesh& garment, const std::string& garment_name,
                                   const SceneOverrides& overrides = {});

/// The build settings for a garment on `body`: a built-in's own (builtin_build_settings) or the
/// defaults, with the overrides' springs.
BuildSettings garment_build(const Body& body, const std::string& garment_name, const SceneOverrides& overrides = {});

/// Wraps any body + garment into a scene that plays `clip` (index into body.clips; -1 = rest pose).
Result<Scene> make_body_scene(std::string name, std::shared_ptr<const Body> body, const TriangleMesh& garment,
                              int clip, const BuildSettings& build, WrapMode wrap = WrapMode::kLoop);

}  // namespace clothsim::scenes
