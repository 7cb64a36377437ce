// SPDX-License-Identifier: MIT
//
// Asset import through assimp (.X, glTF/GLB, FBX, Collada, OBJ and whatever else assimp reads):
// animated skinned bodies and garments, converted to the library's canonical frame (metres, +Y
// up). No assimp type appears here; every assimp call lives in src/io/assimp_import.cpp. A library
// built with -DCLOTHSIM_WITH_IMPORT=OFF has no assimp: the loaders below then return kUnsupported
// (import_available() says which), while units, axes and the readers of io/obj.h and
// io/makehuman.h work the same.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "clothsim/body.h"
#include "clothsim/mesh.h"
#include "clothsim/result.h"

namespace clothsim::io {

enum class Units { kMetres, kDecimetres, kCentimetres, kMillimetres };
enum class UpAxis { kY, kZ, kX };

/// True when the library was built with assimp (CLOTHSIM_WITH_IMPORT=ON, the default).
bool import_available();

/// Parses "m", "dm", "cm", "mm" / "x", "y", "z"; false if unknown.
bool units_from_string(const std::string& text, Units& out);
bool up_axis_from_string(const std::string& text, UpAxis& out);
Real metres_per_unit(Units units);

struct ImportSettings {
  Units units = Units::kMetres;  ///< The file's length unit.
  Real scale = 0;                ///< Extra uniform scale; 0 = from `units` alone.
  UpAxis up = UpAxis::kY;        ///< The file's up axis (after its own root-node transform).
  /// Meshes to keep, by name (empty = every triangle mesh in the file).
  std::vector<std::string> meshes;
  /// Ticks per second for clips whose file gives none (DirectX .X often): reported as a warning.
  Real default_ticks_per_second = 25;
  /// Garments: vertices closer than this (m) are welded into one particle.
  Real weld_distance = Real(1e-6);
};

/// The rigid transform from the file's frame to the canonical frame (scale, then up axis).
Transform canonical_transform(const ImportSettings& settings);

/// Loads one skinned body: meshes that share a skeleton are merged (Body::source_mesh records
/// each vertex's mesh), the skeleton comes from the node tree with inverse bind matrices from the
/// bones, every clip is converted (unnamed clips become clip0, clip1, ...). Bodies without bones
/// load as static bodies with one root joint and a warning.
Result<Body> load_body(const std::string& path, const ImportSettings& settings = {});
/// The same from bytes; `hint` is the file extension ("glb", "x", "fbx", ...).
Result<Body> load_body_from_memory(const std::vector<std::uint8_t>& bytes, const std::string& hint,
                                   const ImportSettings& settings = {});

/// A garment mesh with its link back to the file.
struct ImportedGarment {
  TriangleMesh mesh;  ///< Welded: a seam split by UVs or normals is one particle.
  /// For each vertex of the file (assimp's render vertices, meshes in order), its welded vertex:
  /// results can be written back in the file's order.
  std::vector<std::uint32_t> source_to_mesh;
  std::vector<std::string> mesh_names;
  std::vector<std::string> warnings;
};

Result<ImportedGarment> load_garment(const std::string& path, const ImportSettings& settings = {});
Result<ImportedGarment> load_garment_from_memory(const std::vector<std::uint8_t>& bytes, const std::string& hint,
                                                 const ImportSettings& settings = {});

/// What an import found (clothsim-demo --info).
struct ImportInfo {
  struct MeshInfo {
    std::string name;
    std::size_t vertices = 0, triangles = 0, bones = 0;
  };
  struct ClipInfo {
    std::string name;
    double duration_s = 0;
    double ticks_per_second = 0;
    std::size_t channels = 0;
  };
  std::string format;  ///< The file extension assimp imported it as.
  std::vector<MeshInfo> meshes;
  std::size_t vertices = 0, triangles = 0;  ///< Of the body as loaded (merged, welded by assimp).
  std::size_t joints = 0;          ///< Skeleton size (bones, their ancestors, the root).
  std::size_t bones = 0;           ///< Distinct bones the meshes name (the skin's joints).
  std::size_t weighted_bones = 0;  ///< Bones with at least one positive weight.
  std::size_t nodes = 0;           ///< Nodes in the file's scene graph.
  std::vector<ClipInfo> clips;
  std::vector<std::string> warnings;
};
Result<ImportInfo> inspect(const std::string& path, const ImportSettings& settings = {});

}  // namespace clothsim::io
