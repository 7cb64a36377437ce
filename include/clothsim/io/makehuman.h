// SPDX-License-Identifier: MIT
//
// MakeHuman assets: a body from a mesh, a rig and skin weights kept in separate files, and
// `.mhclo` garments bound to that body. The rig places its joints on the mesh's own vertices,
// and the weights and bindings index the OBJ's raw `v` lines, so everything here reads OBJ files
// in their raw vertex order (assimp's OBJ import splits and reorders vertices).
//
//   Result<io::RiggedBody> human = io::load_rigged_body("base.obj", "rig.cmu_mb.json",
//                                                       "weights.cmu_mb.json", settings);
//   Result<io::MhcloGarment> suit = io::load_mhclo("female_elegantsuit01.mhclo", *human);
//   build_garment(human->body, suit->mesh, build);
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "clothsim/body.h"
#include "clothsim/io/import.h"
#include "clothsim/io/obj.h"
#include "clothsim/mesh.h"
#include "clothsim/result.h"

namespace clothsim::io {

struct RiggedBodySettings {
  static ImportSettings decimetres() {
    ImportSettings s;
    s.units = Units::kDecimetres;
    return s;
  }
  /// The mesh's units and up axis (MakeHuman's base.obj: decimetres, +Y up).
  ImportSettings import = decimetres();
  /// The group that is the visible skin; every other group only places joints and bindings.
  std::string skin_group = "body";
};

/// A body built from a mesh, a rig and weights, with what a `.mhclo` binding needs from the mesh.
struct RiggedBody {
  Body body;                                ///< The skin group, skinned; the rig's skeleton.
  RawObj mesh;                              ///< The whole file, helpers included.
  std::vector<std::uint32_t> body_to_mesh;  ///< Each body vertex's raw vertex in `mesh`.
  std::vector<SkinWeights> mesh_weights;    ///< Per raw vertex (helpers included).
  std::string rig_name;                     ///< "cmu_mb", "default", ... (from the file name).
};

/// Rigs: MPFB2 `rig.NAME.json` (per bone a head and tail placed on the centre of a `joint-NAME` vertex
/// group, or the mean of listed vertices, with `default_position` as a fallback, a parent and a
/// Blender roll) or MakeHuman `.mhskel` (joints as lists of vertices). Weights: MPFB2
/// `weights.NAME.json` or MakeHuman `.mhw` (per bone a list of [vertex, weight]), normalised per
/// vertex with the four largest kept. Joint frames follow Blender's bone convention (Y along the
/// bone, rolled), so poses authored on the rig in Blender apply as they are (load_mpfb_pose).
Result<RiggedBody> load_rigged_body(const std::string& mesh_path, const std::string& rig_path,
                                    const std::string& weights_path, const RiggedBodySettings& settings = {});

/// An MPFB2 pose file (`bone_rotations`: Blender XYZ Euler angles per bone, in the bone's own
/// frame): the local joint transforms of `skeleton` in that pose, every other joint at rest.
/// Bones the skeleton lacks are listed in `unknown` (when given).
Result<std::vector<JointTransform>> load_mpfb_pose(const std::string& path, const Skeleton& skeleton,
                                                   std::vector<std::string>* unknown = nullptr);

struct MhcloSettings {
  /// Vertices the binding leaves inside the body, or closer to it than this (m), move out to this
  /// distance along the body's smooth normal; 0 keeps the binding's positions exactly.
  Real push_out = Real(0.002);
};

/// A MakeHuman garment placed on its body by the `.mhclo` binding: vertex i is
/// Σ w_k · mesh[i_k] + offset ∘ s, with s per axis = |mesh[a] − mesh[b]|_axis / ref from the
/// `x_scale`, `y_scale`, `z_scale` lines (MakeHuman's proxy fitting).
struct MhcloGarment {
  std::string name;
  TriangleMesh mesh;  ///< In the body's frame, in the order of the garment OBJ's `v` lines.
  std::vector<std::array<std::uint32_t, 3>> references;  ///< Raw body vertices per garment vertex.
  std::vector<Vec3> reference_weights;
  /// Each vertex's skin blended from its references' weights (MakeHuman's own way of skinning
  /// clothes): an alternative to skin transfer, e.g. copied into a built asset's `skin` before
  /// cook_asset.
  std::vector<SkinWeights> skin;
  /// Body vertices (indices into RiggedBody::body) the garment hides: `delete_verts`.
  std::vector<std::uint32_t> hidden_body_vertices;
  int z_depth = 0;             ///< Layer order of an outfit: larger is further out.
  std::size_t pushed_out = 0;  ///< Vertices moved out of the body (MhcloSettings::push_out).
  Real max_push_out = 0;       ///< The longest such move (m).
  std::vector<std::string> warnings;
};

Result<MhcloGarment> load_mhclo(const std::string& path, const RiggedBody& body, const MhcloSettings& settings = {});

}  // namespace clothsim::io
