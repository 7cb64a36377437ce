// SPDX-License-Identifier: MIT
//
// OBJ files in their raw vertex order: the `v` lines as written (assimp's OBJ import splits
// vertices at UV and normal seams and reorders them), with `g` groups kept, and a plain writer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "clothsim/io/import.h"
#include "clothsim/mesh.h"
#include "clothsim/result.h"

namespace clothsim::io {

/// An OBJ file as written: positions in the order of its `v` lines (converted to metres, +Y up),
/// faces triangulated as fans, and the `g` group of every triangle.
struct RawObj {
  std::vector<Vec3> positions;
  std::vector<Triangle> triangles;
  std::vector<std::uint32_t> triangle_group;   ///< Index into `groups`, one per triangle.
  std::vector<std::string> groups;             ///< In the order they first appear.
  Transform to_model = Transform::Identity();  ///< The file's frame → these positions' (units, up axis).

  /// Index of the group with this name, or -1.
  std::int32_t find_group(const std::string& name) const;
  /// The vertices the triangles of a group use, ascending (empty for an unknown group).
  std::vector<std::uint32_t> group_vertices(const std::string& name) const;
};

Result<RawObj> read_obj(const std::string& path, const ImportSettings& settings = {});

/// Writes positions and triangles (1-based faces, no normals or UVs).
Status write_obj(const std::string& path, const TriangleMesh& mesh, const std::string& comment = "");

}  // namespace clothsim::io
